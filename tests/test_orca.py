"""The ORCA baseline (pyrvo): the planner interface, the paper's swaps, walls and obstacles."""

import importlib.util
import math
import sys

import numpy as np
import pytest
from planner_contract import check_planner

import fahpnav.planners.orca as orca
from fahpnav.experiments.run import run_scenario
from fahpnav.io.scenarios import load_scenario
from fahpnav.planners import make_planner
from fahpnav.sim.scenario import from_dict
from fahpnav.sim.world import Circle, Polygon, Rect, World

needs_pyrvo = pytest.mark.skipif(importlib.util.find_spec("pyrvo") is None,
                                 reason="pyrvo not installed (pip install 'fahpnav[orca]')")


# --------------------------------------------------------------------------- interface


@pytest.mark.parametrize("name", ["fahp", "fahp-cgt", pytest.param("orca", marks=needs_pyrvo)])
@pytest.mark.parametrize("scenario", ["sim2-4", "sim1-dist"])
def test_planner_contract(name, scenario):
    check_planner(lambda: make_planner(name), load_scenario(scenario))


class _Straight:
    """A correct toy planner: straight at the goal, one step at most."""

    name = "straight"

    def reset(self, scenario):
        self.goals, self.step = scenario.goals(), scenario.steps()

    def plan(self, state, rng):
        d = self.goals - state.est
        n = np.linalg.norm(d, axis=1, keepdims=True)
        d = d * np.minimum(1.0, self.step[:, None] / np.maximum(n, 1e-12))
        d[~state.active] = 0.0
        return d


class _MovesParked(_Straight):
    def plan(self, state, rng):
        return (self.goals - state.est) * 0 + 0.1 * self.step[:, None]


class _TooLong(_Straight):
    def plan(self, state, rng):
        return super().plan(state, rng) * 1.5


class _Unseeded(_Straight):
    def plan(self, state, rng):
        return super().plan(state, rng) * np.random.default_rng().uniform(0.5, 1.0)


class _Stateful(_Straight):
    calls = 0

    def plan(self, state, rng):
        self.calls += 1
        return super().plan(state, rng) / self.calls


def test_contract_accepts_a_correct_planner():
    check_planner(_Straight, load_scenario("sim2-4"))


@pytest.mark.parametrize("broken", [_MovesParked, _TooLong, _Unseeded, _Stateful])
def test_contract_catches_a_broken_planner(broken):
    with pytest.raises(AssertionError):
        check_planner(broken, load_scenario("sim2-4"))


def test_missing_pyrvo_is_one_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "pyrvo", None)  # import pyrvo -> ImportError
    with pytest.raises(ValueError, match=r"needs pyrvo: pip install 'fahpnav\[orca\]'"):
        orca.OrcaPlanner().reset(load_scenario("sim2-2"))


def test_bad_parameters_rejected():
    for kw in ({"time_horizon": 0}, {"max_neighbors": 0}, {"perturb": -1},
               {"radius_margin": "big"}, {"radius_margin": -0.1}):
        with pytest.raises(ValueError, match=f"orca.{next(iter(kw))}"):
            make_planner("orca", kw, "orca")


# --------------------------------------------------------------------------- behaviour


@needs_pyrvo
@pytest.mark.parametrize("name", ["sim2-2", "sim2-4"])
def test_paper_swaps_exact(name):
    res = run_scenario(load_scenario(name), seed=0, noise=0.0, planner=orca.OrcaPlanner())
    sm = res.summary()
    assert res.arrived.all() and not res.stuck.any()
    assert sm["mean_increase_pct"] < 2.0  # ANCHORS.md: +0.44% / +0.98%
    assert res.success  # with the default d_min clearance: no overlap at all
    assert res.scenario.dt == 0.25  # ORCA runs at the scenario's dt, like ours


def _one_robot(obstacle):
    return from_dict({"world": {"bounds": [0, 0, 400, 400], "obstacles": [obstacle]},
                      "robot": {"radius": 10},
                      "robots": [{"start": [50, 100], "goal": [350, 320]}]})


@needs_pyrvo
@pytest.mark.parametrize("obstacle", [
    {"rect": {"min": [180, 60], "max": [220, 280]}},
    {"polygon": [[180, 60], [220, 280], [180, 280]]},
    {"circle": {"center": [200, 170], "radius": 60}},
])
def test_obstacle_between_start_and_goal(obstacle):
    s = _one_robot(obstacle)
    blocked = s.world.segment_clearance(s.starts(), s.goals())[0] < s.robots[0].radius
    assert blocked  # the straight line runs through the obstacle
    res = run_scenario(s, seed=0, noise=0.0, planner=orca.OrcaPlanner())
    assert res.arrived[0] and not res.obstacle_collisions
    assert res.min_clearance[0] >= 0
    assert res.path_length[0] > res.straight_line[0] + 1  # it went round


@needs_pyrvo
def test_bounds_are_walls(monkeypatch):
    # Robot 0 drives 1 px above the bottom wall; robot 1 comes head-on just above it, so
    # ORCA's reciprocal dodge would push robot 0 through the wall if RVO2 did not know it.
    s = from_dict({"world": {"bounds": [0, 0, 300, 200]}, "robot": {"radius": 10},
                   "robots": [{"start": [20, 11], "goal": [280, 11]},
                              {"start": [280, 22], "goal": [20, 22]}]})
    res = run_scenario(s, seed=0, noise=0.0, planner=orca.OrcaPlanner())
    assert res.success and res.min_clearance.min() >= 0
    no_walls = orca.obstacle_polygons
    monkeypatch.setattr(orca, "obstacle_polygons", lambda w, n=16: no_walls(w, n)[:-1])
    blind = run_scenario(s, seed=0, noise=0.0, planner=orca.OrcaPlanner())
    assert blind.obstacle_collisions  # the check above can fail


def test_obstacle_polygons_orientation_and_circles():
    w = World((0, 0, 100, 50), (Rect((10, 10), (20, 20)), Circle((60, 25), 5),
                                Polygon(((30, 30), (30, 40), (40, 35)))))  # given clockwise
    polys = orca.obstacle_polygons(w, circle_sides=16)
    assert len(polys) == 4
    *inner, bounds = polys
    for p in inner:
        assert Polygon(tuple(p)).signed_area > 0  # counter-clockwise
    assert Polygon(tuple(bounds)).signed_area < 0  # clockwise: the enclosing boundary
    assert sorted(bounds) == [(0, 0), (0, 50), (100, 0), (100, 50)]
    circ = np.array(inner[2])
    assert len(circ) == 16
    # circumscribed: every edge is at least the radius from the centre (conservative)
    mids = (circ + np.roll(circ, -1, axis=0)) / 2
    assert np.linalg.norm(mids - (60, 25), axis=1).min() >= 5 - 1e-9
    unbounded = World((-math.inf, -math.inf, math.inf, math.inf), ())
    assert orca.obstacle_polygons(unbounded) == []


@needs_pyrvo
def test_parked_robots_stay_and_are_avoided():
    # robot 1 starts on its goal: parked from t = 0; robot 0's straight line runs through it
    s = from_dict({"world": {"bounds": [0, 0, 400, 200]}, "robot": {"radius": 10},
                   "robots": [{"start": [30, 100], "goal": [370, 100]},
                              {"start": [200, 101], "goal": [200, 101]}]})
    res = run_scenario(s, seed=0, noise=0.0, planner=orca.OrcaPlanner())
    assert res.arrived.all() and res.success
    assert np.allclose(res.trajectories[:, 1], [200, 101])


@needs_pyrvo
def test_same_seed_same_run_and_perturbation_uses_the_rng():
    s = load_scenario("sim2-8")
    a = run_scenario(s, seed=3, planner=orca.OrcaPlanner())
    b = run_scenario(s, seed=3, planner=orca.OrcaPlanner())
    assert np.array_equal(a.trajectories, b.trajectories)
    exact = [run_scenario(s, seed=k, noise=0.0, planner=orca.OrcaPlanner()).trajectories
             for k in (0, 1)]
    assert not np.array_equal(*exact)  # the perturbation comes from the run's generator
    plain = [run_scenario(s, seed=k, noise=0.0, planner=make_planner("orca", {"perturb": 0}))
             .trajectories for k in (0, 1)]
    assert np.array_equal(*plain)


@needs_pyrvo
def test_registered_and_runs_from_the_cli(cli):
    code, out, err = cli("run", "sim2-2", "--planner", "orca", "--noise", "0")
    assert code == 0, err
    assert "planner orca" in out and "arrived 2/2" in out
