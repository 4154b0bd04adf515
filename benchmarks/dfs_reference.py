"""The compiled game search as it was before its bounds were kept incrementally: the
reference ``tests/test_game_dfs.py`` holds ``fahpnav.core.game.dfs.dfs_sum`` to, and what
``bench_dfs.py`` times it against.

Every node here recomputes from scratch what ``dfs_sum`` updates from its parent's: the
forward check over every later level (not only the later neighbours), the open levels'
smallest losses, the pair bound from the next level (every pair, not only those holding a
narrowed level, nor those whose best two values the narrowing left) and, on going down,
the pair bound after it. The same levels (``dfs._levels``), per-pair value
(``dfs._pair``), cache and key: so the same nodes in the same order, hence the same choice,
status and node count, which the test checks on games of up to 24 robots, within and past
the node budget, with a cache that overwrites almost everything.
"""

from __future__ import annotations

import numpy as np
from numba import njit  # not cached: loaded as a file, its module is not importable by name

from fahpnav.core.game.dfs import _BIG, _better, _cmp, _levels, _low, _pair, _slot


@njit
def _pair_bound(dom, qs, fnext, start, n):
    """The sum of ``_pair``'s values of the consecutive pairs from ``start`` (``_BIG`` if
    some pair has no compatible two values)."""
    tot = 0
    for y in range(start, n, 2):
        v, _ = _pair(dom, qs, fnext, y, n)
        if v == _BIG:
            return _BIG
        tot += v
    return tot


@njit
def dfs_sum_reference(q, size, allowed, pi, pj, comp, node_limit, cache_bits):
    """``dfs_sum``'s (choice, status, nodes), every bound recomputed at every node."""
    n = len(size)
    feasible, order, vals, qs, dom0, fmask, nb, nnb = _levels(q, size, allowed, pi, pj, comp)
    if not feasible:
        return np.full(n, -1, np.int64), 1, 0
    fnext = np.full((n, q.shape[1]), -1, np.int64)
    for y in range(n - 1):
        fnext[y] = fmask[y, :, y + 1]
    dom = np.zeros((n + 1, n), np.int64)
    dom[0] = dom0
    rem, acc, rest = np.zeros(n, np.int64), np.zeros(n + 1, np.int64), np.zeros(n + 1, np.int64)
    pick, loss, idx = np.zeros(n, np.int64), np.zeros(n, np.int64), np.zeros(n, np.int64)
    bsum, found, nodes = _BIG, False, 0
    bloss, bidx = np.zeros(n, np.int64), np.zeros(n, np.int64)
    tdep = np.full(1 << cache_bits, -1, np.int64)
    tkey = np.empty((1 << cache_bits, n), np.int64)
    tval = np.empty(1 << cache_bits, np.int64)
    rest[0] = _pair_bound(dom[0], qs, fnext, 1, n)
    rem[0] = dom[0, 0] if rest[0] < _BIG else 0
    x = 0
    while x >= 0:
        m = rem[x]
        if m == 0:
            if x > 0:
                i = _slot(tkey, tdep, x, dom[x], True)
                tdep[i] = x
                tkey[i, x:] = dom[x, x:]
                tval[i] = _BIG if bsum == _BIG else bsum - acc[x]
            x -= 1
            continue
        a = _low(m)
        rem[x] = m & (m - 1)
        c = acc[x] + qs[x, a]
        if c + rest[x] > bsum:
            rem[x] = 0
            continue
        nodes += 1
        if nodes > node_limit:
            return (bidx if found else np.full(n, -1, np.int64)), 2, nodes
        ok, lb = True, 0
        for y in range(x + 1, n):
            d = dom[x, y] & fmask[x, a, y]
            if d == 0:
                ok = False
                break
            dom[x + 1, y] = d
            lb += qs[y, _low(d)]
        if not ok:
            continue
        pick[x] = a
        if c + lb > bsum:
            continue
        if x + 1 < n:
            lp = _pair_bound(dom[x + 1], qs, fnext, x + 1, n)
            if lp == _BIG or c + lp > bsum:
                continue
        if c + lb == bsum or x == n - 1:
            for z in range(n):
                b = pick[z] if z <= x else _low(dom[x + 1, z])
                loss[order[z]] = qs[z, b]
                idx[order[z]] = vals[z, b]
            if x == n - 1:
                if not found or _better(c, loss, idx, bsum, bloss, bidx):
                    bsum, found = c, True
                    bloss[:] = loss
                    bidx[:] = idx
                continue
            if _cmp(loss, bloss) > 0:
                continue
        if x + 1 < n:
            i = _slot(tkey, tdep, x + 1, dom[x + 1], False)
            if i >= 0 and (tval[i] == _BIG or c + tval[i] > bsum):
                continue
        acc[x + 1] = c
        x += 1
        rest[x] = _pair_bound(dom[x], qs, fnext, x + 1, n)
        rem[x] = dom[x, x] if rest[x] < _BIG else 0
    if not found:
        return np.full(n, -1, np.int64), 1, nodes
    return bidx, 0, nodes
