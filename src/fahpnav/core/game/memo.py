"""The cached branch and bound: the exact search for dense games (every pair constrained).

Depth-first along a static order with forward checking on bit masks and a cache of the
sub-problems met: the levels after depth m depend on the past only through their remaining
domains, so (remaining domains) -> exact best completion, or a proven lower bound, is reused
across branches. Bound: the best value of each remaining domain, consecutive levels taken in
pairs (best compatible pair). Values are exact integers: ``code`` (sum mode) or (product,
``code``) pairs compared lexicographically (product modes), so the optimum is unique and no
tie is explored twice. Past the node budget it returns the best complete choice met so far.

``_Tree`` holds what both modes share (order, values, forward-checking masks, the cache, the
node count); ``_sum_search`` and ``_product_search`` are the two recursions.
"""

from __future__ import annotations

import math
from typing import Any

from .model import _EXACT, _INCUMBENT, _Budget, _Quantised
from .reduce import _masks, _static_order


def _low(d: int) -> int:
    """The lowest set bit: the best value of a domain."""
    return (d & -d).bit_length() - 1


class _Tree:
    """The search tree of one game: levels in ``_static_order``, domains as bit masks."""

    def __init__(self, doms: list[list[int]], cons: dict, qz: _Quantised, node_limit: int):
        n = len(doms)
        self.n, self.doms, self.node_limit = n, doms, node_limit
        self.order = order = _static_order(n, cons)
        at = {r: x for x, r in enumerate(order)}
        self.ys = [[qz.code(r, k) for k in doms[r]] for r in order]
        self.fwd: list[list[list[tuple[int, int]]]] = [[[] for _ in doms[r]] for r in order]
        self.nxt = [[-1] * len(doms[r]) for r in order]  # nxt[x][a]: level x + 1 allowed
        for (i, j), c in cons.items():
            if at[i] > at[j]:
                i, j, c = j, i, c.T
            for a, mk in enumerate(_masks(c)):
                self.fwd[at[i]][a].append((at[j] - at[i] - 1, mk))
                if at[j] == at[i] + 1:
                    self.nxt[at[i]][a] = mk
        self.full = tuple((1 << len(doms[r])) - 1 for r in order)
        # rest_bound's pair bests per level x, keyed by the two domains side by side
        self.shift = [len(doms[r]) for r in order[1:]] + [0]
        self.pair_cache: list[dict[int, float]] = [{} for _ in order]
        self.memo: dict[tuple[int, ...], tuple] = {}
        self.nodes = 0
        self.pick = [0] * n  # the current path

    def expand(self) -> None:
        self.nodes += 1
        if self.nodes > self.node_limit:
            raise _Budget

    def children(self, m: int, a: int, tail: list[int]) -> tuple[int, ...] | None:
        """The remaining domains after level m takes value a (None: one is emptied)."""
        nd = tail.copy()
        for k, mk in self.fwd[m][a]:
            x = nd[k] & mk
            if not x:
                return None
            nd[k] = x
        return tuple(nd)

    def rest_bound(self, m: int, dom: tuple[int, ...]) -> tuple:
        """(best value of level m, bound on the levels after it): their best values, levels
        1-2, 3-4, ... taken in pairs (best pair of values compatible with each other).
        A pair's best depends only on its two levels' domains, which most branches leave
        as they were: each is computed once (``pair_best``) and looked up after."""
        ys, cache, shift = self.ys, self.pair_cache, self.shift
        last = len(dom) - 1
        tot: float = 0
        for k in range(1, last, 2):
            x = m + k
            key = dom[k] << shift[x] | dom[k + 1]
            best = cache[x].get(key)
            if best is None:
                best = cache[x][key] = self.pair_best(x, dom[k], dom[k + 1])
            tot += best
        if last % 2:  # the last level has no partner
            d = dom[last]
            tot += ys[m + last][(d & -d).bit_length() - 1]
        d = dom[0]
        return ys[m][(d & -d).bit_length() - 1], tot

    def pair_best(self, x: int, di: int, dj: int) -> float:
        """The best sum of values of levels x and x + 1 compatible with each other, their
        domains di, dj (inf: no compatible pair)."""
        yi, yj, nx = self.ys[x], self.ys[x + 1], self.nxt[x]
        mj = yj[(dj & -dj).bit_length() - 1]
        best: float = math.inf
        while di:
            a = (di & -di).bit_length() - 1
            di &= di - 1
            if yi[a] + mj >= best:
                break
            z = dj & nx[a]
            if z:
                v = yi[a] + yj[(z & -z).bit_length() - 1]
                if v < best:
                    best = v
        return best

    def choice(self, path: list[int]) -> tuple[int, ...]:
        """Strategy indices per robot of a path of domain positions along the order."""
        out = [0] * self.n
        for x, a in enumerate(path):
            out[self.order[x]] = self.doms[self.order[x]][a]
        return tuple(out)

    def follow(self) -> tuple[int, ...]:
        """The optimal choice, following the cached best values down from the root."""
        path, dom = [], self.full
        for m in range(self.n):
            a = _low(dom[0]) if len(dom) == 1 else self.memo[dom][-1]
            path.append(a)
            if m + 1 < self.n:
                nd = self.children(m, a, list(dom[1:]))
                assert nd is not None  # the cached best value was reached through it
                dom = nd
        return self.choice(path)


def _sum_search(t: _Tree, bound: int | None):
    """Run the sum mode; returns (found, incumbent): the incumbent [value, path] is the best
    complete choice met (what is left when the budget stops the search)."""
    n, ys, memo, pick = t.n, t.ys, t.memo, t.pick
    children, rest_bound, expand = t.children, t.rest_bound, t.expand
    inc: list[Any] = [math.inf if bound is None else bound, None]  # incumbent (value, path)
    acc = [0] * (n + 1)  # acc[m]: value of the path's levels < m

    def f(dom: tuple[int, ...], budget) -> tuple:
        """(best completion, True) if one is < budget, else (a lower bound >= budget,
        False); dom: the remaining domains of levels n - len(dom) .. n - 1."""
        m = n - len(dom)
        if len(dom) == 1:
            a = (dom[0] & -dom[0]).bit_length() - 1
            v = ys[m][a]
            if acc[m] + v < inc[0]:
                inc[:] = acc[m] + v, [*pick[:m], a]
            return (v, True) if v < budget else (v, False)
        hit = memo.get(dom)
        if hit is not None and (hit[1] or hit[0] >= budget):
            return hit
        first, rest = rest_bound(m, dom)
        if first + rest >= budget:
            memo[dom] = res = (first + rest, False, -1)
            return res
        expand()
        best, arg, d, ym, tail = math.inf, -1, dom[0], ys[m], list(dom[1:])
        while d:
            a = (d & -d).bit_length() - 1
            d &= d - 1
            c = ym[a]
            cap = best if best < budget else budget
            if c + rest >= cap:
                break  # values come in increasing order
            nd = children(m, a, tail)
            if nd is not None:
                pick[m], acc[m + 1] = a, acc[m] + c
                v, ex = f(nd, cap - c)[:2]
                if ex and c + v < best:
                    best, arg = c + v, a
        memo[dom] = res = (best, True, arg) if best < budget else (budget, False, -1)
        return res

    try:
        return f(t.full, inc[0])[1], inc
    except _Budget:
        return None, inc


def _product_search(t: _Tree, qz: _Quantised, mode: str):
    """Run a product mode (``min-prod``: losses; ``max-prod``: gains); as ``_sum_search``.

    A product is an exact integer; a sub-problem's budget is the parent's divided by the
    value taken, an exact rational. Rationals are kept as (numerator, denominator) pairs
    and compared by cross-multiplying, never normalised (``fractions.Fraction`` did that,
    and its gcds and operator dispatch were two thirds of a Nash column's run: 0.8 s for
    one sim2-12 run, docs/benchmarks.md). The infinite budget of the root is a float
    numerator over 1. Values are positive (the caller's masks keep positive losses or
    gains only), so denominators stay positive and the order of a comparison holds."""
    n, ys, memo, pick = t.n, t.ys, t.memo, t.pick
    children, expand = t.children, t.expand
    sign = 1 if mode == "min-prod" else -1
    ps = [[qz.q[r][k] if sign > 0 else qz.hold[r] - qz.q[r][k] for k in t.doms[r]]
          for r in t.order]
    inc: list[Any] = [(sign * math.inf, 0), None]  # incumbent: (product, code), path
    acc: list[Any] = [(1, 0)] * (n + 1)

    def ahead(p, y, bp, by) -> bool:  # plain numbers: the incumbent's products
        return sign * p < sign * bp or (p == bp and y < by)

    def better(pn, pd, y, bn, bd, by) -> bool:  # pn / pd better than bn / bd, exactly
        if pd != bd and not (isinstance(pn, float) or isinstance(bn, float)):
            pn, bn = pn * bd, bn * pd
        return sign * pn < sign * bn or (pn == bn and y < by)

    def f(dom: tuple[int, ...], bn, bd, by) -> tuple:
        """Like the sum mode's, values and budget being (product, code) pairs; a value or
        budget p / d as (p, d, code)."""
        m = n - len(dom)
        if len(dom) == 1:
            a = _low(dom[0])
            p, y = ps[m][a], ys[m][a]
            if ahead(acc[m][0] * p, acc[m][1] + y, *inc[0]):
                inc[:] = (acc[m][0] * p, acc[m][1] + y), [*pick[:m], a]
            return p, 1, y, better(p, 1, y, bn, bd, by)
        hit = memo.get(dom)
        if hit is not None and (hit[3] or not better(hit[0], hit[1], hit[2], bn, bd, by)):
            return hit
        first = [_low(d) for d in dom]
        rp = math.prod(ps[m + k][a] for k, a in enumerate(first) if k)
        ry = sum(ys[m + k][a] for k, a in enumerate(first) if k)
        p0, y0 = ps[m][first[0]] * rp, ys[m][first[0]] + ry
        res: tuple
        if not better(p0, 1, y0, bn, bd, by):
            memo[dom] = res = (p0, 1, y0, False, -1)
            return res
        expand()
        best: tuple[Any, int, int] | None = None
        arg, d, tail = -1, dom[0], list(dom[1:])
        while d:
            a = _low(d)
            d &= d - 1
            p, y = ps[m][a], ys[m][a]
            cn, cd, cy = best if best is not None and better(*best, bn, bd, by) else (bn, bd, by)
            if not better(p * rp, 1, y + ry, cn, cd, cy):
                break  # values come in increasing order
            nd = children(m, a, tail)
            if nd is not None:
                pick[m], acc[m + 1] = a, (acc[m][0] * p, acc[m][1] + y)
                vn, vd, vy, ex = f(nd, cn, cd if isinstance(cn, float) else cd * p, cy - y)[:4]
                if ex and (best is None or better(p * vn, vd, y + vy, *best)):
                    best, arg = (p * vn, vd, y + vy), a
        if best is not None and better(*best, bn, bd, by):
            memo[dom] = res = (*best, True, arg)
        else:
            memo[dom] = res = (bn, bd, by, False, -1)
        return res

    try:
        return f(t.full, inc[0][0], 1, inc[0][1])[3], inc
    except _Budget:
        return None, inc


def _memo_search(doms: list[list[int]], cons: dict, qz: _Quantised, mode: str,
                 bound: int | None, node_limit: int):
    """(choice or None, search nodes, status) of the cached branch and bound (module
    docstring); ``mode`` "sum" (choices with key sum ``< bound`` only, if given),
    "min-prod" or "max-prod"."""
    t = _Tree(doms, cons, qz, node_limit)
    found, inc = _sum_search(t, bound) if mode == "sum" else _product_search(t, qz, mode)
    if found is None:  # the budget stopped it
        return (None if inc[1] is None else t.choice(inc[1])), t.nodes, _INCUMBENT
    if not found:
        return None, t.nodes, _EXACT
    return t.follow(), t.nodes, _EXACT
