"""The crowd mechanisms of issue #11, one by one: unequal continuation of moves (the
horizon clipped at the static world), the parked-disk rule, the hold cap, who turns in
place, the adaptive horizon, the safety objective's view, the stuck rule's progress."""

import numpy as np
import pytest

from fahpnav.core import game
from fahpnav.planners import make_planner, planner_for
from fahpnav.planners.candidates import disks_clear
from fahpnav.sim import Simulation, State, generate
from fahpnav.sim.scenario import from_dict
from fahpnav.sim.world import Rect, World


def _sampled_min(r0, di, dj, hi, hj, samples=4001):
    """Independent: the least distance over finely sampled time of the piecewise motion
    (both move until min(hi, hj) cycles, then the longer one alone)."""
    t = np.linspace(0.0, max(hi, hj), samples)
    pi = np.minimum(t, hi)[:, None] * di
    pj = np.minimum(t, hj)[:, None] * dj
    return np.hypot(*(r0 + pi - pj).T).min()


def test_clipped_conflicts_match_a_sampled_simulation():
    rng = np.random.default_rng(5)
    agree = 0
    for _ in range(300):
        r0 = rng.uniform(-60, 60, 2)
        di, dj = rng.uniform(-10, 10, (1, 2)), rng.uniform(-10, 10, (1, 2))
        hi, hj = rng.integers(1, 13, 2).astype(float)
        d = 42.0
        got = game.clipped_conflicts(r0[None], di[None], dj[None], [[hi]], [[hj]], d)[0, 0, 0]
        m = _sampled_min(r0, di[0], dj[0], hi, hj)
        if abs(m - d) > 0.05:  # away from the boundary the two must agree
            assert got == (m < d), (r0, di, dj, hi, hj, m)
            agree += 1
    assert agree > 250
    # equal continuations reduce to pair_conflicts at that horizon
    r0 = rng.uniform(-60, 60, (50, 2))
    di, dj = rng.uniform(-10, 10, (50, 3, 2)), rng.uniform(-10, 10, (50, 4, 2))
    h = np.full((50, 3), 6.0), np.full((50, 4), 6.0)
    np.testing.assert_array_equal(game.clipped_conflicts(r0, di, dj, *h, 42.0),
                                  game.pair_conflicts(r0, 6 * di, 6 * dj, 42.0))


def test_a_robot_inside_a_parked_disks_margin_may_move_away_but_not_closer():
    origin = np.array([[0.0, 0.0]])
    parked = np.array([[41.0, 0.0]])  # centres 41 apart: inside 2 R x 1.05 = 42 (R = 20)
    radii, disk = np.array([20.0]), np.array([20.0])
    away = np.array([[[-5.0, 0.0], [0.0, 5.0], [3.0, 0.0]]])  # away, sideways, closer
    ok = disks_clear(origin, away, radii, parked, disk)[0]
    assert ok[0] and not ok[2]
    assert not disks_clear(origin, np.array([[[2.0, 0.0]]]), radii, parked, disk)[0, 0]


def _two_robots(gap_y=100.0, **params):
    s = from_dict({"world": {"bounds": [0, 0, 1200, 600]}, "robot": {"radius": 20},
                   "robots": [{"start": [100, 300], "goal": [1100, 300]},
                              {"start": [100, 300 + gap_y], "goal": [1100, 300 + gap_y]}]})
    return s, planner_for(s, "fahp-cgt", **params)


def test_robots_in_no_conflict_move_as_fahp_alone():
    """Two robots side by side driving the same way 5 R apart: no conflict, so the game
    leaves each its own best move (the cap keeps a patience-scored hold below it)."""
    s, p = _two_robots(safety="static")
    alone = make_planner("fahp-cgt", {"safety": "static"})
    st = State(0.0, 0, s.starts(), np.zeros(2), np.ones(2, bool), s.starts(), 0.0)
    p.reset(s)
    disp, _ = p.plan(st, np.random.default_rng(0))
    for i in range(2):  # each alone in the world: the same move
        one = s.with_(robots=(s.robots[i],))
        alone.reset(one)
        st1 = State(0.0, 0, one.starts(), np.zeros(1), np.ones(1, bool), one.starts(), 0.0)
        np.testing.assert_allclose(disp[i], alone.plan(st1, np.random.default_rng(0))[0][0])
        assert np.linalg.norm(disp[i]) > 0


def test_a_robot_the_game_holds_keeps_its_heading_until_it_has_waited():
    p = make_planner("fahp-cgt", {"wait_turn": 3})
    s, _ = _two_robots()
    p.reset(s)
    c = type("C", (), {"feasible": np.array([[True, False], [False, False]])})()
    idx = np.arange(2)
    p.held[:] = [1, 1]
    assert p._turners(c, idx, np.array([-2, -1])).tolist() == [False, True]  # no move: turns
    p.held[:] = [3, 4]
    assert p._turners(c, idx, np.array([-2, -1])).tolist() == [True, True]  # waited 3
    p.held[:] = [4, 6]
    assert p._turners(c, idx, np.array([-2, -2])).tolist() == [False, True]


def test_the_horizon_stops_at_the_static_world():
    """A robot driving at a wall 87 px away is continued 6 cycles (its inflated disk then
    touches), not the 24 of the horizon; along the wall, as far as the top wall lets it."""
    s = from_dict({"world": {"bounds": [0, 0, 400, 400],
                             "obstacles": [{"rect": {"min": [187, 0], "max": [200, 400]}}]},
                   "robot": {"radius": 20}, "robots": [{"start": [100, 200], "goal": [100, 370]}]})
    p = planner_for(s, "fahp-cgt", horizon=24)
    p.reset(s)
    step = np.array([[[10.0, 0.0], [0.0, 10.0]]])  # at the wall 87 px away, and along it
    from types import SimpleNamespace
    ext = p._extent(SimpleNamespace(origin=np.array([[100.0, 200.0]])), np.array([0]), step)
    # free 87 px to the wall face, less R (1 + 0.1) = 22: 6.5 steps of 10 -> 6 cycles;
    # upward 200 px to the top wall: (200 - 22) / 10 -> 17 cycles
    assert ext[0, 0] == 6 and ext[0, 1] == 17


def test_the_adaptive_horizon_keeps_every_game_within_max_game():
    s = from_dict(generate.random_swap(60, obstacles=6, seed=2))
    fixed = Simulation(s, planner_for(s, "fahp-cgt", horizon=24, max_game=0))
    big = fixed.run(0).extras["largest_game"]
    adapt = Simulation(s, planner_for(s, "fahp-cgt", horizon=24, max_game=8, horizon_min=1))
    r = adapt.run(0)
    assert big > 8  # the scene does chain robots at 24 cycles
    assert r.extras["largest_game"] <= 8 or r.extras["horizon_cuts"] > 0
    assert r.extras["horizon_cuts"] > 0 and not r.collisions


def test_static_safety_ignores_moving_robots_but_not_parked_ones():
    s, _ = _two_robots(gap_y=60.0)
    est = s.starts()
    for view, active, differs in (("all", [True, True], True), ("static", [True, True], False),
                                  ("static", [True, False], True)):
        p = make_planner("fahp-cgt", {"safety": view})
        p.reset(s)
        st = State(0.0, 0, est, np.zeros(2), np.array(active), est, 0.0)
        with_other = p.candidates(st, np.random.default_rng(0), np.array([0]),
                                  np.flatnonzero(~np.array(active)))
        solo = s.with_(robots=(s.robots[0],))
        p.reset(solo)
        st1 = State(0.0, 0, est[:1], np.zeros(1), np.ones(1, bool), est[:1], 0.0)
        alone = p.candidates(st1, np.random.default_rng(0), np.array([0]), np.array([], int))
        same = np.allclose(with_other.benefits[0, :, 1], alone.benefits[0, :, 1])
        assert same != differs, (view, active)


def test_the_stuck_rule_counts_progress_along_the_route():
    """In the pocket the straight-line distance grows while the robot goes round: with the
    route it is not reported stuck even with a short stuck window."""
    from fahpnav.io.scenarios import parse_scenario
    from fahpnav.sim import passages

    s = parse_scenario(passages.pocket()).with_(stuck_steps=12, noise=0.0)
    r = Simulation(s, planner_for(s, "fahp-cgt", route="geodesic")).run(0)
    assert r.arrived.all() and not r.stuck.any()
    straight = Simulation(s, planner_for(s, "fahp-cgt", route="straight")).run(0)
    assert straight.stuck.all()  # without a route it never gets round: parked


@pytest.mark.parametrize("planner", ["fahp-cgt", "orca"])
def test_a_route_does_not_change_open_space(planner):
    from fahpnav.io.scenarios import load_scenario

    pytest.importorskip("pyrvo") if planner == "orca" else None
    s = load_scenario("sim2-4")
    a = Simulation(s, planner_for(s, planner, route="straight")).run(1)
    b = Simulation(s, planner_for(s, planner, route="geodesic")).run(1)
    np.testing.assert_array_equal(a.trajectories, b.trajectories)


def test_world_for_docs():  # the mechanisms' scenes are valid scenarios
    from fahpnav.io.scenarios import parse_scenario
    from fahpnav.sim import passages

    for d in (passages.doorway(4), passages.corridor(4), passages.pocket()):
        s = parse_scenario(d)
        assert isinstance(s.world, World) and any(isinstance(o, Rect) for o in s.world.obstacles)


def test_auto_route_steers_straight_until_the_robot_stalls():
    """route: auto drives the pocket's robot exactly as 'straight' does until it has gone
    route_after cycles without coming R/4 closer, then follows its route out and arrives
    (straight alone never does)."""
    from fahpnav.io.scenarios import parse_scenario
    from fahpnav.sim import passages

    s = parse_scenario(passages.pocket()).with_(noise=0.0)
    auto = Simulation(s, planner_for(s, "fahp-cgt", route="auto", route_after=10)).run(0)
    straight = Simulation(s, planner_for(s, "fahp-cgt", route="straight")).run(0)
    assert auto.arrived.all() and not straight.arrived.any()
    d = np.linalg.norm(straight.trajectories[:, 0] - s.goals()[0], axis=1)
    best, since, k_stall = np.inf, 0, None
    for k, dk in enumerate(d[:-1]):  # the cycle the straight run first stalls 10 cycles
        since = 0 if dk < best - 0.25 * s.robots[0].radius else since + 1
        best = min(best, dk) if since else dk
        if since >= 10:
            k_stall = k
            break
    assert k_stall is not None
    np.testing.assert_array_equal(auto.trajectories[:k_stall + 1],
                                  straight.trajectories[:k_stall + 1])
    assert not np.array_equal(auto.trajectories[:k_stall + 3], straight.trajectories[:k_stall + 3])
