"""Tests of fahpnav.core.game: exact solver vs brute force, motion conflicts, components, rules."""

from __future__ import annotations

import functools
import importlib.util
import itertools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fahpnav.core.game as fg
from fahpnav.core.game import (
    LIMITS,
    RULES,
    Game,
    InfeasibleGame,
    Limits,
    components,
    motion_conflicts,
    pass_side_ok,
    solve,
    solve_brute_force,
)
from fahpnav.core.game.model import _Quantised

_spec = importlib.util.spec_from_file_location(
    "bench_game", Path(__file__).resolve().parents[1] / "benchmarks" / "bench_game.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)


def random_game(rng: np.random.Generator, max_robots: int = 5, max_k: int = 5) -> Game:
    """Payoffs on a coarse grid (many exact ties, several strategies tied at the best),
    normalised per robot; random pairwise compatibilities, sometimes none, sometimes dense."""
    n = int(rng.integers(2, max_robots + 1))
    ks = rng.integers(2, max_k + 1, n)
    grid = int(rng.integers(2, 6))
    pay = [rng.integers(1, grid + 1, k).astype(float) for k in ks]
    comp = {}
    for i, j in itertools.combinations(range(n), 2):
        if rng.random() < 0.7:
            comp[(i, j)] = rng.random((ks[i], ks[j])) < rng.uniform(0.2, 1.0)
    return Game(tuple(p / p.sum() for p in pay), comp)


def outcome(game: Game, rule: str, fn):
    try:
        s = fn(game, rule)
    except InfeasibleGame:
        return None
    return s.choice, s.objective


# The methods solve can use: enumeration (small games), the compiled search (sum searches)
# and, with it off, reduction and the Python searches.
METHODS = {"enumerate": Limits(), "compiled": Limits(enumerate_limit=0),
           "python": Limits(enumerate_limit=0, dfs_node_limit=0)}


@pytest.mark.parametrize("rule", RULES)
@pytest.mark.parametrize("method", METHODS)
def test_solve_equals_brute_force_on_random_games(rule, method):
    limited = functools.partial(solve, limits=METHODS[method])
    rng = np.random.default_rng(12345)
    infeasible = 0
    for _ in range(250):
        g = random_game(rng)
        want = outcome(g, rule, solve_brute_force)
        assert outcome(g, rule, limited) == want
        infeasible += want is None
    assert 0 < infeasible < 200  # both branches exercised


@pytest.mark.parametrize("limit", [1, 8, 30])
def test_cached_search_stays_exact_without_bucket_elimination(limit):
    # Tiny bucket tables rule bucket elimination out (or leave it to the smallest games):
    # the cached branch and bound, with real backtracking, must give the same answers.
    # (enumerate_limit 0: the searches, not the enumeration)
    limited = functools.partial(solve, limits=Limits(bucket_limit=limit, enumerate_limit=0,
                                                     dfs_node_limit=0))
    rng = np.random.default_rng(limit)
    for _ in range(60):
        g = random_game(rng, max_robots=6, max_k=4)
        for rule in RULES:
            assert outcome(g, rule, limited) == outcome(g, rule, solve_brute_force)


@pytest.mark.parametrize("make", [bench.all_meet, bench.random_crowd, bench.jam])
@pytest.mark.parametrize("method", METHODS)
def test_solve_equals_brute_force_on_geometric_games(make, method):
    limited = functools.partial(solve, limits=METHODS[method])
    for seed in range(2):
        g = make(2, seed) if make is bench.jam else make(3, seed)
        assert g.compatible  # the crowd is constrained
        for rule in RULES:
            assert outcome(g, rule, limited) == outcome(g, rule, solve_brute_force)


def test_all_meet_12_solution_is_feasible_and_moves_someone():
    g = bench.all_meet(12, 0)
    assert sorted(g.compatible) == sorted([(i, i + 1) for i in range(11)] + [(0, 11)])
    for rule in RULES:
        s = solve(g, rule)
        assert g.feasible(s.choice)
        assert any(c != len(u) - 1 for c, u in zip(s.choice, g.payoffs, strict=True))
        # everybody moving straight in (strategy 6) collides: the game has to arbitrate
        assert not g.feasible([6] * 12)


def _sampled_min_distance(p_i, e_i, p_j, e_j, ts):
    a = p_i + ts[:, None] * (e_i - p_i)
    b = p_j + ts[:, None] * (e_j - p_j)
    return np.linalg.norm(a - b, axis=1).min()


def test_motion_conflicts_matches_dense_time_sampling():
    rng = np.random.default_rng(7)
    ts = np.linspace(0.0, 1.0, 2001)
    d_min, seen = 40.0, {True: 0, False: 0}
    for _ in range(60):
        p_i = rng.uniform(-5, 5, 2)
        th = rng.uniform(0, 2 * np.pi)
        p_j = p_i + rng.uniform(25, 70) * np.array([np.cos(th), np.sin(th)])
        ends_i = p_i + rng.uniform(-20, 20, (6, 2))
        ends_j = p_j + rng.uniform(-20, 20, (5, 2))
        got = motion_conflicts(p_i, ends_i, p_j, ends_j, d_min)
        assert got.shape == (6, 5)
        for a, b in itertools.product(range(6), range(5)):
            m = _sampled_min_distance(p_i, ends_i[a], p_j, ends_j[b], ts)
            speed = np.linalg.norm((ends_i[a] - p_i) - (ends_j[b] - p_j))
            margin = speed / 2000 + 1e-9  # sampling can overshoot the true minimum by this
            if m < d_min or m > d_min + margin:
                assert got[a, b] == (m < d_min)
                seen[bool(got[a, b])] += 1
    assert min(seen.values()) > 300  # plenty of both outcomes, few undecided


def test_head_on_swap_conflicts_although_end_points_are_far_apart():
    # Robots at (0,0) and (100,0) swap places: start and end points are 100 px apart (> 40),
    # so the end-point test of eq. 23 accepts it, but they pass through each other at t=0.5.
    p_i, p_j = np.array([0.0, 0.0]), np.array([100.0, 0.0])
    ends_i, ends_j = np.array([[100.0, 0.0], p_i]), np.array([[0.0, 0.0], p_j])
    c = motion_conflicts(p_i, ends_i, p_j, ends_j, 40.0)
    assert np.linalg.norm(ends_i[0] - ends_j[0]) > 40  # end points alone look fine
    assert c[0, 0]  # ... but the swap collides
    assert not c[1, 1]  # both hold: 100 px apart
    assert c[0, 1] and c[1, 0]  # driving into a holding robot collides too


def test_motion_conflicts_parallel_and_static_cases():
    p_i, p_j = np.array([0.0, 0.0]), np.array([0.0, 50.0])
    same = np.array([[30.0, 0.0]])
    assert not motion_conflicts(p_i, same, p_j, same + p_j, 40.0)[0, 0]  # side by side, 50 px
    assert motion_conflicts(p_i, same, p_j, same + p_j, 50.1)[0, 0]
    # closest approach strictly inside the step (t* = 0.5), not at an end point
    ends_i, ends_j = np.array([[20.0, 0.0]]), np.array([[-20.0, 50.0]])
    p_j = np.array([20.0, 50.0])
    assert motion_conflicts(np.zeros(2), ends_i, p_j, ends_j, 50.5)[0, 0]
    assert not motion_conflicts(np.zeros(2), ends_i, p_j, ends_j, 49.5)[0, 0]


def test_pass_side_ok_tells_right_from_left_and_is_symmetric():
    # Head-on along x: i at the origin heading +x, j at (100, 0) heading -x.
    p_i, p_j = np.zeros(2), np.array([100.0, 0.0])
    right_i = np.array([[10.0, -3.0], [10.0, 3.0], [10.0, 0.0], [0.0, 0.0]])  # right, left,
    right_j = p_j + np.array([[-10.0, 3.0], [-10.0, -3.0], [-10.0, 0.0], [0.0, 0.0]])  # ahead, hold
    ok = pass_side_ok(p_i, right_i, p_j, right_j, 1.0)
    assert ok[0, 0] and not ok[1, 1]  # both swerve right: allowed; both left: not
    assert ok[2, 2] and ok[3, 3]  # dead ahead (cross 0) and both holding: not a wrong turn
    assert not pass_side_ok(p_i, right_i, p_j, right_j, -1.0)[0, 0]  # left side demanded
    assert pass_side_ok(p_i, right_i, p_j, right_j, 0.0).all()
    # swapping the roles of i and j transposes the answer
    np.testing.assert_array_equal(pass_side_ok(p_j, right_j, p_i, right_i, 1.0), ok.T)
    # moving apart is never a wrong turn
    away_i, away_j = np.array([[-10.0, 3.0]]), p_j + np.array([[10.0, 3.0]])
    assert pass_side_ok(p_i, away_i, p_j, away_j, 1.0).all()


def test_from_motion_per_pair_d_min_and_extra_mask():
    pos = np.array([[0.0, 0.0], [45.0, 0.0], [300.0, 0.0]])
    ends = [np.array([p + [4.0, 0.0], p]) for p in pos]  # each moves 4 px along +x, or holds
    pay = [np.array([1.0, 0.5])] * 3
    assert (0, 1) not in Game.from_motion(pos, ends, pay, 40.0).compatible  # 41 apart at worst
    dm = np.full((3, 3), 40.0)
    dm[0, 1] = 42.0
    g = Game.from_motion(pos, ends, pay, dm)
    np.testing.assert_array_equal(g.compatible[(0, 1)], [[True, False], [True, True]])
    assert (0, 2) not in g.compatible and (1, 2) not in g.compatible
    seen = []

    def also(i, j):
        seen.append((i, j))
        return np.array([[True, True], [True, False]])

    g2 = Game.from_motion(pos, ends, pay, dm, also)
    assert seen == [(0, 1)]  # asked only where the motion already conflicts
    assert not g2.compatible[(0, 1)][1, 1]


def test_components_chain_and_order():
    pos = np.array([[500.0, 0.0], [0.0, 0.0], [100.0, 0.0], [50.0, 0.0], [560.0, 0.0]])
    # 1-3-2 is a chain (50 px hops, ends 100 px apart): one component; 0-4 another
    assert components(pos, 60.0) == [[0, 4], [1, 2, 3]]
    assert components(pos, 40.0) == [[0], [1], [2], [3], [4]]
    assert components(pos, 50.0) == [[0], [1, 2, 3], [4]]  # distance <= range joins
    assert components(np.zeros((0, 2)), 10.0) == []


def test_nash_loss_prefers_zero_product_with_min_sum():
    # Strategies: robot 0 (a, b, hold) = (.5, .45, .05), d0 = .5;
    #             robot 1 (a, b, c, hold) = (.5, .45, .25, .05), d1 = .5.
    # 0a is compatible only with 1c and 1-hold; 1a only with 0-hold; 0b not with 1a.
    # Feasible choices with a zero loss (product 0):
    #   (0a, 1c): losses (0, .25), sum .25   <- expected nash-loss answer (0, 2)
    #   (0a, 1h): losses (0, .45), sum .45;  (0h, 1a): losses (.45, 0), sum .45
    # The min-sum choice (0b, 1b), losses (.05, .05), sum .10, has product .0025 > 0.
    comp = np.array([[0, 0, 1, 1], [0, 1, 1, 1], [1, 1, 1, 1]], bool)
    g = Game((np.array([0.5, 0.45, 0.05]), np.array([0.5, 0.45, 0.25, 0.05])), {(0, 1): comp})
    s = solve(g, "nash-loss")
    assert s.choice == (0, 2) and s.objective == 0.0
    np.testing.assert_allclose(s.losses, [0.0, 0.25])
    assert solve(g, "utilitarian").choice == (1, 1)
    # gains over hold: (b, b) .4 * .4 = .16 beats (a, c) .45 * .2 = .09
    assert solve(g, "nash-bargaining").choice == (1, 1)
    for rule in RULES:
        assert outcome(g, rule, solve) == outcome(g, rule, solve_brute_force)


def test_ties_go_to_robot_order_then_index():
    # (move, hold) and (hold, move) tie on every objective: robot 0 gets the smaller loss.
    u = np.array([0.6, 0.4])
    g = Game((u, u), {(0, 1): np.array([[0, 1], [1, 1]], bool)})
    for rule in ("utilitarian", "nash-loss"):
        assert solve(g, rule).choice == (0, 1)
    # Only (1, 1), losses (.2, .1), and (2, 2), losses (.1, .2), are feasible: equal sums and
    # products; the loss vector decides (robot 0 first) before the index tuple would.
    g = Game((np.array([0.5, 0.3, 0.4]), np.array([0.5, 0.4, 0.3])),
             {(0, 1): np.eye(3, dtype=bool) & (np.arange(3) > 0)})
    for rule in ("utilitarian", "nash-loss"):
        assert solve(g, rule).choice == (2, 2) == solve_brute_force(g, rule).choice
    # payoffs equal to within TIE_TOL are a tie: the lower index wins
    g = Game((np.array([0.3, 0.3 + 1e-15, 0.1]),))
    assert solve(g).choice == (0,)


def test_nash_loss_without_any_zero_loss_choice_minimises_product():
    # Both best moves are incompatible with everything: products are all positive.
    u0, u1 = np.array([0.5, 0.3, 0.2, 0.1]), np.array([0.5, 0.35, 0.1, 0.05])
    comp = np.ones((4, 4), bool)
    comp[0, :] = comp[:, 0] = False
    comp[1, 1] = False
    g = Game((u0, u1), {(0, 1): comp})
    s = solve(g, "nash-loss")
    assert s.objective > 0
    assert outcome(g, "nash-loss", solve) == outcome(g, "nash-loss", solve_brute_force)


def test_nash_bargaining_is_individually_rational():
    rng = np.random.default_rng(3)
    games = [random_game(rng) for _ in range(80)] + [bench.random_crowd(8, s) for s in range(3)]
    for g in games:
        try:
            s = solve(g, "nash-bargaining")
        except InfeasibleGame:
            continue
        hold = np.array([u[-1] for u in g.payoffs])
        assert np.all(s.payoffs >= hold - 1e-9)


def test_infeasible_when_all_hold_conflicts():
    pos = np.array([[0.0, 0.0], [30.0, 0.0]])  # 30 px apart, d_min 40: overlapping already
    ends = bench.candidates(pos, np.array([0.0, np.pi]))
    pay = [np.full(len(e), 1 / len(e)) for e in ends]
    g = Game.from_motion(pos, ends, pay, 40.0)
    for rule in RULES:
        with pytest.raises(InfeasibleGame):
            solve(g, rule)
        with pytest.raises(InfeasibleGame):
            solve_brute_force(g, rule)
    assert issubclass(InfeasibleGame, ValueError)


def test_game_validation():
    with pytest.raises(ValueError):
        Game((np.ones(2), np.ones(3)), {(1, 0): np.ones((3, 2), bool)})
    with pytest.raises(ValueError):
        Game((np.ones(2), np.ones(3)), {(0, 1): np.ones((3, 2), bool)})
    with pytest.raises(ValueError):
        solve(Game((np.ones(2),)), "nash")
    assert solve(Game(()), "nash-loss").choice == ()


@st.composite
def games_with_feasible_hold(draw):
    n = draw(st.integers(1, 4))
    ks = [draw(st.integers(1, 4)) for _ in range(n)]
    pay = tuple(np.array(draw(st.lists(st.floats(0.01, 1.0), min_size=k, max_size=k)))
                for k in ks)
    comp = {}
    for i, j in itertools.combinations(range(n), 2):
        flat = draw(st.lists(st.booleans(), min_size=ks[i] * ks[j], max_size=ks[i] * ks[j]))
        c = np.array(flat, bool).reshape(ks[i], ks[j])
        c[-1, -1] = True  # everybody holding is allowed
        comp[(i, j)] = c
    return Game(pay, comp)


@settings(max_examples=150, deadline=None)
@given(games_with_feasible_hold(), st.sampled_from(RULES))
def test_solution_is_feasible_and_no_worse_than_all_hold(g, rule):
    s = solve(g, rule)
    assert g.feasible(s.choice)
    hold = tuple(len(u) - 1 for u in g.payoffs)
    loss_hold = np.array([u.max() - u[-1] for u in g.payoffs])
    if rule == "utilitarian":
        assert s.objective <= loss_hold.sum() + 1e-9
    elif rule == "nash-loss":
        assert s.objective <= np.prod(loss_hold) * (1 + 1e-9) + 1e-300
    else:
        assert s.objective >= -1e-9  # all-hold has product 0
    assert outcome(g, rule, solve) == outcome(g, rule, solve_brute_force)
    assert g.feasible(hold)


# The 12-robot game that made the previous solver stop at its node budget (it ran 347 s
# before there was one) although a feasible choice is easy to find: recorded in the exact
# Sim II swap, robots on a ring, each constrained with its neighbours i +- 1 and i +- 2
# (a ring of width 4: bucket elimination would need tables of 13^5 entries, more than
# BUCKET_LIMIT, and its mini-bucket bound lost the infeasibility). 14 candidates + hold,
# payoffs repeating with period 3 (rounded to 6 decimals here); RING_NEXT[a] / RING_SECOND[a]:
# bit mask of the strategies of robot i + 1 / i + 2 compatible with strategy a of robot i.
RING_PAYOFFS = (
    (0.095853, 0.054791, 0.063141, 0.072133, 0.081058, 0.089208, 0.095927, 0.089061, 0.080835,
     0.071845, 0.062805, 0.054425, 0.047266, 0.041654, 0.020827),
    (0.095852, 0.054788, 0.063139, 0.072131, 0.081056, 0.089207, 0.095927, 0.089064, 0.080837,
     0.071846, 0.062806, 0.054426, 0.047267, 0.041655, 0.020828),
    (0.095858, 0.054793, 0.063144, 0.072136, 0.081062, 0.089212, 0.095927, 0.089059, 0.080832,
     0.071842, 0.062801, 0.054421, 0.047262, 0.041651, 0.020825),
)
RING_NEXT = (24638, 30, 14, 14, 14, 16414, 24638, 28799, 30975, 32767, 32767, 32767, 32767,
             32767, 16639)
RING_SECOND = (32767, 25087, 28927, 28927, 32255, 32767, 32767, 32767, 32767, 32767, 32767,
               32767, 32767, 32767, 32767)


def recorded_ring(n: int = 12) -> Game:
    rows = [np.array([[m >> b & 1 for b in range(15)] for m in masks], bool)
            for masks in (RING_NEXT, RING_SECOND)]
    comp = {}
    for i in range(n):
        for d, c in ((1, rows[0]), (2, rows[1])):
            j = (i + d) % n
            comp[(i, j) if i < j else (j, i)] = c if i < j else c.T
    return Game(tuple(np.array(RING_PAYOFFS[i % 3]) for i in range(n)), comp)


def sub_game(g: Game, robots) -> Game:
    """The game of some of the robots, with the constraints among them."""
    at = {r: x for x, r in enumerate(robots)}
    comp = {(at[i], at[j]): c for (i, j), c in g.compatible.items() if i in at and j in at}
    comp = {(a, b) if a < b else (b, a): c if a < b else c.T for (a, b), c in comp.items()}
    return Game(tuple(g.payoffs[r] for r in robots), comp)


def best_payoff_sum(g: Game) -> float:
    """Utilitarian optimum by broadcasting over every joint choice (small games only)."""
    n, shape = g.n, [u.size for u in g.payoffs]
    tot, ok = np.zeros(shape), np.ones(shape, bool)
    for i, u in enumerate(g.payoffs):
        tot += u.reshape([-1 if k == i else 1 for k in range(n)])
    for (i, j), c in g.compatible.items():
        ok &= c.reshape([c.shape[0] if k == i else c.shape[1] if k == j else 1
                         for k in range(n)])
    return float(tot[ok].max())


def dense_swap() -> Game:
    g = bench.swap_ring(12, 0, 12.0)  # the exact swap as the planner sees it: horizon 12
    assert len(g.compatible) == 66  # every pair of robots constrained
    assert all(np.array_equal(u, g.payoffs[0]) for u in g.payoffs)  # exactly symmetric
    return g


def test_recorded_ring_is_solved_exactly_within_the_budget():
    g = recorded_ring()
    assert len(g.compatible) == 24 and not g.feasible([6] * 12)
    s = solve(g)
    assert s.exact and s.optimal and g.feasible(s.choice) and s.nodes < LIMITS.node_limit
    assert s.choice == (6, 13, 8, 7) * 3
    greedy = fg.greedy(g)  # feasible, but worse
    assert g.feasible(greedy)
    assert sum(u[c] for u, c in zip(g.payoffs, greedy, strict=True)) < s.payoffs.sum()
    assert s.payoffs.sum() == pytest.approx(bench._milp(g), abs=1e-9)  # HiGHS: same optimum
    # Exact bucket elimination (tables allowed up to 13^5) is another algorithm: same answer,
    # tie-breaks included.
    assert solve(g, limits=Limits(bucket_limit=10**6)).choice == s.choice


@pytest.mark.parametrize("make", [recorded_ring, dense_swap])
def test_twelve_robot_games_match_independent_checks(make):
    g = make()
    for rule in RULES:
        s = solve(g, rule)
        assert s.exact and g.feasible(s.choice) and s.nodes < LIMITS.node_limit
    # five neighbouring robots: the optimum against the sum over all 15^5 joint choices
    five = sub_game(g, [0, 1, 2, 3, 4])
    assert solve(five).payoffs.sum() == pytest.approx(best_payoff_sum(five), abs=1e-12)
    # four (one of them from across the ring): every rule, tie-breaks, against brute force
    four = sub_game(g, [0, 1, 2, 6])
    for rule in RULES:
        assert outcome(four, rule, solve) == outcome(four, rule, solve_brute_force)


def test_dense_symmetric_swap_is_exact_and_matches_milp():
    g = dense_swap()
    s = solve(g)
    assert s.exact and s.nodes < LIMITS.node_limit
    assert s.payoffs.sum() == pytest.approx(bench._milp(g), abs=1e-9)
    # One robot drives straight in (candidate 6), the others hold (13); by symmetry each of
    # the 12 robots could be the one, and the tie-break (smallest loss vector) picks robot 0.
    assert s.choice == (6,) + (13,) * 11


def test_node_budget_returns_a_feasible_choice():
    g = dense_swap()
    exact = solve(g)
    for limit in (1, 20, 200):
        for rule in RULES:  # the Python searches' budget (the compiled search off)
            s = solve(g, rule, Limits(node_limit=limit, dfs_node_limit=0))
            assert g.feasible(s.choice) and s.nodes <= (g.n + 2) * (limit + 1)
            if rule == "utilitarian":
                assert not s.exact and not s.optimal
                assert s.losses.sum() >= exact.losses.sum() - 1e-12


def test_budget_in_the_tie_break_keeps_the_optimal_value():
    # A ring of 12 (horizon 1): bucket elimination is exact and finds the optimal sum in
    # 12 nodes; the two alternating patterns tie, so the tie-break needs more.
    g = bench.swap_ring(12, 0, 1.0)
    exact = solve(g)
    assert exact.exact and exact.nodes > g.n
    s = solve(g, limits=Limits(node_limit=g.n + 1, dfs_node_limit=0))
    assert not s.exact and s.optimal and g.feasible(s.choice)
    assert s.objective == pytest.approx(exact.objective, abs=1e-15)


def test_integer_code_orders_choices_like_the_key():
    rng = np.random.default_rng(11)
    for _ in range(30):
        g = random_game(rng, max_robots=6, max_k=6)
        qz = _Quantised(g, "utilitarian")
        choices = [tuple(int(rng.integers(u.size)) for u in g.payoffs) for _ in range(40)]
        assert sorted(choices, key=qz.lex) == sorted(choices, key=qz.tail)


@settings(max_examples=150, deadline=None)
@given(games_with_feasible_hold())
def test_anytime_is_feasible_and_never_beats_the_optimum(g):
    """The anytime fallback (parallel greedy) admits no conflicting pair, never does better
    than the exact optimum (brute force) and never worse than everybody holding."""
    a = fg.anytime(g)
    assert g.feasible(a.choice) and not a.exact
    best = solve_brute_force(g)
    assert a.losses.sum() >= best.losses.sum() - 1e-12
    assert a.losses.sum() <= sum(u.max() - u[-1] for u in g.payoffs) + 1e-12


def test_anytime_greedy_order_on_a_chain():
    """Three robots in a row, each wanting the move that blocks its neighbour's: by hand,
    priority by best payoff (robot 1, then 0 and 2 tie at 0.5 -> lower index) gives robot 1
    its move; 0 and 2 are left with what is compatible with it."""
    pay = (np.array([0.5, 0.2, 0.1]), np.array([0.9, 0.1]), np.array([0.5, 0.3, 0.0]))
    c01 = np.array([[False, True], [True, True], [True, True]])   # 0's move 0 vs 1's move 0
    c12 = np.array([[False, True, True], [True, True, True]])     # 1's move 0 vs 2's move 0
    g = Game(pay, {(0, 1): c01, (1, 2): c12})
    assert fg.anytime(g).choice == (1, 0, 1)
    assert solve(g).choice == (1, 0, 1)  # here greedy happens to be optimal


def test_games_above_the_exact_size_go_to_anytime():
    g = dense_swap()
    s = solve(g, limits=Limits(max_exact_robots=6))
    assert not s.exact and not s.optimal and g.feasible(s.choice) and s.nodes == 0


@pytest.mark.parametrize("n", [2, 3])
def test_solve_batch_equals_solve_on_random_games(n):
    """The batched solver is ``solve`` (utilitarian) game by game: payoffs drawn from a few
    values (exact ties) plus near ties below the quantum, random compatibility (some pairs
    unconstrained), robots lacking some strategies; infeasible games flagged (-1)."""
    rng = np.random.default_rng(8 + n)
    g, s = 300, 5
    pay = rng.choice([0.2, 0.5, 0.7], size=(g, n, s)) + rng.choice([0.0, 1e-14], (g, n, s))
    real = rng.random((g, n, s)) < 0.8
    real[:, :, -1] = True  # hold
    pay = np.where(real, pay, -np.inf)
    comp = {(a, b): rng.random((g, s, s)) < 0.6
            for a, b in itertools.combinations(range(n), 2) if rng.random() < 0.8 or b == 1}
    comp[(0, 1)][::20] = False
    got = fg.solve_batch(pay, comp)
    infeasible = 0
    for k in range(g):
        opts = [np.flatnonzero(real[k, r]) for r in range(n)]
        game = Game(tuple(pay[k, r, opts[r]] for r in range(n)),
                    {(a, b): c[k][np.ix_(opts[a], opts[b])] for (a, b), c in comp.items()})
        try:
            want = solve(game).choice
        except fg.InfeasibleGame:
            infeasible += 1
            assert (got[k] == -1).all()
            continue
        assert tuple(got[k]) == tuple(int(opts[r][want[r]]) for r in range(n))
    assert 0 < infeasible < g // 3


def test_solve_batch_of_no_games():
    assert fg.solve_batch(np.zeros((0, 3, 5)), {}).shape == (0, 3)
