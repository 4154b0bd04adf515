"""FAHP-CGT: safety on seeded random scenes, the start-up safety check, the node budget."""

import itertools

import numpy as np
import pytest

from fahpnav.core import game
from fahpnav.io.scenarios import load_scenario
from fahpnav.planners import fahp_cgt as cgt
from fahpnav.planners import make_planner, planner_for
from fahpnav.planners.game_round import pass_sides as _pass_sides
from fahpnav.sim import simulate
from fahpnav.sim.engine import Simulation
from fahpnav.sim.scenario import from_dict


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
    s = load_scenario("sim2-2").with_planner(interaction_range=50.0)  # < 2 x 10 + 42
    with pytest.raises(ValueError, match="could collide within one step"):
        simulate(s, planner_for(s))


def test_two_robot_swap_arrives_without_collision():
    r = simulate(load_scenario("sim2-2"), make_planner("fahp-cgt"), noise=0.0)
    assert r.success and r.summary()["min_separation"] >= 42.0 - 1e-9


def test_node_budget_falls_back_to_a_feasible_choice():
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
    assert exact.exact
    # the Python searches' budget (the compiled search off), then the compiled search's
    for limits in (game.Limits(node_limit=1, dfs_node_limit=0),
                   game.Limits(dfs_node_limit=exact.nodes // 2)):
        cheap = game.solve(g, limits=limits)
        assert not cheap.exact and g.feasible(cheap.choice)
        assert cheap.losses.sum() >= exact.losses.sum() - 1e-12


def test_compiled_search_settings_reach_the_solver_and_change_no_run():
    limits = make_planner("fahp-cgt", {"dfs_node_limit": 7, "dfs_cache_bits": 3}).config.limits()
    assert (limits.dfs_node_limit, limits.dfs_cache_bits) == (7, 3)
    # sim2-8 exact: the compiled search and the Python searches settle every game alike
    runs = [simulate(load_scenario("sim2-8"), make_planner("fahp-cgt", cfg), noise=0.0)
            for cfg in ({}, {"dfs_node_limit": 0})]
    assert np.array_equal(runs[0].trajectories, runs[1].trajectories)
    assert runs[0].success


def test_inexact_solves_count_the_games_that_grew():
    """A solve stopped by its budget in a game that then grew is counted too: its choice
    decided who joined the final game. sim2-8 (its noise, seed 0) with a 10-node budget:
    the 8 robots' games grow, and some stops happen in games that grow further (25 stops,
    21 final games inexact, when written); with the default budget none stops (the
    paper's largest search is 7,826 nodes, docs/benchmarks.md)."""
    counts = []
    for cfg in ({"dfs_node_limit": 10}, {}):
        s = load_scenario("sim2-8")
        p = planner_for(s, "fahp-cgt", **cfg)
        simulate(s, p, seed=0)
        counts.append((p.stats["inexact_solves"], p.stats["inexact_games"]))
    (searches, final), default = counts
    assert searches > final > 0
    assert default == (0, 0)


def test_jams_get_their_own_budget_and_smaller_games_keep_theirs():
    """A game of more than ``jam_robots`` robots is searched within ``jam_node_limit``
    nodes, a smaller one within ``dfs_node_limit``: sim2-8 (seed 0's noise) with a 10-node
    budget stops searches (the test above); the same 10 nodes for jams only stop them when
    its games are jams (jam_robots 1), and none when they are not (jam_robots 8: its games
    have at most 8 robots), and a 10-node budget for the rest then stops them again."""
    def stops(**cfg):
        s = load_scenario("sim2-8")
        p = planner_for(s, "fahp-cgt", **cfg)
        simulate(s, p, seed=0)
        return p.stats["inexact_solves"]

    small = stops(dfs_node_limit=10)
    assert small > 0
    assert stops(jam_robots=1, jam_node_limit=10) == small
    assert stops(jam_robots=7, jam_node_limit=10) > 0  # its 8-robot games: jams
    assert stops(jam_robots=8, jam_node_limit=10) == 0
    assert stops(jam_robots=8, jam_node_limit=10, dfs_node_limit=10) == small
    jam = make_planner("fahp-cgt", {"jam_robots": 5, "jam_node_limit": 9}).config.jam()
    assert jam is not None and jam[0] == 5 and jam[1].dfs_node_limit == 9
    # a jam that met no choice within its budget gets the full one (Limits.dfs_retry_limit)
    assert jam[1].dfs_retry_limit == cgt.FahpCgtConfig().dfs_node_limit
    # the other rules' searches go on in Python past the compiled budget: no jam budget
    assert make_planner("fahp-cgt", {"rule": "nash-loss"}).config.jam() is None


@pytest.mark.parametrize("seed", range(0, 200, 10))
def test_anytime_games_never_overlap(seed):
    """With every game of 3+ robots sent to the anytime method, random scenes still never
    overlap and always end (the anytime method is feasible by construction)."""
    s = _random_scene(seed)
    p = make_planner("fahp-cgt", {"max_exact_robots": 2})
    r = simulate(s, p)
    assert not r.collisions and not r.obstacle_collisions
    assert np.all(r.arrived | r.stuck | (r.steps * s.dt >= s.time_limit - 1e-9))
    if p.stats["largest_game"] > 2:
        assert p.stats["anytime_games"] > 0 and p.stats["inexact_games"] > 0


def _extents(world, o, ends, r, margin):
    """Cycles each move (row of ``ends``) can be continued from ``o`` before the disk of
    radius r (1 + margin) meets the static world: a ray per move, read to the world's end
    (independent of the planner's ray reach); at least 1."""
    step = ends - o
    length = np.hypot(step[:, 0], step[:, 1])
    free = world.raycast(o[None], np.arctan2(step[:, 1], step[:, 0])[None])[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        cyc = np.where(length > 0, np.floor((free - r * (1 + margin)) / length), np.inf)
    return np.maximum(1.0, cyc)


def _group_game_reference(planner, c, idx, choice, seen):
    """One game over each whole range group (the paper's reading), built pair by pair with
    game.clipped_conflicts and game.pass_side_ok: what the growing games must reproduce.
    Candidates, the slower goal-ward steps, hold (capped at the best move: hold_below_best);
    each move continued over the horizon as far as the static world lets it (horizon_clip);
    the strictest level only; one horizon for all (run with max_game 0)."""
    cfg = planner.config
    h = float(cfg.horizon)
    ref = choice.copy()
    f = np.asarray(cfg.slow_fractions)
    prev = planner.prev[idx]
    world = planner.s.world
    for group in game.components(c.origin, cfg.interaction_range):
        if len(group) < 2:
            continue
        ends, pays, opts, ext = [], [], [], []
        for a in group:
            m = np.flatnonzero(c.feasible[a])
            pts, u = [c.points[a, m]], [c.scores[a, m]]
            if c.feasible[a, 0]:
                pts.append(c.origin[a] + f[:, None] * (c.points[a, 0] - c.origin[a]))
                u.append(f * c.scores[a, 0] + (1 - f) * c.hold_score[a])
            hold = c.hold_score[a] * (cfg.patience ** planner.held[idx[a]] if len(m) else 1)
            moves = np.concatenate(u)
            if len(moves):
                hold = min(hold, moves.max())
            pts.append(c.origin[a][None])
            ends.append(np.vstack(pts))
            pays.append(np.append(moves, hold))
            opts.append(m)
            ext.append(np.minimum(h, _extents(world, c.origin[a], ends[-1],
                                              planner.radii[idx[a]], cfg.sweep_margin)))
        o = c.origin[group]
        now = np.linalg.norm(o[:, None] - o[None], axis=-1)
        r = planner.radii[idx[group]]
        d = np.minimum(cfg.d_min, np.maximum(now * (1 - 1e-9), r[:, None] + r[None]))
        sides = _pass_sides(o, prev[group], cfg.d_min)
        comp = {}
        for i, j in itertools.combinations(range(len(group)), 2):
            bad = game.clipped_conflicts(o[i] - o[j], (ends[i] - o[i])[None],
                                         (ends[j] - o[j])[None], ext[i][None], ext[j][None],
                                         d[i, j])[0]
            if bad.any():
                bad |= ~game.pass_side_ok(o[i], ends[i], o[j], ends[j], sides[i, j])
                comp[(i, j)] = ~bad
        try:
            sol = game.solve(game.Game(tuple(pays), comp), cfg.rule)
        except game.InfeasibleGame:
            return None  # the fallbacks differ by design: not compared
        for a, m, p, e in zip(group, opts, sol.choice, ends, strict=True):
            ref[a] = -2 if p == len(e) - 1 else (m[p] if p < len(m) else 0)
    seen.append(1)
    return ref


@pytest.mark.parametrize("name", ["sim2-8", "sim2-12", "sim3-3"])
@pytest.mark.parametrize("noise", [0.0, None])
def test_growing_games_equal_one_game_per_range_group(monkeypatch, name, noise):
    """The planner's games grow from conflicts; the choice must be the optimum of one game
    over each whole range group, cycle by cycle (utilitarian, the default rule)."""
    seen, mismatches = [], []
    play = cgt.FahpCgtPlanner._play

    def checked(self, k, c, idx, choice, disp):
        before = choice.copy()
        play(self, k, c, idx, choice, disp)
        ref = _group_game_reference(self, c, idx, before, seen)
        if ref is not None and not np.array_equal(ref, choice):
            mismatches.append(k)

    monkeypatch.setattr(cgt.FahpCgtPlanner, "_play", checked)
    p = make_planner("fahp-cgt", {"max_game": 0})  # one horizon for every pair
    r = simulate(load_scenario(name), p, seed=1, noise=noise)
    assert r.success and not mismatches and len(seen) > 20, (mismatches, len(seen))


def test_pass_sides_keep_a_clear_pass_and_default_to_the_right():

    # robot 0 drives +x; 1 and 2 come the other way, 60 px and 10 px to its right (-y)
    # and 3, 4 stand still, 4 dead ahead of 0
    origin = np.array([[0.0, 0.0], [200.0, -60.0], [200.0, -10.0], [0.0, 300.0], [300.0, 0.0]])
    prev = np.array([[10.0, 0.0], [-10.0, 0.0], [-10.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    s = _pass_sides(origin, prev, 42.0)
    assert s[0, 1] == s[1, 0] == -1  # 0 and 1 already pass clear (60 px), on the left: kept
    assert s[0, 2] == s[2, 0] == 1   # 10 px: a collision course, so they pass on the right
    assert s[0, 4] == 1  # driving straight at a robot that stands: the right
    assert s[3, 4] == 1  # neither moves: nothing decided, the right
    assert s[1, 3] == -1  # passing a standing robot clear on the left: kept


def test_two_robot_swap_passes_on_the_right():
    s = load_scenario("sim2-2")
    r = simulate(s, make_planner("fahp-cgt"), noise=0.0)
    y = r.trajectories[:, :, 1]
    # robot 0 drives +x from (70, 140), robot 1 -x: passing on the right = 0 below, 1 above
    assert r.success and y[:, 0].min() < 140 - 5 and y[:, 1].max() > 140 + 5
    assert y[:, 0].max() <= 140 + 1e-6 and y[:, 1].min() >= 140 - 1e-6


def test_games_offer_slower_goal_ward_steps():
    s = load_scenario("sim2-12")
    r = simulate(s, make_planner("fahp-cgt"), noise=0.0)
    assert r.success and not r.stuck.any()
    step = np.linalg.norm(np.diff(r.trajectories, axis=0), axis=2)
    full = s.steps()[0]
    short = (step > 1e-9) & (step < full - 1e-6)
    goal_left = np.linalg.norm(r.trajectories[:-1] - s.goals(), axis=2)
    assert np.any(short & (goal_left > full))  # a shorter step far from the goal: a game's yield


def test_batched_games_do_not_depend_on_the_block_size():
    """Small games are solved in blocks of ``batch_elems`` joint choices: one game per block
    gives the same run, bit for bit."""
    s = load_scenario("sim2-8")
    whole = simulate(s, make_planner("fahp-cgt"), seed=3)
    split = simulate(s, make_planner("fahp-cgt", {"batch_elems": 1}), seed=3)
    np.testing.assert_array_equal(whole.trajectories, split.trajectories)
    assert whole.extras["games"] > 10


def test_a_robot_alone_does_not_depend_on_the_games_settings():
    """``FahpCgtConfig.GAME_ONLY``: a robot driving alone plays no game, so changing any
    of those fields leaves its run as it is (reproduce shares alone runs on this)."""
    from fahpnav.planners.fahp_cgt import FahpCgtConfig
    from fahpnav.planners.orca import OrcaConfig
    from fahpnav.planners.registry import planner_for

    s = load_scenario("sim3-1")
    solo = s.with_(robots=s.robots[:1])
    changed = {"rule": "nash-loss", "batch_robots": 1, "batch_elems": 7, "node_limit": 3,
               "enumerate_limit": 0, "bucket_limit": 0, "max_exact_robots": 1,
               "dfs_node_limit": 0, "dfs_cache_bits": 1, "jam_robots": 0,
               "jam_node_limit": 1}
    assert set(changed) == FahpCgtConfig.GAME_ONLY
    base = Simulation(solo, planner_for(solo, "fahp-cgt")).run(0)
    for key, value in changed.items():
        sim = Simulation(solo, planner_for(solo, "fahp-cgt", **{key: value}))
        res = sim.run(0)
        assert np.array_equal(res.trajectories, base.trajectories), key
        assert sim.planner.stats["games"] == 0
    base_key = FahpCgtConfig().solo_key()
    assert FahpCgtConfig.from_params(changed).solo_key() == base_key
    assert FahpCgtConfig.from_params({"horizon": 3}).solo_key() != base_key
    assert FahpCgtConfig.from_params({"profile": "paper"}).solo_key() != base_key
    assert OrcaConfig().solo_key() == tuple((k, repr(v)) for k, v in
                                            OrcaConfig().to_dict().items())  # no game fields


@pytest.mark.parametrize("seed", range(5))
def test_a_games_pairs_are_those_a_scan_of_every_pair_finds(seed):
    """``Round.within`` finds a game's pairs through its members' own pairs; the reference
    is the scan of every pair of the cycle it replaced (both robots among the members),
    on random pair sets (a k-d tree's, as ``_pairs`` gives them) and member sets, sorted
    or not."""
    from scipy.spatial import cKDTree

    from fahpnav.planners.game_round import Round

    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 60))
    pairs = cKDTree(rng.uniform(0, 10, (n, 2))).query_pairs(2.5, output_type="ndarray")
    strat = np.ones((n, 3), bool)
    ctx = Round(np.zeros((n, 2)), np.zeros((n, 3, 2)), strat, np.ones(n), pairs,
                np.zeros(len(pairs)), np.zeros((n, 3)), 2.0, 1.0, "utilitarian")
    for _ in range(30):
        members = rng.choice(n, int(rng.integers(1, n + 1)), replace=False)
        inn = np.zeros(n, bool)
        inn[members] = True
        scan = np.flatnonzero(inn[pairs[:, 0]] & inn[pairs[:, 1]])
        got = ctx.within(members if rng.random() < 0.5 else np.sort(members))
        np.testing.assert_array_equal(got, scan)
    assert len(pairs)  # the seeds give pairs to find


def test_groups_lists_each_labels_members_ascending_by_smallest_member():
    """``groups``: the reference is the definition, by sets and a plain sort: for each
    label >= 0 its members ascending, the groups ordered by their smallest member; -1 is
    in no group."""
    from fahpnav.planners.game_round import groups

    rng = np.random.default_rng(11)
    for _ in range(200):
        n = int(rng.integers(1, 120))
        label = np.where(rng.random(n) < 0.6, -1, rng.integers(0, 15, n))
        want = sorted((sorted(np.flatnonzero(label == v).tolist())
                       for v in set(label.tolist()) - {-1}), key=lambda m: m[0])
        got = groups(label)
        assert [m.tolist() for m in got] == want
        assert all(m.dtype.kind == "i" for m in got)
    assert groups(np.full(4, -1)) == []


def _grow_every_pair(planner, ctx, pairs, group, strat, pay, solved):
    """The reference for ``_grow``: its loop as it was before bfecb1d, which tested every
    pair outside the games each round (the stats left out)."""
    from fahpnav.core.spatial import component_labels
    from fahpnav.planners.game_round import groups, zero_loss

    cfg, n = planner.config, len(strat)
    cur = zero_loss(np.where(strat, pay, -np.inf), group)
    label = np.full(n, -1)
    a, b = pairs[:, 0], pairs[:, 1]
    while True:
        inside = (label[a] >= 0) & (label[a] == label[b])
        ps = np.flatnonzero(~inside)
        clash = ctx.clash(ps, cur)
        if not clash.any():
            return cur, label, solved
        edges = np.vstack([pairs[ps[clash]], pairs[inside]])
        in_game = np.zeros(n, bool)
        in_game[edges.ravel()] = True
        label = np.where(in_game, component_labels(n, edges), -1)
        games = groups(label)
        fresh = [m for m in games if tuple(m.tolist()) not in solved]
        if cfg.rule == "utilitarian":
            for size in range(2, min(cfg.batch_robots, planner.limits.max_exact_robots) + 1):
                solved.update(ctx.settle_batch([m for m in fresh if len(m) == size]))
        for members in fresh:
            key = tuple(members.tolist())
            if key not in solved:
                solved[key] = ctx.settle(members)
        for members in games:
            cur[members] = solved[tuple(members.tolist())][0]


@pytest.mark.parametrize("name", ["sim2-12", "sim2-8", "random-swap-60"])
def test_rounds_that_retest_only_changed_pairs_grow_the_same_games(name):
    """``_grow`` tests again only the pairs a changed strategy touches: on every call of
    whole runs, the same strategies, games and settled games as the loop that tests every
    pair outside the games each round (``_grow_every_pair``), on the same round."""
    from fahpnav.sim import generate

    s = (from_dict(generate.random_swap(60, obstacles=12, seed=1)) if name.startswith("random")
         else load_scenario(name))
    calls = []

    class Both(cgt.FahpCgtPlanner):
        def _grow(self, ctx, pairs, group, strat, pay, solved):
            ref = _grow_every_pair(self, ctx, pairs, group, strat, pay, dict(solved))
            cur, label, got = super()._grow(ctx, pairs, group, strat, pay, solved)
            np.testing.assert_array_equal(cur, ref[0])
            np.testing.assert_array_equal(label, ref[1])
            assert got.keys() == ref[2].keys()
            calls.append((label >= 0).sum())
            return cur, label, got

    res = Simulation(s, Both(planner_for(s, "fahp-cgt").base)).run(0)
    assert res.arrived.all()
    assert len(calls) > 20 and max(calls) >= 3  # games of several robots were grown
