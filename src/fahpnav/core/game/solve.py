"""Solving a game exactly: ``solve`` (enumeration, then the searches), the brute-force
oracle, the batched solver of many small utilitarian games, and the anytime fallback for
games too large to solve exactly (see the package docstring for the method)."""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import replace

import numpy as np

from .bucket import _bucket_search
from .memo import _memo_search
from .model import (
    _EXACT,
    _INCUMBENT,
    _VALUE,
    LIMITS,
    TIE_TOL,
    Game,
    GameSolution,
    InfeasibleGame,
    Limits,
    _Quantised,
)
from .reduce import _reduced


def solve_brute_force(game: Game, rule: str = "utilitarian") -> GameSolution:
    """Oracle: enumerate every joint choice (itertools.product); same semantics as ``solve``."""
    qz = _Quantised(game, rule)
    ir = qz.ir_masks() if rule == "nash-bargaining" else None
    best = None
    for choice in itertools.product(*(range(u.size) for u in game.payoffs)):
        if ir is not None and not all(m[c] for m, c in zip(ir, choice, strict=True)):
            continue
        if game.feasible(choice) and (best is None or qz.key(choice) < best[0]):
            best = (qz.key(choice), choice)
    if best is None:
        raise InfeasibleGame(f"no feasible joint choice under {rule!r}")
    return qz.solution(best[1], 0)


def solve_batch(payoffs, compatible: dict) -> np.ndarray:
    """The utilitarian ``solve`` of G games of n robots each at once (numpy over games and
    all S ** n joint choices: small n).

    ``payoffs`` (G, n, S): -inf where a robot lacks a strategy; ``compatible[(a, b)]``
    (G, S, S) for robot pairs a < b (a missing pair: all compatible). Returns (G, n)
    strategy columns, -1 rows where a game has no compatible choice. Same quantised keys
    and tie-breaks as ``solve`` (sum of losses, then the loss vector, then the indices),
    the integers held exactly in float64 (they stay below 2 ** 53).
    """
    pay = np.asarray(payoffs, float)
    g, n, s = pay.shape
    if g == 0:
        return np.zeros((0, n), dtype=np.intp)
    real = np.isfinite(pay)
    scale = np.where(real, np.abs(np.where(real, pay, 0.0)), 0.0).max(axis=(1, 2))
    tol = TIE_TOL * np.where(scale > 0, scale, 1.0)
    with np.errstate(invalid="ignore"):
        q = np.rint((pay.max(axis=2)[..., None] - pay) / tol[:, None, None])

    def axis(r, x):  # x (G, S) laid along robot r's axis of the (G, S, ..., S) grid
        return x.reshape((g,) + (1,) * r + (s,) + (1,) * (n - 1 - r))

    ok = np.ones((g,) + (s,) * n, bool)
    for r in range(n):
        ok &= axis(r, real[:, r])
    for (a, b), c in compatible.items():
        shape = [g] + [1] * n
        shape[1 + a] = shape[1 + b] = s
        ok &= np.asarray(c, bool).reshape(shape)
    total = sum(axis(r, q[:, r]) for r in range(n))
    keep = ok & (total == np.where(ok, total, np.inf).min(axis=tuple(range(1, n + 1)),
                                                           keepdims=True))
    for r in range(n - 1):  # the loss vector, robot 0 first (the last one is then fixed)
        qr = np.where(keep, axis(r, q[:, r]), np.inf)
        keep &= qr == qr.min(axis=tuple(range(1, n + 1)), keepdims=True)
    flat = np.argmax(keep.reshape(g, -1), axis=1)  # row-major: the smallest indices
    out = np.stack(np.unravel_index(flat, (s,) * n), axis=1)
    out[~ok.reshape(g, -1).any(axis=1)] = -1
    return out


def _enumerate(game: Game, qz: _Quantised, rule: str) -> tuple[int, ...] | None:
    """``solve_brute_force``'s choice, vectorised: every joint choice at once (numpy), for
    games of at most ``limits.enumerate_limit`` joint choices (most games in a crowd: two or three
    robots). Same keys, compared exactly (products as Python integers)."""
    sizes = [u.size for u in game.payoffs]
    grid = np.indices(sizes).reshape(len(sizes), -1).T  # (M, n), lexicographic order
    ok = np.ones(len(grid), bool)
    for (i, j), c in game.compatible.items():
        ok &= c[grid[:, i], grid[:, j]]
    q = np.stack([np.asarray(qi, np.int64)[grid[:, r]] for r, qi in enumerate(qz.q)], axis=1)
    if rule == "nash-bargaining":
        ok &= (q <= np.asarray(qz.hold, np.int64)).all(axis=1)
    rows = np.flatnonzero(ok)
    if not len(rows):
        return None
    q, grid = q[rows], grid[rows]
    if rule != "utilitarian":  # the product first, exactly
        x = q if rule == "nash-loss" else np.asarray(qz.hold, np.int64) - q
        prod = [math.prod(r) for r in x.astype(object)]
        top = min(prod) if rule == "nash-loss" else max(prod)
        keep = np.array([p == top for p in prod])
        q, grid = q[keep], grid[keep]
    keys = [grid[:, r] for r in reversed(range(grid.shape[1]))]
    keys += [q[:, r] for r in reversed(range(q.shape[1]))] + [q.sum(axis=1)]
    return tuple(int(c) for c in grid[np.lexsort(keys)[0]])



@functools.cache
def _dfs_module():
    """``.dfs``, imported on the first search that uses it: numba's import is not paid by
    ``import fahpnav`` (cached: an import statement run per game costs microseconds)."""
    from . import dfs

    return dfs


def _compiled(game: Game, allowed: list[np.ndarray], qz: _Quantised, limits: Limits):
    """The compiled search's (choice or None, nodes, status): ``_EXACT``; or, out of
    nodes, ``_INCUMBENT`` with the best choice it met (better than the Python searches'
    within their budget on every recorded 1,000-robot game but one, docs/benchmarks.md).
    None if it met none, or if a robot has more strategies than a 64-bit mask holds."""
    sizes = [u.size for u in game.payoffs]
    s = max(sizes)
    if s > 63:
        return None
    n = game.n
    pairs = np.array(list(game.compatible), np.int64).reshape(-1, 2)
    if min(sizes) == s:  # the usual game: as many strategies each, arrays stacked at once
        q = np.array(qz.q, np.int64).reshape(n, s)
        ok = np.array(allowed, bool).reshape(n, s)
        comp = np.array(list(game.compatible.values()), bool).reshape(len(pairs), s, s)
    else:  # padded to the most strategies
        q = np.zeros((n, s), np.int64)
        ok = np.zeros((n, s), bool)
        for r, (k, qr, a) in enumerate(zip(sizes, qz.q, allowed, strict=True)):
            q[r, :k] = qr
            ok[r, :k] = a
        comp = np.zeros((len(pairs), s, s), bool)
        for p, ((i, j), c) in enumerate(game.compatible.items()):
            comp[p, :sizes[i], :sizes[j]] = c
    choice, status, nodes = _dfs_module().dfs_sum(
        q, np.asarray(sizes, np.int64), ok, pairs[:, 0].copy(), pairs[:, 1].copy(), comp,
        limits.dfs_node_limit, limits.dfs_cache_bits)
    if status == 2:  # out of nodes: its best choice so far, if it met one
        return (tuple(choice.tolist()), int(nodes), _INCUMBENT) if choice[0] >= 0 else None
    return (tuple(choice.tolist()) if status == 0 else None), int(nodes), _EXACT


def _search(game: Game, allowed: list[np.ndarray], qz: _Quantised, mode: str,
            bound: int | None = None, limits: Limits = LIMITS
            ) -> tuple[tuple[int, ...] | None, int, str]:
    """The compatible choice with ``allowed[i][c_i]`` of smallest key, or None.

    Keys: ``mode="sum"``: (sum of losses, loss vector, strategy indices), i.e. the sum of
    ``qz.code``; only choices with that sum ``< bound`` count, if given. ``"min-prod"``
    (positive losses): (product of losses, then the same); ``"max-prod"`` (positive gains):
    (largest product of gains, then the same). Returns (choice, search nodes, status), the
    status ``_EXACT``, ``_VALUE`` or ``_INCUMBENT`` (see there) after ``limits.node_limit``
    nodes. A sum search is the compiled search's (``dfs``, within ``limits.dfs_node_limit``
    of its nodes, its best choice met past them); with a ``bound`` (nash-loss's searches
    with one robot held at zero loss) only an exact answer of it is taken: the smallest key
    of all, which is below the bound or shows that nothing is (the same choice as the
    bounded Python search; its node count is the compiled search's). Reduction and the
    Python searches serve the rest: the product modes, a compiled search that met no
    choice at all (after its second run within ``limits.dfs_retry_limit``, if that is
    larger; the nodes of a run that met none are not counted), or, with a bound, one
    stopped by its budget (whose nodes are counted
    with theirs: in a game too big for the budget, each of nash-loss's bounded searches
    pays for a compiled attempt first, a cost only the nash-loss rule bears).
    """
    if game.n == 0:
        return (), 0, _EXACT
    spent = 0
    if mode == "sum" and limits.dfs_node_limit:
        out = _compiled(game, allowed, qz, limits)
        if out is None and limits.dfs_retry_limit > limits.dfs_node_limit:
            out = _compiled(game, allowed, qz,
                            replace(limits, dfs_node_limit=limits.dfs_retry_limit))
        if out is not None and bound is None:
            return out
        if out is not None and bound is not None and out[2] == _EXACT:
            choice, nodes, _ = out
            below = choice is not None and qz.lex(choice) < bound
            return (choice if below else None), nodes, _EXACT
        spent = out[1] if out is not None else 0
    choice, nodes, status = _python_search(game, allowed, qz, mode, bound, limits)
    return choice, nodes + spent, status


def _python_search(game: Game, allowed, qz: _Quantised, mode: str, bound: int | None,
                   limits: Limits) -> tuple[tuple[int, ...] | None, int, str]:
    """``_search`` by reduction, then bucket elimination or the cached branch and bound."""
    red = _reduced(game, allowed, qz.q)
    if red is None:
        return None, 0, _EXACT
    doms, cons = red
    if mode == "sum":
        out = _bucket_search(doms, cons, qz, bound, limits.node_limit, limits.bucket_limit)
        if out is not None:
            return out
    return _memo_search(doms, cons, qz, mode, bound, limits.node_limit)


def greedy(game: Game) -> tuple[int, ...] | None:
    """Everybody holds, then robot by robot (best payoff first) the best strategy compatible
    with the others' current ones. Feasible by construction (None if even all-hold
    conflicts); not optimal."""
    choice = [len(u) - 1 for u in game.payoffs]
    if not game.feasible(choice):
        return None
    nb: dict[int, list[tuple[int, np.ndarray, bool]]] = {i: [] for i in range(game.n)}
    for (i, j), c in game.compatible.items():
        nb[i].append((j, c, True))
        nb[j].append((i, c, False))
    for i in sorted(range(game.n), key=lambda r: -float(game.payoffs[r].max())):
        ok = np.ones(len(game.payoffs[i]), bool)
        for j, c, first in nb[i]:
            ok &= c[:, choice[j]] if first else c[choice[j], :]
        cand = np.flatnonzero(ok)
        choice[i] = int(cand[np.argmax(game.payoffs[i][cand])])
    return tuple(choice)


def parallel_greedy(payoffs, pairs, conflict) -> np.ndarray | None:
    """The anytime method, vectorised over robots: ``greedy`` in rounds.

    ``payoffs`` (n, S): -inf for strategies a robot lacks, the last column is hold;
    ``pairs`` (P, 2) of robot indices, ``conflict`` (P, S, S) True where the pair's two
    strategies conflict. Everybody starts holding (None if that already conflicts). Each
    round, every undecided robot proposes its best strategy compatible with everyone's
    current one; where two proposals conflict the robot of lower priority (smaller best
    payoff, then larger index) withdraws and holds for this round; the others are decided.
    The current joint choice stays compatible throughout, and the undecided robot of highest
    priority always succeeds, so it ends within n rounds (a few in practice).
    """
    pay = np.asarray(payoffs, float)
    n, s = pay.shape
    i, j = (np.asarray(pairs, np.intp).reshape(-1, 2).T)
    cur = np.full(n, s - 1)
    if conflict[:, s - 1, s - 1].any():
        return None
    rank = np.empty(n, np.intp)
    rank[np.lexsort((np.arange(n), -pay.max(axis=1)))] = np.arange(n)
    open_ = np.ones(n, bool)
    while open_.any():
        blocked = np.zeros((n, s), np.intp)
        np.add.at(blocked, i, conflict[np.arange(len(i)), :, cur[j]])
        np.add.at(blocked, j, conflict[np.arange(len(i)), cur[i], :])
        prop = np.argmax(np.where(blocked == 0, pay, -np.inf), axis=1)
        prop = np.where(open_, prop, cur)
        clash = open_[i] & open_[j] & conflict[np.arange(len(i)), prop[i], prop[j]]
        lose = np.zeros(n, bool)
        lose[np.where(rank[i] > rank[j], i, j)[clash]] = True
        win = open_ & ~lose
        cur[win] = prop[win]
        open_ &= ~win
    return cur


def anytime(game: Game, rule: str = "utilitarian") -> GameSolution:
    """The fallback for games too large to solve exactly (``Limits.max_exact_robots``):
    ``parallel_greedy`` on the game. It never admits a colliding joint move; it is not
    optimal (``exact=False``). Raises ``InfeasibleGame`` if even everybody holding
    conflicts."""
    qz = _Quantised(game, rule)  # checks the rule; its solution() reports the choice
    s = max(len(u) for u in game.payoffs)
    cols = [np.r_[np.arange(len(u) - 1), s - 1] for u in game.payoffs]  # hold -> last
    pay = np.full((game.n, s), -np.inf)
    for r, u in enumerate(game.payoffs):
        pay[r, cols[r]] = u
    pairs = np.array(list(game.compatible), dtype=np.intp).reshape(-1, 2)
    conf = np.zeros((len(pairs), s, s), bool)
    for p, ((a, b), c) in enumerate(game.compatible.items()):
        conf[p][np.ix_(cols[a], cols[b])] = ~c
    cur = parallel_greedy(pay, pairs, conf)
    if cur is None:
        raise InfeasibleGame("no feasible joint choice: even holding conflicts")
    choice = tuple(int(np.flatnonzero(cols[r] == c)[0]) for r, c in enumerate(cur))
    return replace(qz.solution(choice, 0), exact=False, optimal=False)


def solve(game: Game, rule: str = "utilitarian", limits: Limits = LIMITS) -> GameSolution:
    """Exact optimum of ``rule`` with the module's tie-breaks (see the module docstring).

    Raises ``InfeasibleGame`` if no compatible joint choice exists (for
    ``nash-bargaining``: no compatible individually rational one). Past ``limits.node_limit``
    nodes in one search it returns the best choice known (``greedy`` if none), with
    ``exact=False`` (and ``optimal=True`` if only the tie-break was left); likewise past
    ``limits.dfs_node_limit`` nodes of the compiled sum search (``optimal=False``; if it
    met no choice, or for nash-loss's bounded searches, the Python searches run instead).
    Games of more
    than ``limits.max_exact_robots`` robots get ``anytime`` (``exact=False``, ``optimal=False``).
    """
    if game.n > limits.max_exact_robots:
        return anytime(game, rule)
    qz = _Quantised(game, rule)
    if game.n and math.prod(u.size for u in game.payoffs) <= limits.enumerate_limit:
        choice = _enumerate(game, qz, rule)
        if choice is None:
            raise InfeasibleGame(f"no feasible joint choice under {rule!r}")
        return qz.solution(choice, 0)
    q, n = qz.q, game.n
    full = [np.ones(len(x), bool) for x in q]
    nodes, status = 0, _EXACT

    def run(allowed, mode, bound=None):
        nonlocal nodes, status
        choice, k, st = _search(game, allowed, qz, mode, bound, limits)
        nodes += k
        if st != _EXACT and status != _INCUMBENT:
            status = st
        return choice

    if rule == "nash-bargaining":
        pos = [np.asarray(qi) < h for qi, h in zip(q, qz.hold, strict=True)]  # gain > 0
        choice = run(pos, "max-prod") if all(p.any() for p in pos) else None
        if choice is None:  # every IR choice has product 0: smallest sum of losses
            choice = run(qz.ir_masks(), "sum")
    else:
        choice = run(full, "sum")
        no_zero = choice is not None and all(qi[c] for qi, c in zip(q, choice, strict=True))
        if rule == "nash-loss" and no_zero and n:
            # The min-sum choice has no zero-loss robot: best choice with robot r at a
            # zero loss, over r (each search only looks for a better one than the best so
            # far); if there is none at all, minimise the product.
            best = None
            for r in range(n):
                allowed = [m if i != r else np.asarray(q[r]) == 0 for i, m in enumerate(full)]
                c = run(allowed, "sum", None if best is None else qz.lex(best))
                best = c if c is not None else best
            if best is None:
                best = run([np.asarray(x) > 0 for x in q], "min-prod")
            choice = best if best is not None else choice
    if choice is None and status == _INCUMBENT:
        choice = greedy(game)
    if choice is None:
        raise InfeasibleGame(f"no feasible joint choice under {rule!r}")
    sol = qz.solution(choice, nodes)
    return sol if status == _EXACT else replace(sol, exact=False, optimal=status == _VALUE)
