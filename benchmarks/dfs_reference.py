"""The compiled game search as it was at 81e4006, before its bounds were kept
incrementally: the reference ``tests/test_game_dfs.py`` holds
``fahpnav.core.game.dfs.dfs_sum`` to, and what ``bench_dfs.py`` times it against by default.

81e4006's code as it was (only renamed, and compiled here uncached), so that nothing the
change touched is shared: its own setup (the incompatible-pair counts, the masks built bit
by bit, reduction over the whole neighbour matrix) and every bound recomputed from scratch
at every node (the forward check over every later level, the open levels' smallest losses,
the pair bound from the next level and, on going down, from the one after it). Shared with
``dfs`` are only the helpers the change left as they were: the level order, the lowest
bit, the cache slot and the key comparisons. The same nodes in the same order give the
same choice, status and node count, which the test checks on games within and past the
node budget, with a cache that overwrites almost everything.
"""

from __future__ import annotations

import numpy as np
from numba import njit  # not cached: loaded as a file, its module is not importable by name

from fahpnav.core.game.dfs import _BIG, _better, _cmp, _low, _order, _slot


@njit
def _reduce(dom, fmask, nbr):
    """In place, to a fixpoint, ``reduce._reduce``'s reductions on bit masks: drop a level's
    strategy with no compatible strategy left in some neighbour's domain, or dominated by an
    earlier one (bits run by loss then index: no larger loss) compatible wherever it is.
    Neither can be in the optimum (swapping in the dominating strategy keeps the choice
    compatible and lowers its key). False if a domain empties."""
    n = len(dom)
    changed = True
    while changed:
        changed = False
        for x in range(n):
            d, keep = dom[x], np.int64(0)
            while d:
                a = _low(d)
                d &= d - 1
                live = True
                for y in range(n):
                    if nbr[x, y] and fmask[x, a, y] & dom[y] == 0:
                        live = False
                        break
                if live:  # dominated by a kept earlier strategy?
                    e = keep
                    while e:
                        b = _low(e)
                        e &= e - 1
                        dominated = True
                        for y in range(n):
                            if nbr[x, y] and fmask[x, a, y] & dom[y] & ~fmask[x, b, y]:
                                dominated = False
                                break
                        if dominated:
                            live = False
                            break
                if live:
                    keep |= np.int64(1) << a
            if keep != dom[x]:
                if keep == 0:
                    return False
                dom[x] = keep
                changed = True
    return True


@njit
def _pair_bound(dom, qs, fmask, start, n):
    """A lower bound on the losses of levels ``start`` .. n - 1 with domains ``dom``: levels
    taken in consecutive pairs, each pair's best compatible two values (``memo``'s bound);
    ``_BIG`` if some pair has none."""
    tot = 0
    y = start
    while y + 1 < n:
        di, dj = dom[y], dom[y + 1]
        mj = qs[y + 1, _low(dj)]
        best = _BIG
        while di:
            a = _low(di)
            di &= di - 1
            v = qs[y, a] + mj
            if v >= best:
                break
            z = dj & fmask[y, a, y + 1]
            if z:
                v = qs[y, a] + qs[y + 1, _low(z)]
                if v < best:
                    best = v
        if best == _BIG:
            return _BIG
        tot += best
        y += 2
    if y < n:
        tot += qs[y, _low(dom[y])]
    return tot


@njit
def dfs_sum_reference(q, size, allowed, pi, pj, comp, node_limit, cache_bits):
    """81e4006's ``dfs_sum``: its (choice, status, nodes)."""
    n = len(size)
    s = q.shape[1]
    tight = np.zeros(len(pi), np.int64)
    for p in range(len(pi)):
        i, j = pi[p], pj[p]
        for a in range(size[i]):
            for b in range(size[j]):
                if allowed[i, a] and allowed[j, b] and not comp[p, a, b]:
                    tight[p] += 1
    order = _order(n, pi, pj, tight)
    at = np.empty(n, np.int64)
    for x in range(n):
        at[order[x]] = x
    # level x's strategies by (loss, index): vals[x, b] is the strategy at bit b
    vals = np.full((n, s), -1, np.int64)
    qs = np.zeros((n, s), np.int64)
    dom = np.zeros((n + 1, n), np.int64)  # dom[x, y]: level y's domain at depth x
    for x in range(n):
        r = order[x]
        ks = np.argsort(q[r, :size[r]], kind="mergesort")  # stable: ties by index
        c = 0
        for k in ks:
            if allowed[r, k]:
                vals[x, c] = k
                qs[x, c] = q[r, k]
                c += 1
        if c == 0:
            return np.full(n, -1, np.int64), 1, 0
        dom[0, x] = (np.int64(1) << c) - 1
    # fmask[x, a, y]: level y's strategies compatible with level x's strategy a (-1: all)
    fmask = np.full((n, s, n), -1, np.int64)
    nbr = np.zeros((n, n), np.bool_)
    for p in range(len(pi)):
        x, y = at[pi[p]], at[pj[p]]
        nbr[x, y] = nbr[y, x] = True
        for a in range(s):
            if vals[x, a] < 0:
                break
            for b in range(s):
                if vals[y, b] < 0:
                    break
                if not comp[p, vals[x, a], vals[y, b]]:
                    fmask[x, a, y] &= ~(np.int64(1) << b)
                    fmask[y, b, x] &= ~(np.int64(1) << a)
    if not _reduce(dom[0], fmask, nbr):
        return np.full(n, -1, np.int64), 1, 0
    rem = np.zeros(n, np.int64)  # strategies of level x still to try at depth x
    acc = np.zeros(n + 1, np.int64)  # losses of levels < x
    rest = np.zeros(n + 1, np.int64)  # bound on the levels > x at depth x
    pick = np.zeros(n, np.int64)
    loss = np.zeros(n, np.int64)  # in robot order
    idx = np.zeros(n, np.int64)
    bsum = _BIG
    bloss = np.zeros(n, np.int64)
    bidx = np.zeros(n, np.int64)
    found = False
    nodes = 0
    # the sub-problem cache: (depth, remaining domains) -> a lower bound on the sum of the
    # completions' losses (``_BIG``: none is compatible)
    tdep = np.full(1 << cache_bits, -1, np.int64)
    tkey = np.empty((1 << cache_bits, n), np.int64)
    tval = np.empty(1 << cache_bits, np.int64)
    rest[0] = _pair_bound(dom[0], qs, fmask, 1, n)
    rem[0] = dom[0, 0] if rest[0] < _BIG else 0
    x = 0
    while x >= 0:
        m = rem[x]
        if m == 0:  # depth x done: its completions cost at least what beats nothing left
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
        if c + rest[x] > bsum:  # values come in increasing order
            rem[x] = 0
            continue
        nodes += 1
        if nodes > node_limit:
            return (bidx if found else np.full(n, -1, np.int64)), 2, nodes
        ok = True
        lb = 0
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
            lp = _pair_bound(dom[x + 1], qs, fmask, x + 1, n)
            if lp == _BIG or c + lp > bsum:
                continue
        if c + lb == bsum or x == n - 1:  # every open level forced to its smallest loss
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
        rest[x] = _pair_bound(dom[x], qs, fmask, x + 1, n)
        rem[x] = dom[x, x] if rest[x] < _BIG else 0
    if not found:
        return np.full(n, -1, np.int64), 1, nodes
    return bidx, 0, nodes
