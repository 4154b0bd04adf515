"""FAHP-CGT: safety on seeded random scenes, the start-up safety check, the node budget."""

import numpy as np
import pytest

from fahpnav import game
from fahpnav.io import load_scenario
from fahpnav.planners import make_planner
from fahpnav.scenario import from_dict
from fahpnav.sim import simulate


def _random_scene(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 11))  # 2-10 robots (issue 4)
    obstacles, pts = [], []
    for _ in range(int(rng.integers(0, 4))):
        c = rng.uniform(80, 320, 2)
        obstacles.append({"circle": {"center": c.tolist(), "radius": float(rng.uniform(10, 30))}})
    while len(pts) < 2 * n:  # starts and goals clear of obstacles and of each other
        p = rng.uniform(20, 380, 2)
        if all(np.hypot(*(p - q)) > 25 for q in pts) and all(
                np.hypot(*(p - np.array(o["circle"]["center"]))) > o["circle"]["radius"] + 12
                for o in obstacles):
            pts.append(p)
    return from_dict({
        "world": {"bounds": [0, 0, 400, 400], "obstacles": obstacles},
        "robot": {"radius": 10},
        "robots": [{"start": pts[i].tolist(), "goal": pts[n + i].tolist()} for i in range(n)],
        "sim": {"time_limit": 150, "stuck_steps": 120},
    })


@pytest.mark.parametrize("seed", range(200))
def test_random_scenes_never_overlap_and_always_end(seed):
    s = _random_scene(seed)
    r = simulate(s, make_planner("fahp-cgt"))
    assert not r.collisions and not r.obstacle_collisions
    assert r.steps <= int(np.ceil(s.time_limit / s.dt))
    assert np.all(r.arrived | r.stuck | (r.steps * s.dt >= s.time_limit - 1e-9))


def test_interaction_range_too_small_is_refused():
    s = load_scenario("sim2-2").with_(interaction_range=50.0)  # < 2 x 10 + 42
    with pytest.raises(ValueError, match="could collide within one step"):
        simulate(s, make_planner("fahp-cgt"))


def test_two_robot_swap_arrives_without_collision():
    r = simulate(load_scenario("sim2-2"), make_planner("fahp-cgt"), noise=0.0)
    assert r.success and r.summary()["min_separation"] >= 42.0 - 1e-9


def test_node_budget_falls_back_to_a_feasible_choice(monkeypatch):
    rng = np.random.default_rng(3)
    n, k = 8, 6
    pays = [rng.uniform(0.1, 1.0, k) for _ in range(n)]
    comp = {}
    for i in range(n):
        for j in range(i + 1, n):
            c = rng.random((k, k)) > 0.4
            c[-1, :] = c[:, -1] = True  # holding is always compatible
            comp[(i, j)] = c
    g = game.Game(tuple(pays), comp)
    exact = game.solve(g)
    monkeypatch.setattr(game, "NODE_LIMIT", 1)
    cheap = game.solve(g)
    assert exact.exact and not cheap.exact
    assert g.feasible(cheap.choice)
    assert cheap.losses.sum() >= exact.losses.sum() - 1e-12


@pytest.mark.parametrize("seed", range(0, 200, 10))
def test_anytime_games_never_overlap(monkeypatch, seed):
    """With every game of 3+ robots sent to the anytime method, random scenes still never
    overlap and always end (the anytime method is feasible by construction)."""
    monkeypatch.setattr(game, "MAX_EXACT_ROBOTS", 2)
    s = _random_scene(seed)
    p = make_planner("fahp-cgt")
    r = simulate(s, p)
    assert not r.collisions and not r.obstacle_collisions
    assert np.all(r.arrived | r.stuck | (r.steps * s.dt >= s.time_limit - 1e-9))
    if p.stats["largest_game"] > 2:
        assert p.stats["anytime_games"] > 0 and p.stats["inexact_games"] > 0
