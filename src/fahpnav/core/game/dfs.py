"""The compiled exact search of utilitarian games (numba): what ``solve`` runs for a sum
search (``solve._compiled``), in place of reduction and the Python searches.

The same method as theirs, in compiled code on 64-bit integers (a robot's strategies fit
one bit mask: at most 63):

* reduction to a fixpoint (``_reduce``: arc consistency and neighbourhood dominance, as
  ``reduce._reduce``);
* levels in a static order (maximum cardinality search by tightness, as
  ``reduce._static_order``), each level's strategies by increasing loss, then index;
* a depth-first branch and bound with forward checking on bit masks, its bound the best
  compatible pairs of consecutive open levels (``_pair_bound``, as ``memo``'s);
* a cache of the sub-problems met, keyed by depth and remaining domains (which determine
  the sub-problem), holding a proven lower bound on their completions' sum of losses;
  lossy (``_slot``: a full slot is overwritten; keys are compared in full, so an entry is
  never misread).

The key is the utilitarian one of ``_Quantised.tail``, compared exactly: the sum of losses
(int64), then the loss vector (robot 0 first), then the strategy indices. A partial
choice is cut when a bound exceeds the incumbent's sum. When its losses plus each open
level's smallest loss equal the incumbent's sum, every open level is forced to its
smallest loss, so the loss vector of any completion is known: cut if it loses to the
incumbent's; else searched (a tie on the loss vector goes on to the indices). Every cut
is proven, so the result is the exact optimum with ``solve``'s tie-breaks; past
``node_limit`` nodes, the best choice met so far.

Measured against the Python searches on the games of whole runs (docs/benchmarks.md, "The
compiled game search"): the same choice wherever those were exact, in a fraction of the
time; ``tests/test_game_dfs.py`` checks it against brute force, ties included.
"""

from __future__ import annotations

import numpy as np

from ..kernels import entry, jit

try:  # count trailing zeros, one instruction; an internal of numba's, hence the fallback
    from numba.cpython.unsafe.numbers import trailing_zeros
except ImportError:  # pragma: no cover
    trailing_zeros = None  # type: ignore[assignment]

__all__ = ["dfs_sum"]

_BIG = np.iinfo(np.int64).max
_PROBES = 4  # linear probing steps of the sub-problem cache


if trailing_zeros is not None:
    @jit
    def _low(m):  # pragma: no cover - compiled
        """Position of the lowest set bit of a non-zero mask (LLVM's cttz: on the hardest
        recorded games the whole search took 30% less time than with the loop below)."""
        return trailing_zeros(m)
else:  # pragma: no cover - numba moved its intrinsic
    @jit
    def _low(m):
        """Position of the lowest set bit of a non-zero mask."""
        b = 0
        while not (m >> b) & 1:
            b += 1
        return b


@jit
def _order(n, pi, pj, tight):  # pragma: no cover - compiled
    """Maximum cardinality search weighted by tightness (``reduce._static_order``'s rule):
    next, the robot most constrained by those already ordered (ties: the most constrained
    overall, then the lowest index)."""
    tot = np.zeros(n, np.int64)
    for p in range(len(pi)):
        tot[pi[p]] += tight[p]
        tot[pj[p]] += tight[p]
    score = np.zeros(n, np.int64)
    done = np.zeros(n, np.bool_)
    order = np.empty(n, np.int64)
    for x in range(n):
        r = -1
        for v in range(n):
            if not done[v] and (r < 0 or score[v] > score[r]
                                or (score[v] == score[r] and tot[v] > tot[r])):
                r = v
        order[x] = r
        done[r] = True
        for p in range(len(pi)):
            if pi[p] == r:
                score[pj[p]] += tight[p]
            elif pj[p] == r:
                score[pi[p]] += tight[p]
    return order


@jit
def _reduce(dom, fmask, nbr):  # pragma: no cover - compiled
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


@jit
def _slot(tkey, tdep, x, dom, store):  # pragma: no cover - compiled
    """The cache slot of the sub-problem (depth x, domains ``dom[x:]``): where it is stored
    (-1 if absent and not ``store``); with ``store``, a free slot, else one to overwrite
    (the cache is lossy, never wrong: keys are compared in full)."""
    n = len(dom)
    h = np.int64(x + 1) * np.int64(0x5BD1E995)
    for y in range(x, n):
        h = (h ^ dom[y]) * np.int64(0x100000001B3)
        h ^= h >> 29
    cap = len(tdep)
    i0 = h & (cap - 1)
    for t in range(_PROBES):
        i = (i0 + t) & (cap - 1)
        if tdep[i] < 0:
            return i if store else -1
        if tdep[i] == x:
            same = True
            for y in range(x, n):
                if tkey[i, y] != dom[y]:
                    same = False
                    break
            if same:
                return i
    return i0 if store else -1


@jit
def _pair_bound(dom, qs, fmask, start, n):  # pragma: no cover - compiled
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


@jit
def _cmp(a, b):  # pragma: no cover - compiled
    """-1, 0 or 1: vector a before, equal to or after b, lexicographically."""
    for r in range(len(a)):
        if a[r] != b[r]:
            return -1 if a[r] < b[r] else 1
    return 0


@jit
def _better(sm, loss, idx, bsm, bloss, bidx):  # pragma: no cover - compiled
    """The key (sum, loss vector, indices) of one choice below another's."""
    if sm != bsm:
        return sm < bsm
    c = _cmp(loss, bloss)
    return c < 0 if c else _cmp(idx, bidx) < 0


@entry
def dfs_sum(q, size, allowed, pi, pj, comp, node_limit, cache_bits):  # pragma: no cover - compiled
    """The utilitarian optimum of one game (module docstring).

    ``q`` (n, S) int64 losses, ``size`` (n,) strategies per robot (columns beyond are
    padding), ``allowed`` (n, S) bool, ``pi, pj`` (P,) robot pairs with ``comp`` (P, S, S)
    bool, True = compatible. Returns (choice (n,), status, nodes): status 0 with the exact
    optimum, 1 with no compatible choice (choice -1), 2 if the node budget ran out first
    (the best compatible choice met, or -1 if none).
    """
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
