"""The compiled exact search of utilitarian games (numba): what ``solve`` runs for a sum
search (``solve._compiled``), in place of reduction and the Python searches.

The same method as theirs, in compiled code on 64-bit integers (a robot's strategies fit
one bit mask: at most 63):

* reduction to a fixpoint (``_reduce``: arc consistency and neighbourhood dominance, as
  ``reduce._reduce``);
* levels in a static order (maximum cardinality search by tightness, as
  ``reduce._static_order``), each level's strategies by increasing loss, then index;
* a depth-first branch and bound with forward checking on bit masks, its bound the best
  compatible pairs of consecutive open levels (``_pair``, as ``memo``'s). A node updates
  its parent's bounds rather than recomputing them: only a level's later neighbours are
  narrowed, so only their smallest losses and the pairs that hold them can change, and a
  pair's value stays where its best two values are left (on the games of whole runs the
  search takes 0.71-0.80 of 81e4006's time, the same nodes: ``benchmarks/bench_dfs.py``,
  docs/benchmarks.md, "The game search's bounds kept incrementally";
  ``benchmarks/dfs_reference.py`` recomputes every bound, and ``tests/test_game_dfs.py``
  checks that the two visit the same nodes);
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
def _reduce(dom, fmask, nb, nnb):  # pragma: no cover - compiled
    """In place, to a fixpoint, ``reduce._reduce``'s reductions on bit masks: drop a level's
    strategy with no compatible strategy left in some neighbour's domain, or dominated by an
    earlier one (bits run by loss then index: no larger loss) compatible wherever it is.
    Neither can be in the optimum (swapping in the dominating strategy keeps the choice
    compatible and lowers its key). False if a domain empties. Level x's neighbours are
    ``nb[x, :nnb[x]]``."""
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
                for t in range(nnb[x]):
                    y = nb[x, t]
                    if fmask[x, a, y] & dom[y] == 0:
                        live = False
                        break
                if live:  # dominated by a kept earlier strategy?
                    e = keep
                    while e:
                        b = _low(e)
                        e &= e - 1
                        dominated = True
                        for t in range(nnb[x]):
                            y = nb[x, t]
                            if fmask[x, a, y] & dom[y] & ~fmask[x, b, y]:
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
def _pair(dom, qs, fnext, y, n):  # pragma: no cover - compiled
    """The smallest loss of levels y and y + 1 with domains ``dom``: their best compatible
    two values (``memo``'s bound; ``_BIG`` if none), or level y's smallest if y is the
    last; and where it is, bits a * 64 + b (level y's bit a, level y + 1's b; -1 if none).
    In domains narrowed from these, the same value wherever that a and b are left."""
    di = dom[y]
    if y + 1 >= n:
        a = _low(di)
        return qs[y, a], a * 64
    dj = dom[y + 1]
    mj = qs[y + 1, _low(dj)]
    best, where = _BIG, -1
    while di:
        a = _low(di)
        di &= di - 1
        v = qs[y, a] + mj
        if v >= best:
            break
        z = dj & fnext[y, a]
        if z:
            b = _low(z)
            v = qs[y, a] + qs[y + 1, b]
            if v < best:
                best, where = v, a * 64 + b
    return best, where


@jit
def _kept(dom, y, n, where):  # pragma: no cover - compiled
    """Whether the bits ``where`` of ``_pair``'s (levels y and y + 1) are in ``dom``."""
    if where < 0 or not (dom[y] >> (where >> 6)) & 1:
        return False
    return y + 1 >= n or (dom[y + 1] >> (where & 63)) & 1 != 0


@jit
def _pair_sum(pv, start, n):  # pragma: no cover - compiled
    """A lower bound on the losses of levels ``start`` .. n - 1: the sum of the values
    ``pv[y]`` (``_pair``'s) of the consecutive pairs from ``start``; ``_BIG`` if some pair
    has no compatible two values."""
    tot = 0
    for y in range(start, n, 2):
        if pv[y] == _BIG:
            return _BIG
        tot += pv[y]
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


@jit
def _levels(q, size, allowed, pi, pj, comp):  # pragma: no cover - compiled
    """``dfs_sum``'s game as levels: (feasible, order, vals, qs, dom, fmask, nb, nnb), level
    x being robot ``order[x]``, its strategies by (loss, index) at bits 0, 1, ...
    (``vals[x, b]`` the strategy, ``qs[x, b]`` its loss, -1 and 0 beyond), ``dom`` the
    reduced domains, ``fmask`` as below, ``nb[x, :nnb[x]]`` level x's neighbours in
    increasing order. Not feasible if a robot has no allowed strategy or reduction empties
    a domain."""
    n = len(size)
    s = q.shape[1]
    tight = np.zeros(len(pi), np.int64)
    for p in range(len(pi)):  # each pair's incompatible allowed pairs of strategies
        i, j = pi[p], pj[p]
        t = 0
        for a in range(size[i]):
            if allowed[i, a]:
                for b in range(size[j]):  # branch-free: compiled to vector code
                    t += allowed[j, b] > comp[p, a, b]
        tight[p] = t
    order = _order(n, pi, pj, tight)
    at = np.empty(n, np.int64)
    for x in range(n):
        at[order[x]] = x
    # level x's strategies by (loss, index): vals[x, b] is the strategy at bit b
    vals = np.full((n, s), -1, np.int64)
    qs = np.zeros((n, s), np.int64)
    dom = np.zeros(n, np.int64)  # the domains, bit masks
    count = np.zeros(n, np.int64)  # level x's strategies: bits 0 .. count[x] - 1
    fmask = np.full((n, s, n), -1, np.int64)
    nb = np.zeros((n, n), np.int64)
    nnb = np.zeros(n, np.int64)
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
            return False, order, vals, qs, dom, fmask, nb, nnb
        count[x] = c
        dom[x] = (np.int64(1) << c) - 1
    # fmask[x, a, y]: level y's strategies compatible with level x's strategy a (-1: all)
    nbr = np.zeros((n, n), np.bool_)
    col = np.zeros(s, np.int64)
    for p in range(len(pi)):
        x, y = at[pi[p]], at[pj[p]]
        nbr[x, y] = nbr[y, x] = True
        col[:] = 0  # col[b]: the bits a of level x's strategies incompatible with b
        for a in range(count[x]):
            row = comp[p, vals[x, a]]
            m = np.int64(0)  # the bits b of level y's strategies incompatible with a
            for b in range(count[y]):
                bit = np.int64(not row[vals[y, b]])
                m |= bit << b
                col[b] |= bit << a
            fmask[x, a, y] &= ~m
        for b in range(count[y]):
            fmask[y, b, x] &= ~col[b]
    # level x's neighbours nb[x, :nnb[x]], in increasing order
    for x in range(n):
        for y in range(n):
            if nbr[x, y]:
                nb[x, nnb[x]] = y
                nnb[x] += 1
    return _reduce(dom, fmask, nb, nnb), order, vals, qs, dom, fmask, nb, nnb


@entry
def dfs_sum(q, size, allowed, pi, pj, comp, node_limit, cache_bits):  # pragma: no cover - compiled
    """The utilitarian optimum of one game (module docstring).

    ``q`` (n, S) int64 losses, ``size`` (n,) strategies per robot (columns beyond are
    padding), ``allowed`` (n, S) bool, ``pi, pj`` (P,) robot pairs with ``comp`` (P, S, S)
    bool, True = compatible. Returns (choice (n,), status, nodes): status 0 with the exact
    optimum, 1 with no compatible choice (choice -1), 2 if the node budget ran out first
    (the best compatible choice met, or -1 if none). The sum of every robot's largest loss
    must fit an int64 (``solve``'s quantised losses are at most about 2e12 each).
    """
    n = len(size)
    s = q.shape[1]
    feasible, order, vals, qs, dom0, fmask, nb, nnb = _levels(q, size, allowed, pi, pj, comp)
    if not feasible:
        return np.full(n, -1, np.int64), 1, 0
    dom = np.zeros((n + 1, n), np.int64)  # dom[x, y]: level y's domain at depth x
    dom[0] = dom0
    # level x's neighbours after it: the only levels whose domains its choice narrows
    # (fmask is all ones for the others)
    later = np.zeros((n, n), np.int64)
    nlater = np.zeros(n, np.int64)
    for x in range(n):
        for t in range(nnb[x]):
            if nb[x, t] > x:
                later[x, nlater[x]] = nb[x, t]
                nlater[x] += 1
    rem = np.zeros(n, np.int64)  # strategies of level x still to try at depth x
    acc = np.zeros(n + 1, np.int64)  # losses of levels < x
    rest = np.zeros(n + 1, np.int64)  # bound on the levels > x at depth x
    low = np.zeros(n + 1, np.int64)  # the smallest losses of the levels > x at depth x
    fnext = np.full((n, s), -1, np.int64)  # fmask[y, a, y + 1], contiguous for _pair
    for y in range(n - 1):
        fnext[y] = fmask[y, :, y + 1]
    pv = np.zeros((n + 1, n), np.int64)  # pv[x, y], pw[x, y]: _pair(dom[x], y), y > x
    pw = np.zeros((n + 1, n), np.int64)
    narrowed = np.zeros(n, np.int64)  # the levels a node narrowed, in increasing order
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
    for y in range(1, n):
        pv[0, y], pw[0, y] = _pair(dom[0], qs, fnext, y, n)
        low[0] += qs[y, _low(dom[0, y])]
    rest[0] = _pair_sum(pv[0], 1, n)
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
        # forward check: only the later neighbours' domains change; lb, the open levels'
        # smallest losses, is low[x] with theirs replaced
        for y in range(x + 1, n):
            dom[x + 1, y] = dom[x, y]
        ok = True
        lb = low[x]
        k = 0
        for t in range(nlater[x]):
            y = later[x, t]
            o = dom[x, y]
            d = o & fmask[x, a, y]
            if d != o:
                if d == 0:
                    ok = False
                    break
                dom[x + 1, y] = d
                lb += qs[y, _low(d)] - qs[y, _low(o)]
                narrowed[k] = y
                k += 1
        if not ok:
            continue
        pick[x] = a
        if c + lb > bsum:
            continue
        if x + 1 < n:  # the pair bound from x + 1: rest[x]'s pairs, those narrowed again
            lp = rest[x]  # finite: depth x has no nodes otherwise
            last = -1
            for t in range(k):
                y = narrowed[t]
                y -= (y - x - 1) & 1  # the first level of its pair
                if y != last:
                    last = y
                    if _kept(dom[x + 1], y, n, pw[x, y]):
                        continue  # the same value
                    v, _ = _pair(dom[x + 1], qs, fnext, y, n)
                    if v == _BIG:
                        lp = _BIG
                        break
                    lp += v - pv[x, y]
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
        # depth x + 1's pair values: depth x's, those of the pairs holding a narrowed level
        # (it and the one before it) computed again
        for y in range(x + 2, n):
            pv[x + 1, y] = pv[x, y]
            pw[x + 1, y] = pw[x, y]
        last = x + 1
        for t in range(k):
            y = narrowed[t]
            for z in range(max(y - 1, last + 1), y + 1):
                if not _kept(dom[x + 1], z, n, pw[x, z]):
                    pv[x + 1, z], pw[x + 1, z] = _pair(dom[x + 1], qs, fnext, z, n)
            last = y
        x += 1
        low[x] = lb - qs[x, _low(dom[x, x])]
        rest[x] = _pair_sum(pv[x], x + 1, n)
        rem[x] = dom[x, x] if rest[x] < _BIG else 0
    if not found:
        return np.full(n, -1, np.int64), 1, nodes
    return bidx, 0, nodes
