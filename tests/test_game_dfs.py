"""The compiled search (fahpnav.core.game.dfs) against brute force and the Python searches:
exact with every tie-break, with a cache too small to hold anything, past its node budget
(its best choice, or the Python searches if it met none), and games it cannot hold."""

from __future__ import annotations

import itertools
import os
import signal
import threading
from dataclasses import replace

import numpy as np
import pytest
from benchmark_module import load
from test_game import dense_swap, outcome, random_game, recorded_ring

from fahpnav.core.game import (
    LIMITS,
    RULES,
    Game,
    InfeasibleGame,
    Limits,
    solve,
    solve_brute_force,
)
from fahpnav.core.game.dfs import dfs_sum

REFERENCE = load("dfs_reference")  # the search at 81e4006, before its bounds were incremental

COMPILED = Limits(enumerate_limit=0)
PYTHON = replace(COMPILED, dfs_node_limit=0)


def tied_game(rng: np.random.Generator, n: int, k: int) -> Game:
    """Payoffs from two or three values (most joint choices tie on the sum, many on the loss
    vector too), every pair constrained, hold always compatible."""
    vals = rng.choice([1.0, 2.0, 3.0], size=rng.integers(2, 4), replace=False)
    pay = tuple(rng.choice(vals, k) for _ in range(n))
    comp = {}
    for i, j in itertools.combinations(range(n), 2):
        c = rng.random((k, k)) < 0.5
        c[-1, :] = c[:, -1] = True
        comp[(i, j)] = c
    return Game(pay, comp)


@pytest.mark.parametrize("bits", [1, 14])
def test_compiled_equals_brute_force_on_tied_games(bits):
    """Ties everywhere: the sum, then the loss vector, then the indices decide; a cache of
    2 entries (bits 1) overwrites almost everything it stores and must stay exact."""
    limits = replace(COMPILED, dfs_cache_bits=bits)
    rng = np.random.default_rng(2024 + bits)
    for _ in range(40):
        g = tied_game(rng, int(rng.integers(3, 7)), int(rng.integers(2, 5)))
        want = solve_brute_force(g)
        got = solve(g, limits=limits)
        assert got.choice == want.choice and got.exact and got.nodes > 0


def test_compiled_equals_brute_force_on_sparse_random_games():
    rng = np.random.default_rng(77)
    for _ in range(150):
        g = random_game(rng, max_robots=6, max_k=6)
        assert outcome(g, "utilitarian", lambda g, r: solve(g, r, COMPILED)) == \
            outcome(g, "utilitarian", solve_brute_force)


@pytest.mark.parametrize("make", [recorded_ring, dense_swap])
def test_compiled_and_python_searches_agree_on_twelve_robots(make):
    g = make()
    fast, slow = solve(g, limits=COMPILED), solve(g, limits=PYTHON)
    assert fast.exact and slow.exact and fast.choice == slow.choice
    assert solve(g, limits=replace(COMPILED, dfs_cache_bits=1)).choice == fast.choice
    for rule in RULES:  # nash-bargaining's and nash-loss's sum searches too
        assert solve(g, rule, COMPILED).choice == solve(g, rule, PYTHON).choice


def sparse_arrays(rng: np.random.Generator, n: int):
    """``dfs_sum``'s inputs for a random game of n robots: a sparse neighbour graph (a crowd's
    jam, most robots meeting a few; sometimes none), up to 12 strategies each (up to 63 in
    one game of ten; padded where fewer), a few not allowed, losses from a few values
    (ties), pairs compatible with probability 0.5 to 0.95; in most games each robot's last
    strategy is allowed and compatible with everything (in the others some games have no
    compatible choice)."""
    size = rng.integers(2, 64 if rng.random() < 0.1 else 13, n)
    s = int(size.max())
    q = rng.integers(0, 4, (n, s)) * rng.integers(1, 4)
    hold = rng.random() < 0.7
    allowed = np.zeros((n, s), bool)
    for r in range(n):
        allowed[r, :size[r]] = rng.random(size[r]) < 0.9
        allowed[r, size[r] - 1] |= hold
    edge = rng.uniform(0.0, 5.0) / n
    pairs = [(i, j) for i, j in itertools.combinations(range(n), 2) if rng.random() < edge]
    comp = rng.random((len(pairs), s, s)) < rng.uniform(0.5, 0.95)
    if hold:
        for p, (i, j) in enumerate(pairs):
            comp[p, size[i] - 1, :] = comp[p, :, size[j] - 1] = True
    pi = np.array([i for i, _ in pairs], np.int64)
    pj = np.array([j for _, j in pairs], np.int64)
    return q.astype(np.int64), size.astype(np.int64), allowed, pi, pj, comp


@pytest.mark.parametrize("bits", [1, 14])
def test_search_visits_exactly_the_nodes_of_the_search_before_it(bits):
    """``dfs_sum`` keeps its bounds from the parent's (the narrowed levels only, a pair's
    value kept where its best two values are left) and builds its levels with vector
    loops; the reference is the search before that (81e4006's code, its own setup, every
    bound recomputed at every node). The same levels and equal bounds cut the same nodes:
    so the same choice, status and node count, exact, infeasible or stopped by the budget,
    on sparse games of 2 to 24 robots (the last level alone in a pair or not, neighbours
    narrowed singly or both of a pair, no pairs at all, 63 strategies)."""
    rng = np.random.default_rng(404 + bits)
    statuses = set()
    for _ in range(150):
        args = sparse_arrays(rng, int(rng.integers(2, 25)))
        for limit in (40, 3000):
            got = dfs_sum(*args, limit, bits)
            want = REFERENCE.dfs_sum_reference(*args, limit, bits)
            assert got[1:] == want[1:] and np.array_equal(got[0], want[0])
            statuses.add(int(got[1]))
    assert statuses == {0, 1, 2}  # exact, infeasible and budget-stopped searches all met


def test_compiled_budget_returns_its_best_choice():
    g = dense_swap()
    exact = solve(g)
    assert exact.exact and exact.nodes > 900  # (1,201 nodes: a first choice after ~300)
    for limit in (300, 900):
        s = solve(g, limits=Limits(dfs_node_limit=limit))
        assert g.feasible(s.choice) and not s.exact and not s.optimal
        assert s.nodes == limit + 1  # its own nodes: the Python searches did not run
        assert s.losses.sum() >= exact.losses.sum() - 1e-12


def test_compiled_budget_before_any_choice_hands_over_to_python():
    """One node meets no complete choice: the Python searches run, exact within theirs."""
    g = dense_swap()
    s = solve(g, limits=Limits(dfs_node_limit=1))
    assert s.exact and s.choice == solve(g, limits=PYTHON).choice


def test_a_compiled_search_that_met_no_choice_runs_again_within_the_retry_budget():
    """``Limits.dfs_retry_limit`` (the planner's jams): one node meets no choice, the
    second compiled run within the full budget solves the game exactly, with the full
    search's answer and node count (so the Python searches, given one node here, which
    would stop them inexact, did not run); without a retry, or with one no larger than
    the first budget, they do."""
    g = dense_swap()
    full = solve(g)
    tight = Limits(node_limit=1, dfs_node_limit=1)
    s = solve(g, limits=replace(tight, dfs_retry_limit=LIMITS.dfs_node_limit))
    assert s.exact and s.choice == full.choice and s.nodes == full.nodes
    assert not solve(g, limits=tight).exact  # no retry: the Python searches' one node
    assert solve(g, limits=replace(tight, dfs_retry_limit=1)).nodes != full.nodes  # not more


def test_more_strategies_than_a_mask_holds_go_to_python():
    rng = np.random.default_rng(5)
    k = 70  # > 63: no 64-bit mask; 70 x 70 joint choices > the enumeration limit
    c = rng.random((k, k)) < 0.3
    c[-1, -1] = True
    g = Game((rng.random(k), rng.random(k)), {(0, 1): c})
    assert solve(g, limits=COMPILED).choice == solve_brute_force(g).choice


def test_compiled_search_reports_infeasible_games():
    no = np.zeros((3, 3), bool)
    g = Game((np.ones(3), np.ones(3), np.ones(3)), {(0, 1): no, (1, 2): no})
    with pytest.raises(InfeasibleGame):
        solve(g, limits=COMPILED)


@pytest.mark.parametrize("bad", [{"dfs_cache_bits": 0}, {"dfs_cache_bits": 21},
                                 {"dfs_node_limit": -1}, {"dfs_cache_bits": 2.5}])
def test_limits_refuse_bad_compiled_settings(bad):
    with pytest.raises(ValueError, match="dfs_"):
        Limits(**bad)


def test_ctrl_c_inside_the_compiled_search_is_a_keyboard_interrupt():
    """numba returns with a Ctrl-C pending, which Python reports as a SystemError; the
    entry point raises it as the KeyboardInterrupt it is (the CLI's exit 130)."""
    rng = np.random.default_rng(0)
    n, k = 48, 12
    pay = tuple(rng.random(k) for _ in range(n))
    comp = {}
    for i, j in itertools.combinations(range(n), 2):
        c = rng.random((k, k)) > 0.2
        c[-1, :] = c[:, -1] = True
        comp[(i, j)] = c
    g = Game(pay, comp)  # 2e7 compiled nodes: about 9 s here, so the signal lands inside
    solve(dense_swap())  # compiled and loaded before the clock starts
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            solve(g, limits=Limits(dfs_node_limit=2 * 10**7))
    finally:
        timer.cancel()


def test_sixty_three_strategies_fit_a_mask():
    """63 strategies, the most a 64-bit mask holds, the optimum only the highest bit
    allows; and a one-robot game."""
    k = 63
    pay = np.linspace(1.0, 0.0, k)  # robot 0's worst strategy, the highest bit by loss ...
    c = np.ones((k, 3), bool)
    c[:-1, 0] = False  # ... is the only one compatible with robot 1's best, worth more
    g = Game((pay, np.array([2.0, 0.0, 0.0])), {(0, 1): c})
    assert solve(g, limits=COMPILED).choice == solve_brute_force(g).choice == (k - 1, 0)
    one = Game((np.array([0.3, 0.7, 0.7, 0.1]),))
    assert solve(one, limits=COMPILED).choice == (1,)  # the tie goes to the lower index
