"""The safety record's compiled robot-pair loop (``sim.pair_kernels.pairs_all``) against the
numpy formulas of ``sim.safety`` over every pair (``benchmarks/numpy_safety.py``), and the
monitor's two paths (that loop, the k-d tree) against each other on whole cycles: the same
least time to collision, separations and overlap events, bit for bit and in one order."""

import numpy as np
import pytest
from benchmark_module import load
from scipy.spatial import cKDTree

from fahpnav.sim.pair_kernels import pairs_all, pairs_given
from fahpnav.sim.safety import COLLISION_TOL, SafetyMonitor
from fahpnav.sim.scenario import from_dict

numpy_safety = load("numpy_safety")


def _fleet(rng, n, m, spread):
    """A cycle of n robots moving along m chords: crowded enough that some overlap, some
    are parked (not active), some coincide in start position."""
    pos = rng.uniform(0, spread, (n, 2))
    if rng.random() < 0.3:  # else the least time to collision is rarely 0
        pos[rng.random(n) < 0.1] = pos[0]
    steps = rng.normal(0, 3, (m, n, 2))
    path = np.concatenate([pos[None], pos[None] + np.cumsum(steps, axis=0)])
    radii = rng.uniform(2, 6, n)
    return path, radii, rng.random(n) < 0.5


def _case(seed):
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(2, 41)), int(rng.choice([1, 2, 4]))
    path, radii, active = _fleet(rng, n, m, spread=float(rng.uniform(20, 120)))
    reach, reach_ttc, h = float(rng.uniform(5, 40)), float(rng.uniform(5, 60)), 0.1 / m
    return path, radii, active, reach, reach_ttc, h


def _compiled(path, radii, active, reach, reach_ttc, h, sep, tree):
    """``SafetyMonitor.check_path``'s call of either compiled path."""
    if not tree:
        big = max(reach, reach_ttc)
        return pairs_all(path, radii, active, big * big, reach ** 2, h, sep, COLLISION_TOL)
    pairs = cKDTree(path[0]).query_pairs(max(reach, reach_ttc), output_type="ndarray")
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    return pairs_given(path, radii, active, reach ** 2, h, sep, COLLISION_TOL,
                       pairs[:, 0].copy(), pairs[:, 1].copy())


@pytest.mark.parametrize("tree", [False, True], ids=["all-pairs", "k-d-tree"])
@pytest.mark.parametrize("seed", range(40))
def test_the_compiled_pairs_are_the_numpy_formulas_bit_for_bit(seed, tree):
    """Either compiled path against the numpy way of 07d24b2 over the same pairs."""
    case = _case(seed)
    n = case[0].shape[1]
    sep_ref, sep = np.full(n, np.inf), np.full(n, np.inf)
    want = numpy_safety.pairs_reference(*case, sep_ref, tree=tree)
    assert _compiled(*case, sep, tree) == want
    assert np.array_equal(sep, sep_ref)


def test_the_compared_fleets_overlap_and_meet():
    """The cases above are not empty: most have overlaps, and finite, positive times to
    collision occur (36, 38 and 35 of the 40 had overlaps, a finite and a zero time to
    collision when written)."""
    found = []
    for seed in range(40):
        case = _case(seed)
        ttc, events = _compiled(*case, np.full(case[0].shape[1], np.inf), False)
        found.append((len(events) > 0, 0 < ttc < np.inf))
    overlaps, meets = np.sum(found, axis=0)
    assert overlaps >= 30 and meets >= 1


def test_an_unknown_position_stays_unknown():
    """A robot whose end of cycle is NaN: its separation is NaN, as numpy's minimum
    leaves it, never a finite "clear" value."""
    path = np.array([[[0.0, 0.0], [30.0, 0.0]], [[np.nan, np.nan], [30.0, 1.0]]])
    for tree in (False, True):
        sep = np.full(2, np.inf)
        _compiled(path, np.ones(2), np.ones(2, bool), 50.0, 50.0, 0.1, sep, tree)
        assert np.isnan(sep).all()


def _scene(n):
    """n robots of radius 10 on a grid 22 apart (clear of each other at the start)."""
    grid = [[100 + 22 * (i % 12), 100 + 22 * (i // 12)] for i in range(n)]
    return from_dict({"world": {"bounds": [0, 0, 400, 400]}, "robot": {"radius": 10},
                      "robots": [{"start": p, "goal": [390 - p[0], 390 - p[1]]}
                                 for p in grid]})


@pytest.mark.parametrize("n", [3, 30, 64, 128])
def test_the_monitors_two_paths_keep_the_same_record(n):
    """The compiled loop and the k-d tree (``all_pairs = 0``) over ten crowded cycles of
    the same fleet: identical events (in the same order), separations and least time to
    collision."""
    rng = np.random.default_rng(n)
    s = _scene(n)
    loop, tree = SafetyMonitor(s), SafetyMonitor(s)
    tree.all_pairs = 0
    pos = s.starts()
    for k in range(10):
        m = 1 + k % 3
        path = np.concatenate([pos[None], pos[None] + np.cumsum(
            rng.normal(0, 8, (m, n, 2)), axis=0)])
        active = rng.random(n) < 0.8
        for mon in (loop, tree):
            mon.check_path(k, path, active)
        pos = path[-1]
    assert loop.collisions == tree.collisions
    assert np.array_equal(loop.min_sep, tree.min_sep) and loop.min_ttc == tree.min_ttc
    if n >= 30:
        assert loop.collisions  # crowded: there is something to compare


def test_time_to_collision_of_a_head_on_pair_and_of_two_parked_robots():
    """Radius 1 each, 10 apart, closing at 20 units/s: they touch after (10 - 2) / 20 =
    0.4 s; two parked robots (neither active) are not looked at."""
    path = np.array([[[0.0, 0.0], [10.0, 0.0]], [[1.0, 0.0], [9.0, 0.0]]])
    radii = np.ones(2)
    for active, want in (([True, False], 0.4), ([False, False], np.inf)):
        got = pairs_all(path, radii, np.array(active), 400.0, 400.0, 0.1, np.full(2, np.inf),
                        COLLISION_TOL)
        assert got[0] == pytest.approx(want)
