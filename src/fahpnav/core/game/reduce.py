"""Reductions shared by the exact searches: arc consistency and neighbourhood dominance
(``_reduce``), the min-fill elimination order of bucket elimination, bit masks and the
static search order of the cached branch and bound."""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np

from .model import Game


def _elimination_order(n: int, edges: set[tuple[int, int]],
                       size: list[int]) -> tuple[list[int], int]:
    """Greedy min-fill order (ties: smallest table, then index); first = eliminated first.
    Also returns the largest bucket table (entries) that eliminating in this order builds."""
    nb: dict[int, set[int]] = {r: set() for r in range(n)}
    for i, j in edges:
        nb[i].add(j)
        nb[j].add(i)
    out, widest = [], 1
    while nb:
        def cost(r):
            ns = sorted(nb[r])
            fill = sum(b not in nb[a] for a, b in itertools.combinations(ns, 2))
            return fill, math.prod(size[x] for x in ns) * size[r], r
        c, r = min((cost(r), r) for r in nb)
        widest = max(widest, c[1])
        for a, b in itertools.combinations(nb[r], 2):
            nb[a].add(b)
            nb[b].add(a)
        for a in nb.pop(r):
            nb[a].discard(r)
        out.append(r)
    return out, widest


# _NOT_BEFORE[a, b]: 0 where b comes before a, else 1 (float32, added to exact counts)
_NOT_BEFORE = 1 - np.tri(64, 64, -1, dtype=np.float32)


def starts(blocks: list[np.ndarray]) -> list[int]:
    """Where each block begins among the blocks' columns side by side."""
    out, at = [], 0
    for b in blocks:
        out.append(at)
        at += b.shape[1]
    return out


def _reduce(doms: list[list[int]], cons: dict) -> bool:
    """In place, to a fixpoint: drop strategies with no compatible strategy of some neighbour
    (arc consistency) or dominated by an earlier one (no lower weight, compatible with a
    superset). Exact for keys that prefer, robot by robot, higher weight then lower index.
    Returns False if some robot is left with no strategy."""
    nbrs: dict[int, list[tuple[int, int]]] = {r: [] for r in range(len(doms))}
    for i, j in cons:
        nbrs[i].append((i, j))
        nbrs[j].append((i, j))
    dirty = set(range(len(doms)))
    while dirty:
        r = dirty.pop()
        if not nbrs[r]:  # unconstrained: only the best strategy can be chosen
            kept = np.zeros(1, np.intp)
        else:
            blocks = [cons[p] if p[0] == r else cons[p].T for p in nbrs[r]]
            m = np.concatenate(blocks, axis=1)
            k = len(m)
            mf = m.astype(np.float32)  # BLAS; counts of a few hundred are exact in float32
            # miss[a, b]: columns where a is compatible and b is not; 0 with b before a: b
            # is compatible wherever a is and comes first, so a is dominated
            miss = mf @ (1.0 - mf).T
            miss += (_NOT_BEFORE[:k, :k] if k <= len(_NOT_BEFORE)
                     else 1 - np.tri(k, k, -1, dtype=np.float32))
            # ... and a compatible strategy left with every neighbour (each block's columns)
            kept = np.flatnonzero(np.logical_or.reduceat(m, starts(blocks), axis=1).all(1)
                                  & (miss.min(1) > 0))
        if len(kept) == len(doms[r]):
            continue
        if not len(kept):
            return False
        dr = doms[r]
        doms[r] = [dr[x] for x in kept.tolist()]
        for p in nbrs[r]:
            cons[p] = cons[p][kept] if p[0] == r else cons[p][:, kept]
            dirty.add(p[1] if p[0] == r else p[0])
    return True


def _loss_index(qi: list[int], k: int) -> tuple[int, int]:
    return qi[k], k


def _reduced(game: Game, allowed: list[np.ndarray], q: list[list[int]]):
    """Domains (strategy indices, by increasing loss then index) and the constraint tables
    between them after ``_reduce`` (all-compatible pairs dropped), or None if infeasible."""
    doms = [sorted(np.flatnonzero(a).tolist(), key=functools.partial(_loss_index, qi))
            for a, qi in zip(allowed, q, strict=True)]
    if not all(doms):
        return None
    cons = {p: c.take(doms[p[0]], 0).take(doms[p[1]], 1) for p, c in game.compatible.items()}
    if not _reduce(doms, cons):
        return None
    return doms, {p: c for p, c in cons.items() if not c.all()}


def _masks(c: np.ndarray) -> list[int]:
    """Bit masks of the rows of a bool matrix (bit b = column b)."""
    k = c.shape[1]
    if k < 63:
        return (c.astype(np.int64) @ (np.int64(1) << np.arange(k, dtype=np.int64))).tolist()
    return [sum(1 << b for b in np.flatnonzero(row).tolist()) for row in c]


def _static_order(n: int, cons: dict) -> list[int]:
    """Maximum cardinality search weighted by tightness (number of incompatible strategy
    pairs): next comes the robot most constrained by those already ordered (ties: the most
    constrained overall, then the lowest index). Chains and rings are walked along, so few
    future domains depend on the past; dense games start with their tightest robots."""
    tight = [0] * n
    link: list[dict[int, int]] = [{} for _ in range(n)]
    for (i, j), c in cons.items():
        t = int(c.size - np.count_nonzero(c))
        link[i][j] = link[j][i] = t
        tight[i] += t
        tight[j] += t
    score = [0] * n  # tightness towards the robots already ordered
    order: list[int] = []
    left = set(range(n))
    while left:
        r = max(left, key=lambda v: (score[v], tight[v], -v))
        order.append(r)
        left.remove(r)
        for v, t in link[r].items():
            score[v] += t
    return order

