"""Giving way in a narrow passage (``fahpnav.planners.retreat``): who gives way, where to,
for how long; and that nobody does in open space."""

import numpy as np
import pytest
from benchmark_module import load

from fahpnav.planners.retreat import Retreats
from fahpnav.sim import passages
from fahpnav.sim.scenario import from_dict

REF = load("numpy_route")  # the numpy code the compiled loops replaced

R = 20.0
#: The generated corridor (``passages.corridor``): rooms 18 R wide, the corridor from
#: x = 18 R to 30 R, 3 R wide about y = 12 R.
WORLD = from_dict(passages.corridor(2)).world
X0, X1, Y = 18 * R, 30 * R, 12 * R


def _drive(r, paths, held, cycles):
    """Feed ``r`` the robots' positions along ``paths`` (a (T, n, 2) array), then
    ``cycles`` more at the last one with ``held``; the aims of the last cycle."""
    aims = r.goals
    for p in paths:
        aims = r.aims(WORLD, p, np.ones(len(p), bool), np.zeros(len(p), int), r.goals)
    for _ in range(cycles):
        aims = r.aims(WORLD, paths[-1], np.ones(len(held), bool), held, r.goals)
    return aims


def _path(start, end, steps):
    return np.linspace(start, end, steps)


def test_the_robot_with_the_shorter_way_back_gives_way_and_its_queue_follows():
    # a came in from the left 3 R deep, b from the right 6.8 R deep: a backs out (its way
    # back is shorter), b keeps its goal; c, queued behind a in the corridor, backs out
    # once a backs toward it and it is held
    goals = np.array([[36 * R, Y], [6 * R, Y], [36 * R, Y]])
    r = Retreats(goals, np.full(3, R), after=24, cycles=60, width=4.5, extra=4.0)
    a = _path([10 * R, Y], [X0 + 3 * R, Y], 20)
    b = _path([38 * R, Y], [X0 + 5.2 * R, Y], 20)
    c = _path([6 * R, Y], [X0 + 0.5 * R, Y], 20)
    paths = np.stack([a, b, c], axis=1)
    aims = _drive(r, paths, np.array([24, 24, 0]), 24)
    assert np.isfinite(r.to[0, 0]) and np.isnan(r.to[1, 0]) and np.isnan(r.to[2, 0])
    # back along its own path: out of the corridor, 4 R beyond its mouth's last narrow spot
    assert r.to[0, 0] < X0 - 3 * R and abs(r.to[0, 1] - Y) < 1e-9
    assert np.array_equal(aims[0], r.to[0]) and np.array_equal(aims[1], goals[1])
    aims = _drive(r, paths[-1:], np.array([0, 1, 1]), 1)  # c is held by a backing at it
    assert np.isfinite(r.to[2, 0]) and r.to[2, 0] < X0 - 3 * R
    assert r.stats["retreats"] == 2


def test_giving_way_lasts_its_cycles_then_the_goal_again():
    goals = np.array([[36 * R, Y], [6 * R, Y]])
    r = Retreats(goals, np.full(2, R), after=24, cycles=10, width=4.5, extra=4.0)
    paths = np.stack([_path([10 * R, Y], [X0 + 2 * R, Y], 20),
                      _path([38 * R, Y], [X0 + 4.2 * R, Y], 20)], axis=1)
    held = np.array([24, 24])
    _drive(r, paths, held, 24)
    assert np.isfinite(r.to[0, 0])
    aims = _drive(r, paths[-1:], np.zeros(2, int), 8)  # 9 calls: 10 cycles in all
    assert np.array_equal(aims[0], r.to[0])
    aims = _drive(r, paths[-1:], np.zeros(2, int), 0)
    assert np.isnan(r.to[0, 0]) and np.array_equal(aims, goals)


def test_nobody_gives_way_in_open_space_nor_to_a_robot_bound_the_same_way():
    # the same stall head-on in the open room: the free width across their way is large
    goals = np.array([[16 * R, 20 * R], [2 * R, 20 * R]])
    r = Retreats(goals, np.full(2, R), after=24, cycles=60, width=4.5, extra=4.0)
    paths = np.stack([_path([2 * R, 20 * R], [8 * R, 20 * R], 20),
                      _path([16 * R, 20 * R], [10.2 * R, 20 * R], 20)], axis=1)
    _drive(r, paths, np.array([30, 30]), 30)
    assert r.stats["retreats"] == 0
    # in the corridor, one behind the other, both bound right: nobody is head-on
    goals = np.array([[36 * R, Y], [36 * R, Y]])
    r = Retreats(goals, np.full(2, R), after=24, cycles=60, width=4.5, extra=4.0)
    paths = np.stack([_path([10 * R, Y], [X0 + 5 * R, Y], 20),
                      _path([8 * R, Y], [X0 + 2.8 * R, Y], 20)], axis=1)
    _drive(r, paths, np.array([30, 30]), 30)
    assert r.stats["retreats"] == 0


def test_a_stalled_robots_rocking_neither_lengthens_its_way_back_nor_fills_its_trail():
    # its path is recorded as crumbs a quarter radius apart: 60 cycles of rocking in place
    # (noise of 0.05 R) add none, so its way back stays the path it drove (it read the
    # noise as path, and the deeper robot of a pair gave way: review)
    goals = np.array([[36 * R, Y]])
    r = Retreats(goals, np.full(1, R), after=24, cycles=60, width=4.5, extra=4.0)
    path = _path([10 * R, Y], [X0 + 3 * R, Y], 23)  # 0.5 R steps
    rng = np.random.default_rng(0)
    rock = path[-1] + rng.normal(0, 0.05 * R, (60, 2))
    for p in np.concatenate([path, rock]):
        r.aims(WORLD, p[None], np.ones(1, bool), np.zeros(1, int), goals)
    assert r.k[0] == 23  # one crumb a step driven, none while rocking
    to, length = r._way_back(WORLD, 0, rock[-1], np.array([1.0, 0.0]))
    # back out of the corridor's mouth (x0) and 4 R of path beyond, along the path
    assert to[0] < X0 - 3 * R and abs(to[1] - Y) < 1e-9
    assert length == pytest.approx((rock[-1][0] - to[0]), abs=0.6 * R)


@pytest.mark.parametrize("seed", [1, 2])
def test_unicycles_give_way_in_a_corridor_and_none_overlaps(seed):
    """Four unicycles head-on in the generated corridor (noise 3%): they give way and all
    come home with no overlap. Before the game tested each unicycle's chord of the cycle
    (``Motion.predict``), seed 2 had a pair 0.5 px deep, a unicycle turning behind one
    that backed out, and unicycles were left out of the rule, which brought none of the
    four home (docs/crowds.md)."""
    from fahpnav.planners import planner_for
    from fahpnav.sim import simulate

    s = from_dict(passages.corridor(4)).with_kinematics("unicycle")
    p = planner_for(s, "fahp-cgt")
    r = simulate(s, p, seed=seed, noise=0.03)
    assert p.retreats.on and p.stats["retreats"] >= 1
    assert not r.collisions and not r.obstacle_collisions
    assert r.arrived.all()
    off = simulate(s, planner_for(s, "fahp-cgt", retreat_after=0), seed=seed, noise=0.03)
    assert not off.arrived.any()  # the standstill the rule breaks


def test_the_compiled_tick_is_the_numpy_code_bit_for_bit():
    # random walks (steps of 0 to 0.9 R: some lay a crumb, some not; some closer to the
    # goal, some not), robots of two radii, some giving way with countdowns that end
    # during the run, some inactive or not able; every array compared after every cycle
    from fahpnav.planners.retreat import TRAIL, _tick

    rng = np.random.default_rng(7)
    n = 40
    radii = np.where(np.arange(n) % 2, R, 1.5 * R)
    goals = rng.uniform(0, 40 * R, (n, 2))
    a = Retreats(goals, radii, after=6, cycles=60, width=4.5, extra=4.0,
                 able=np.arange(n) % 5 != 0)
    b = Retreats(goals, radii, after=6, cycles=60, width=4.5, extra=4.0,
                 able=np.arange(n) % 5 != 0)
    to = rng.uniform(0, 40 * R, (8, 2))
    for r in (a, b):
        r.to[:8], r.left[:8] = to, np.arange(1, 9) * 4
    est = rng.uniform(0, 40 * R, (n, 2))
    for cycle in range(2 * TRAIL):  # past the ring's wrap
        est = est + rng.uniform(0, 0.9 * R, (n, 1)) * rng.normal(size=(n, 2)) / 1.4
        if cycle % 7 == 6:  # robot 1 (radius R) exactly CRUMB R from its last crumb
            est[1] = a.path[(a.k[1] - 1) % TRAIL, 1] + (0.25 * R, 0.0)
        active = rng.random(n) > 0.1
        want = REF.numpy_tick(a, est, active)
        got = _tick(b.path, b.k, est, b.radii, b.goals, b.closest, b.since, b.left, b.to,
                    0.25, active, b.able, b.after)
        for x, y in [*zip(want, got, strict=True), (a.path, b.path), (a.k, b.k),
                     (a.closest, b.closest), (a.since, b.since), (a.left, b.left),
                     (a.to, b.to)]:
            assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True), cycle
    assert (a.k > TRAIL).any() and (a.since >= a.after).any() and np.isnan(a.to).all()
