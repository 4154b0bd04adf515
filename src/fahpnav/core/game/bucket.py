"""The sum-mode search when bucket elimination is exact: bounds that are the exact best
completion value at every depth, so the search walks straight to an optimal sum."""

from __future__ import annotations

import math
from typing import cast

import numpy as np

from .model import _EXACT, _INCUMBENT, _VALUE, _Budget, _Quantised
from .reduce import _elimination_order


def _bucket_search(doms: list[list[int]], cons: dict, qz: _Quantised, bound: int | None,
                   node_limit: int, bucket_limit: int):
    """Sum mode when bucket elimination is exact (every bucket table within ``bucket_limit``),
    else None. Depth-first search along the reverse elimination order; the bound at depth x
    is the exact best completion value of the levels >= x, so the search walks straight to
    an optimal leaf. Phase 1 finds the optimal sum (ties pruned); if its descent met a tie
    (two children with the same bound), phase 2 visits only the optimal-valued leaves (ties
    kept) and keeps the smallest ``code``, pruning partial choices whose digits already
    lose to it."""
    n = len(doms)
    elim, widest = _elimination_order(n, set(cons), [len(d) for d in doms])
    if widest > bucket_limit:
        return None
    order = elim[::-1]  # search order: the first eliminated is the deepest level
    lev = {r: x for x, r in enumerate(order)}
    size = [len(doms[r]) for r in order]
    w = [np.array([-qz.q[r][k] for k in doms[r]], dtype=float) for r in order]  # exact ints
    # bucket[l]: functions whose deepest variable is level l, as (scope levels, table)
    bucket: list[list[tuple[tuple[int, ...], np.ndarray]]] = [[((x,), w[x])] for x in range(n)]
    for (i, j), c in cons.items():
        li, lj = lev[i], lev[j]
        t = np.where(c, 0.0, -np.inf)
        bucket[max(li, lj)].append(((li, lj), t) if li < lj else ((lj, li), t.T))
    const: list[list[tuple[tuple[int, ...], np.ndarray]]] = [[] for _ in range(n)]
    for x in range(n - 1, -1, -1):  # eliminate the deepest level first
        scope = sorted(set().union(*(s for s, _ in bucket[x])))
        tot = np.zeros([size[v] for v in scope])  # every scope variable is in some term
        for s, t in bucket[x]:
            tot = tot + t.reshape([size[v] if v in s else 1 for v in scope])
        msg, ms = tot.max(axis=-1), tuple(scope[:-1])
        if ms:
            bucket[ms[-1]].append((ms, msg))
        for y in range(ms[-1] + 1 if ms else 0, x):  # levels between: a future bound
            const[y].append((ms, msg))
    terms = [[(s[:-1], t) for s, t in bucket[x]] + const[x] for x in range(n)]

    pos, nodes, tied = [0] * n, 0, False
    best_val = -math.inf if bound is None else -(bound // qz.unit) - 1
    best: tuple[int, ...] | None = None

    def ubs(x: int, acc: float) -> np.ndarray:
        nonlocal nodes
        nodes += 1
        if nodes > node_limit:
            raise _Budget
        # an array: each bucket term indexed at the open level's position is a row
        return cast(np.ndarray, acc + sum(t[tuple(pos[v] for v in s)] for s, t in terms[x]))

    def value(x: int, acc: float) -> None:  # phase 1: strictly better sums only
        nonlocal best_val, best, tied
        ub = ubs(x, acc)
        srt = np.argsort(-ub, kind="stable").tolist()
        if len(srt) > 1 and ub[srt[0]] == ub[srt[1]] > best_val:
            tied = True  # (bounds exact) another choice may reach the same sum
        for a in srt:
            if not ub[a] > best_val:
                break
            pos[x] = a
            if x + 1 < n:
                value(x + 1, acc + w[x][a])
            else:
                best_val, best = ub[a], tuple(pos)

    best_code = 0  # phase 2's incumbent code (set before ties() runs)

    def ties(x: int, acc: float, dig: int) -> None:  # phase 2: the optimal-valued leaves
        nonlocal best_code, best
        ub = ubs(x, acc)
        for a in np.argsort(-ub, kind="stable").tolist():
            if ub[a] < best_val:
                break
            d = dig + digit[x][a]
            if top + d + least[x + 1] >= best_code:
                continue  # every completion's digits lose to the incumbent's
            pos[x] = a
            if x + 1 < n:
                ties(x + 1, acc + w[x][a], d)
            else:
                best_code, best = top + d, tuple(pos)

    def out():
        if best is None:
            return None
        choice = [0] * n
        for x, a in enumerate(best):
            choice[order[x]] = doms[order[x]][a]
        return tuple(choice)

    try:
        value(0, 0.0)
    except _Budget:
        if best is not None and bound is not None and qz.lex(out()) >= bound:
            best = None
        return out(), nodes, _INCUMBENT
    if best is None:
        return None, nodes, _EXACT
    if not tied and bound is None:  # no tie met: no other choice has the optimal sum
        return out(), nodes, _EXACT
    top = int(-best_val) * qz.unit
    best_code = qz.lex(out())
    if bound is not None and best_code >= bound:
        best, best_code = None, bound
    if not tied:
        return out(), nodes, _EXACT
    digit = [[qz.digits[r][k] for k in doms[r]] for r in order]
    least = [0] * (n + 1)  # least[x]: smallest digits of the levels >= x
    for x in range(n - 1, -1, -1):
        least[x] = least[x + 1] + digit[x][0]
    try:
        ties(0, 0.0, 0)
    except _Budget:
        return out(), nodes, _VALUE if best is not None else _INCUMBENT
    return out(), nodes, _EXACT

