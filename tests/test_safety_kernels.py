"""The safety record's compiled robot-pair loop (``sim.pair_kernels.pairs_all``) against the
numpy formulas of ``sim.safety`` over every pair (``benchmarks/numpy_safety.py``), and the
monitor's two paths (that loop, the k-d tree) against each other on whole cycles: the same
least time to collision, separations and overlap events, bit for bit and in one order."""

import numpy as np
import pytest
from benchmark_module import load

from fahpnav.sim.pair_kernels import pairs_all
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


@pytest.mark.parametrize("seed", range(40))
def test_pairs_all_is_the_numpy_formulas_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(2, 41)), int(rng.choice([1, 2, 4]))
    path, radii, active = _fleet(rng, n, m, spread=float(rng.uniform(20, 120)))
    reach, reach_ttc, h = float(rng.uniform(5, 40)), float(rng.uniform(5, 60)), 0.1 / m
    sep_ref, sep = np.full(n, np.inf), np.full(n, np.inf)
    want = numpy_safety.pairs_reference(path, radii, active, reach, reach_ttc, h, sep_ref)
    assert pairs_all(path, radii, active, reach, reach_ttc, h, sep, COLLISION_TOL) == want
    assert np.array_equal(sep, sep_ref)
    if seed == 0:  # the fleets do overlap: the events are compared, not only empty lists
        assert sum(len(pairs_all(*_fleet(np.random.default_rng(s), 30, 2, 40.0), 10.0, 20.0,
                                 0.05, np.full(30, np.inf), COLLISION_TOL)[1])
                   for s in range(5)) > 0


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
        got = pairs_all(path, radii, np.array(active), 20.0, 20.0, 0.1, np.full(2, np.inf),
                        COLLISION_TOL)
        assert got[0] == pytest.approx(want)
