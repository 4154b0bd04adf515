"""FAHP-CGT: safety on seeded random scenes, the start-up safety check, the node budget."""

import numpy as np
import pytest

from fahpnav import cgt, game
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


def _group_game_reference(planner, c, idx, choice, seen):
    """One game over each whole range group (the paper's reading), built pair by pair with
    game.motion_conflicts: what the growing games must reproduce."""
    s = planner.s
    h = float(s.horizon)
    ref = choice.copy()
    for group in game.components(c.origin, s.interaction_range):
        if len(group) < 2:
            continue
        opts = [np.flatnonzero(c.feasible[a]) for a in group]
        ends = [np.vstack([c.points[a, m], c.origin[a]]) for a, m in zip(group, opts,
                                                                           strict=True)]
        pays = []
        for a, m in zip(group, opts, strict=True):
            hold = c.hold_score[a] * (cgt.PATIENCE ** planner.held[idx[a]] if len(m) else 1)
            pays.append(np.append(c.scores[a, m], hold))
        comp = {}
        for x in range(len(group)):
            for y in range(x + 1, len(group)):
                i, j = group[x], group[y]
                now = float(np.hypot(*(c.origin[i] - c.origin[j])))
                d = min(s.d_min, max(now * (1 - 1e-9), 2 * planner.radii[idx[i]]))
                ahead_i = c.origin[i] + h * (ends[x] - c.origin[i])
                ahead_j = c.origin[j] + h * (ends[y] - c.origin[j])
                ok = ~game.motion_conflicts(c.origin[i], ahead_i, c.origin[j], ahead_j, d)
                if not ok.all():
                    comp[(x, y)] = ok
        try:
            sol = game.solve(game.Game(tuple(pays), comp), s.rule)
        except game.InfeasibleGame:
            return None  # the one-step fallbacks differ by design: not compared
        for a, m, p in zip(group, opts, sol.choice, strict=True):
            ref[a] = m[p] if p < len(m) else -2
    seen.append(1)
    return ref


@pytest.mark.parametrize("name", ["sim2-8", "sim2-12", "sim3-3"])
@pytest.mark.parametrize("noise", [0.0, None])
def test_growing_games_equal_one_game_per_range_group(monkeypatch, name, noise):
    """The planner's games grow from conflicts; the choice must be the optimum of one game
    over each whole range group, cycle by cycle (utilitarian, the default rule)."""
    seen, mismatches = [], []
    play = cgt.FahpCgtPlanner._play

    def checked(self, k, c, idx, choice):
        before = choice.copy()
        play(self, k, c, idx, choice)
        ref = _group_game_reference(self, c, idx, before, seen)
        if ref is not None and not np.array_equal(ref, choice):
            mismatches.append(k)

    monkeypatch.setattr(cgt.FahpCgtPlanner, "_play", checked)
    r = simulate(load_scenario(name), make_planner("fahp-cgt"), seed=1, noise=noise)
    assert r.success and not mismatches and len(seen) > 20, (mismatches, len(seen))
