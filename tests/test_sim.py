"""The simulator: determinism, continuous collision checks, stuck detection, Simulation I."""

import numpy as np
import pytest

from fahpnav.io.scenarios import load_scenario
from fahpnav.planners import make_planner, planner_for
from fahpnav.sim import simulate
from fahpnav.sim.scenario import from_dict


class Straight:
    """Test planner: every robot drives straight at its goal, blind to everything."""

    name = "straight"

    def reset(self, scenario):
        self.goals = scenario.goals()

    def plan(self, state, rng):
        return self.goals - state.est


def _swap(noise=0.0, obstacles=()):
    return from_dict({
        "world": {"bounds": [0, 0, 400, 200], "obstacles": list(obstacles)},
        "robot": {"radius": 10},
        "robots": [{"start": [30, 100], "goal": [370, 100]},
                   {"start": [370, 100], "goal": [30, 100]}],
        "noise": {"sigma": noise},
    })


def test_head_on_pass_through_is_a_collision():
    # Both end up at their goals; only a continuous check sees them pass through each other.
    r = simulate(_swap(), Straight())
    assert r.arrived.all()
    assert r.collisions and r.summary()["collisions"] == 1
    assert r.summary()["deepest_overlap"] == pytest.approx(20.0)  # centres coincide: 2R
    assert not r.success


def test_obstacle_crossing_is_reported():
    r = simulate(_swap(obstacles=[{"rect": {"min": [195, 0], "max": [205, 150]}}]), Straight())
    assert r.obstacle_collisions
    # deepest with the centre mid-wall, 5 inside: the disk overlaps R + 5
    assert max(e["depth"] for e in r.obstacle_collisions) == pytest.approx(15.0)


def test_same_seed_same_run_bit_for_bit():
    s = load_scenario("sim1-safety")
    a = simulate(s, make_planner("fahp"), seed=5)
    b = simulate(s, make_planner("fahp"), seed=5)
    c = simulate(s, make_planner("fahp"), seed=6)
    np.testing.assert_array_equal(a.trajectories, b.trajectories)
    assert not np.array_equal(a.trajectories[: len(c.trajectories)][:5],
                              c.trajectories[:5]) or len(a.trajectories) != len(c.trajectories)


def test_unreachable_goal_is_reported_stuck_not_looped():
    # the goal sits in a walled pocket the robot cannot enter
    s = from_dict({
        "world": {"bounds": [0, 0, 200, 200], "obstacles": [
            {"rect": {"min": [130, 60], "max": [140, 140]}},
            {"rect": {"min": [130, 140], "max": [190, 150]}},
            {"rect": {"min": [130, 50], "max": [190, 60]}},
            {"rect": {"min": [180, 60], "max": [190, 140]}}]},
        "robot": {"radius": 5},
        "robots": [{"start": [20, 100], "goal": [160, 100]}],
        "sim": {"stuck_steps": 60},
    })
    r = simulate(s, make_planner("fahp"))
    assert r.stuck[0] and not r.arrived[0]
    assert r.steps * s.dt < s.time_limit
    assert not r.obstacle_collisions


def test_simulation_one_dist_shorter_safety_safer():
    # Issue 3: both arrive without collision; RM_dist shorter, RM_safety safer (paper 5.1)
    for seed in (0, 1):
        sd, ss = load_scenario("sim1-dist"), load_scenario("sim1-safety")
        d = simulate(sd, planner_for(sd), seed=seed)  # the file's preference
        s = simulate(ss, planner_for(ss), seed=seed)
        for r in (d, s):
            assert r.success and not r.stuck.any()
        assert d.path_length[0] < s.path_length[0]
        assert s.safety[0] > d.safety[0]


def test_safety_score_is_the_clipped_ratio():
    """``safety_score`` is 100 x clip(edge / 2R, 0, 1) (its docstring), written without
    np.clip's dispatch: np.clip's values on every kind of input (NaN stays NaN, +-inf
    saturate); a -0.0 may come out +0.0, which equals it."""
    from fahpnav.sim.result import safety_score

    rng = np.random.default_rng(0)
    x = rng.normal(size=50_000) * 30
    x[::7], x[::11], x[::13], x[::17], x[::19] = -0.0, 0.0, np.nan, np.inf, -np.inf
    r = np.abs(rng.normal(size=50_000)) + 0.1
    ref = 100.0 * np.clip(x / (2.0 * r), 0.0, 1.0)
    got = safety_score(x, r)
    assert np.array_equal(ref, got, equal_nan=True)
    assert got[1] == 100.0 * min(max(x[1] / (2 * r[1]), 0.0), 1.0)
    assert safety_score(np.array([3.0, -1.0, 50.0]), 2.0).tolist() == [75.0, 0.0, 100.0]
