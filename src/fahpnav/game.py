"""Cooperative move selection: one strategy per robot, jointly, with no colliding pair.

Robot ``i`` has ``k_i`` strategies (candidate moves; the LAST one is always "hold position")
with payoffs ``u_i`` (its FAHP scores). ``d_i = max_k u_i[k]`` is its best non-cooperative
payoff, ``loss_i = d_i - u_i`` and ``gain_i = u_i - u0_i`` with ``u0_i`` the hold payoff.

Paper (Sensors 2020, 20(10), 2827), eq. 21-22: Nash arbitration, the joint choice minimising
the product of payoff losses ``prod |d_i - u_i|``; eq. 23-24: pairs of solution points closer
than ``d_min`` are excluded. Rules (``RULES``):

* ``"nash-loss"`` -- eq. 21-22 literally: minimise ``prod loss_i``. Any feasible choice in
  which one robot keeps its best has product 0, so ties are broken by the smallest
  ``sum loss_i``.
* ``"nash-bargaining"`` (ours) -- the textbook Nash bargaining solution with "everyone holds"
  as disagreement point: over individually rational choices (``gain_i >= 0``), maximise
  ``prod gain_i``, ties broken by the smallest ``sum loss_i``.
* ``"utilitarian"`` (ours) -- minimise ``sum loss_i``.

Final tie-break for every rule: lexicographically smallest loss vector (robot 0 first), then
lexicographically smallest strategy-index tuple.

Ties and exactness. "Equal within a tolerance" is not transitive, so we quantise instead:
every loss is rounded to an integer multiple of ``tol = TIE_TOL * scale`` (``scale`` = largest
|payoff| in the game, 1 for normalised payoffs) and all rule keys (sums, products, vectors)
are computed exactly on those integers. A loss within ``tol`` of zero is a zero loss; IR and
positive gain are judged on the quantised losses too. The result is a total order, so the
optimum is unique and ``solve`` and ``solve_brute_force`` agree exactly.

Deviation from the paper: compatibility uses the continuous closest approach of simultaneous
straight-line motions (``motion_conflicts``), not the end points only (eq. 23), which misses
robots that swap places through each other.

Method (chosen by measurement, docs/benchmarks.md): every rule reduces to one or a few
searches for the key-smallest compatible choice, the key being (sum of losses, loss vector,
index tuple), or (product of losses / gains, then that) on the strategies where they are
non-zero, the product-0 cases being split off exactly. The whole key is exact integer
arithmetic: ``_Quantised.code`` folds the tie-breaks into one integer per robot and
strategy whose sum orders choices exactly like the key, so the optimum is unique and ties
need no enumeration. Each search: arc consistency and neighbourhood dominance
(a strategy compatible with a subset of what a better one allows is never optimal), then

* if bucket elimination along a min-fill order is exact within ``BUCKET_LIMIT`` (the
  sparse graphs of most crowds; sum rules): a depth-first search whose bound at every depth
  is the exact best completion value, so it walks straight to an optimal sum; the
  tie-break then visits only optimal-valued choices, and only if the walk met a tie;
* otherwise (dense games, e.g. 12 robots meeting in the middle: every pair constrained):
  a depth-first branch and bound along a static order with forward checking on bit masks,
  a bound from the remaining domains' best values (best compatible pairs), and a cache of
  every sub-problem met, keyed by the remaining domains (they determine it), holding its
  exact optimum or a proven lower bound.

Small games skip the searches: up to ``ENUMERATE_LIMIT`` joint choices ``solve`` compares
them all at once in numpy (``_enumerate``, the same keys), and ``solve_batch`` does so for
many utilitarian games of equal size together (the planner's two- and three-robot games).
Games of more than ``MAX_EXACT_ROBOTS`` robots go to ``anytime`` (``parallel_greedy``):
feasible by construction, not optimal, reported ``exact=False``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from fractions import Fraction
from functools import cached_property

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

__all__ = [
    "RULES", "TIE_TOL", "Game", "GameSolution", "InfeasibleGame", "components",
    "motion_conflicts", "pair_conflicts", "pass_side_ok", "pair_sides_ok", "solve",
    "solve_brute_force", "solve_batch", "anytime", "parallel_greedy",
]

RULES = ("utilitarian", "nash-bargaining", "nash-loss")
# Quantum of the loss scale, relative to the largest |payoff| in the game: losses (and so
# gains and every rule's objective) that differ by less than this compare as equal.
TIE_TOL = 1e-12
# Largest bucket table (entries) for which a search uses bucket elimination (exact bounds);
# beyond it the cached branch and bound. 14 strategies: scopes of 4 robots fit.
BUCKET_LIMIT = 40_000


#: Search-node budget of one ``_search`` (nodes: expanded search nodes, 10-20 us each in
#: the cached branch and bound, so about 0.3 s at the budget). A safety net: the exact runs
#: of the paper's scenarios stay well below it (sim2-12: at most 7 826). Past it the search
#: stops and returns its best compatible choice (``greedy`` if it has none), and the
#: solution says ``exact=False``; ``optimal`` tells whether the optimal value had been
#: proven already (only the tie-break among optimal choices unfinished).
NODE_LIMIT = 20_000

#: Games with at most this many joint choices are solved by enumerating them all at once
#: (``_enumerate``, numpy): faster than any search below it (two robots: 18 x 18 with the
#: planner's 14 candidates, 3 slower steps and hold).
ENUMERATE_LIMIT = 4096

#: Games with more robots than this skip the exact search and go to ``anytime``: the
#: exact key folds every robot's tie-break digits into one integer (``_Quantised``), which
#: grows as k ** (2 n) for k strategies, and a dense game that large could not be
#: searched within a cycle anyway. Such games only arise in dense crowds: a game is a
#: connected set of robots whose chosen motions conflict, not every robot within range.
MAX_EXACT_ROBOTS = 48


class _Budget(Exception):
    pass


class InfeasibleGame(ValueError):
    """No joint choice (for ``nash-bargaining``: no individually rational one) is compatible."""


def pair_conflicts(r0, di, dj, d_min) -> np.ndarray:
    """Batched ``motion_conflicts``: ``(P, A, B)`` bool for P pairs at once.

    ``r0`` (P, 2) is p_i - p_j, ``di`` (P, A, 2) and ``dj`` (P, B, 2) the displacements of
    each pair's two robots, ``d_min`` a scalar or (P,). True where the two come closer than
    ``d_min`` at some t in [0, 1] of the simultaneous linear motion. Closed form in relative
    motion: ``r(t) = r0 + t v``, ``t* = clip(-r0.v / v.v, 0, 1)``.
    """
    r0 = np.asarray(r0, float).reshape(-1, 2)
    di, dj = np.asarray(di, float), np.asarray(dj, float)
    rx, ry = r0[:, 0, None, None], r0[:, 1, None, None]
    vx = di[:, :, None, 0] - dj[:, None, :, 0]  # (P, A, B), component by component:
    vy = di[:, :, None, 1] - dj[:, None, :, 1]  # several times faster than einsum here
    vv = vx * vx + vy * vy
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(vv > 0, -(vx * rx + vy * ry) / vv, 0.0)
    np.clip(t, 0.0, 1.0, out=t)
    cx, cy = rx + t * vx, ry + t * vy
    d2 = np.asarray(d_min, float).reshape(-1, 1, 1) ** 2
    return cx * cx + cy * cy < d2


def motion_conflicts(p_i, ends_i, p_j, ends_j, d_min: float) -> np.ndarray:
    """``(k_i, k_j)`` bool: True where robots i, j moving ``p -> ends[a]``, ``p -> ends[b]``
    simultaneously (linear, same duration) come closer than ``d_min`` for some t in [0, 1]
    (``pair_conflicts`` for one pair)."""
    p_i, p_j = np.asarray(p_i, float), np.asarray(p_j, float)
    di = np.asarray(ends_i, float).reshape(-1, 2) - p_i
    dj = np.asarray(ends_j, float).reshape(-1, 2) - p_j
    return pair_conflicts((p_i - p_j)[None], di[None], dj[None], float(d_min))[0]


def pair_sides_ok(r0, di, dj, side) -> np.ndarray:
    """Batched ``pass_side_ok``: ``(P, A, B)`` for P pairs (``r0`` (P, 2) = p_i - p_j,
    displacements ``di`` (P, A, 2), ``dj`` (P, B, 2), ``side`` (P,))."""
    r0 = np.asarray(r0, float).reshape(-1, 2)
    di, dj = np.asarray(di, float), np.asarray(dj, float)
    rx, ry = r0[:, 0, None, None], r0[:, 1, None, None]
    vx = di[:, :, None, 0] - dj[:, None, :, 0]
    vy = di[:, :, None, 1] - dj[:, None, :, 1]
    cross = rx * vy - ry * vx
    side = np.asarray(side, float).reshape(-1, 1, 1)
    return ~(((vx * rx + vy * ry) < 0) & (side * cross < 0))


def pass_side_ok(p_i, ends_i, p_j, ends_j, side: float) -> np.ndarray:
    """``(k_i, k_j)`` bool: False where the pair approaches (``r0 . v < 0``) turning the
    wrong way, i.e. with ``side * cross(r0, v) < 0``, for relative position
    ``r0 = p_i - p_j`` and relative displacement ``v = (ends_i[a] - p_i) - (ends_j[b] - p_j)``.

    ``cross(r0, v) > 0`` (counter-clockwise relative motion) is two robots passing each other
    on the right; the sign does not depend on which of the two is ``i``. ``side = 0``
    allows every pair.
    """
    p_i, p_j = np.asarray(p_i, float), np.asarray(p_j, float)
    di = np.asarray(ends_i, float).reshape(-1, 2) - p_i
    dj = np.asarray(ends_j, float).reshape(-1, 2) - p_j
    return pair_sides_ok((p_i - p_j)[None], di[None], dj[None], float(side))[0]


def components(positions, interaction_range: float) -> list[list[int]]:
    """Connected components of "centre distance <= interaction_range" (chains join).

    Members sorted; components sorted by smallest member.
    """
    pts = np.asarray(positions, float).reshape(-1, 2)
    n = len(pts)
    if n == 0:
        return []
    pairs = cKDTree(pts).query_pairs(float(interaction_range), output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    groups: dict[int, list[int]] = {}
    for i, lab in enumerate(labels.tolist()):
        groups.setdefault(lab, []).append(i)
    return sorted(groups.values(), key=lambda g: g[0])


@dataclass(frozen=True, eq=False)
class Game:
    """``payoffs[i]``: ``(k_i,)`` floats, last = hold. ``compatible[(i, j)]`` (i < j):
    ``(k_i, k_j)`` bool, True = allowed together; a missing pair is all allowed."""

    payoffs: tuple[np.ndarray, ...]
    compatible: dict[tuple[int, int], np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        pay = []
        for i, u in enumerate(self.payoffs):
            a = np.array(u, dtype=float).reshape(-1)
            if a.size == 0 or not np.all(np.isfinite(a)):
                raise ValueError(f"robot {i}: payoffs must be a non-empty finite vector")
            a.setflags(write=False)
            pay.append(a)
        comp = {}
        for (i, j), c in self.compatible.items():
            if not 0 <= i < j < len(pay):
                raise ValueError(f"compatible key {(i, j)} must satisfy 0 <= i < j < n")
            c = np.array(c, dtype=bool)
            if c.shape != (pay[i].size, pay[j].size):
                raise ValueError(f"compatible[{(i, j)}] has shape {c.shape}")
            c.setflags(write=False)
            comp[(int(i), int(j))] = c
        object.__setattr__(self, "payoffs", tuple(pay))
        object.__setattr__(self, "compatible", comp)

    @property
    def n(self) -> int:
        return len(self.payoffs)

    @classmethod
    def from_motion(cls, positions, ends_list: Sequence, payoffs: Sequence, d_min,
                    also=None) -> Game:
        """Compatibility from ``motion_conflicts``; ``ends_list[i]`` ends with the hold row
        (= ``positions[i]``). ``d_min``: one distance, or an ``(n, n)`` array of per-pair
        distances (entry ``[i, j]``, i < j, is used). ``also(i, j)``: optional further
        ``(k_i, k_j)`` bool mask ANDed in on the pairs that have a conflict (so a pair that
        cannot meet stays unconstrained). Pairs too far apart to ever conflict are left out."""
        pos = np.asarray(positions, float).reshape(-1, 2)
        ends = [np.asarray(e, float).reshape(-1, 2) for e in ends_list]
        if [len(e) for e in ends] != [np.size(u) for u in payoffs] or len(ends) != len(pos):
            raise ValueError("need one ends array per robot, with one row per payoff")
        dm = np.broadcast_to(np.asarray(d_min, float), (len(pos), len(pos)))
        reach = [np.linalg.norm(e - p, axis=1).max() for p, e in zip(pos, ends, strict=True)]
        comp = {}
        for i, j in itertools.combinations(range(len(pos)), 2):
            d = float(dm[i, j])
            if np.linalg.norm(pos[i] - pos[j]) >= d + reach[i] + reach[j]:
                continue
            ok = ~motion_conflicts(pos[i], ends[i], pos[j], ends[j], d)
            if also is not None and not ok.all():
                ok &= also(i, j)
            if not ok.all():
                comp[(i, j)] = ok
        return cls(tuple(payoffs), comp)

    def feasible(self, choice: Sequence[int]) -> bool:
        """True if every pair of the joint choice is compatible."""
        return all(c[choice[i], choice[j]] for (i, j), c in self.compatible.items())


@dataclass(frozen=True, eq=False)
class GameSolution:
    """``objective``: sum of losses (utilitarian), product of losses (nash-loss) or product
    of gains (nash-bargaining), in payoff units. ``nodes``: search nodes (0 = brute force).
    ``exact``: the optimum with the module's tie-breaks, i.e. what ``solve_brute_force``
    returns. ``optimal``: the objective is optimal (always so when ``exact``); with
    ``exact=False`` it tells a node budget that cut only the tie-break among optimal choices
    short (``optimal=True``) from one that stopped before the optimum was proven."""

    choice: tuple[int, ...]
    payoffs: np.ndarray
    losses: np.ndarray
    objective: float
    rule: str
    nodes: int = 0
    exact: bool = True
    optimal: bool = True


class _Quantised:
    """Integer losses of a game and the exact rule keys (smaller key = better).

    ``code(r, k)``: one integer per robot and strategy whose sum over a joint choice orders
    choices exactly like the utilitarian key (sum of losses, loss vector, strategy indices):
    the sum of losses times ``unit``, plus per robot two base-``base`` digits -- the rank of
    its loss among its distinct losses and its strategy index -- at positions that make robot
    0 the most significant (loss digits above all index digits). The digits of different
    robots never overlap and their total stays below ``unit``, so the sum is exact.
    """

    def __init__(self, game: Game, rule: str) -> None:
        if rule not in RULES:
            raise ValueError(f"unknown rule {rule!r}; expected one of {RULES}")
        self.game, self.rule = game, rule
        scale = max((float(np.abs(u).max()) for u in game.payoffs), default=1.0) or 1.0
        tol = TIE_TOL * scale
        self.q = [np.rint((u.max() - u) / tol).astype(np.int64).tolist() for u in game.payoffs]
        self.hold = [q[-1] for q in self.q]  # quantised loss of holding = max gain
        self.base = max((len(x) for x in self.q), default=1)
        self.unit = self.base ** (2 * len(self.q))

    @cached_property
    def digits(self) -> list[list[int]]:
        n, out = len(self.q), []
        for r, qr in enumerate(self.q):
            rank = {v: i for i, v in enumerate(sorted(set(qr)))}
            hi, lo = self.base ** (2 * n - 1 - r), self.base ** (n - 1 - r)
            out.append([rank[v] * hi + k * lo for k, v in enumerate(qr)])
        return out

    def code(self, r: int, k: int) -> int:
        return self.q[r][k] * self.unit + self.digits[r][k]

    def lex(self, choice: Sequence[int]) -> int:
        """Sum of ``code``: orders choices like ``tail``."""
        return sum(self.code(r, k) for r, k in enumerate(choice))

    def tail(self, choice: Sequence[int]) -> tuple:
        """The utilitarian key: sum of losses, loss vector, strategy indices."""
        qs = [q[c] for q, c in zip(self.q, choice, strict=True)]
        return (sum(qs), tuple(qs), tuple(choice))

    def key(self, choice: Sequence[int]) -> tuple:
        tail = self.tail(choice)
        qs = tail[1]
        if self.rule == "nash-loss":
            return (math.prod(qs), *tail)
        if self.rule == "nash-bargaining":
            return (-math.prod(h - x for h, x in zip(self.hold, qs, strict=True)), *tail)
        return tail

    def ir_masks(self) -> list[np.ndarray]:
        return [np.asarray(q) <= h for q, h in zip(self.q, self.hold, strict=True)]

    def solution(self, choice: Sequence[int], nodes: int) -> GameSolution:
        choice = tuple(int(c) for c in choice)
        u = np.array([p[c] for p, c in zip(self.game.payoffs, choice, strict=True)])
        loss = np.array([p.max() for p in self.game.payoffs]) - u
        if self.rule == "utilitarian":
            obj = float(loss.sum())
        elif self.rule == "nash-loss":
            obj = float(np.prod(loss))
        else:
            obj = float(np.prod(u - np.array([p[-1] for p in self.game.payoffs])))
        return GameSolution(choice, u, loss, obj, self.rule, nodes)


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
    games of at most ``ENUMERATE_LIMIT`` joint choices (most games in a crowd: two or three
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


def _elimination_order(n: int, edges: set[tuple[int, int]],
                       size: list[int]) -> tuple[list[int], int]:
    """Greedy min-fill order (ties: smallest table, then index); first = eliminated first.
    Also returns the largest bucket table (entries) that eliminating in this order builds."""
    nb = {r: set() for r in range(n)}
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


_LOWER = np.tri(64, 64, -1, dtype=bool)  # _LOWER[a, b]: b comes before a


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
            keep = np.arange(len(doms[r])) == 0
        else:
            blocks = [cons[p] if p[0] == r else cons[p].T for p in nbrs[r]]
            keep = blocks[0].any(1)
            for b in blocks[1:]:
                keep &= b.any(1)  # a compatible strategy left with every neighbour
            m = np.hstack(blocks)
            mf = m.astype(np.float32)  # BLAS; counts of a few hundred are exact in float32
            cover = (mf @ (1.0 - mf).T) == 0  # cover[a, b]: b is compatible wherever a is
            k = len(m)
            lower = _LOWER[:k, :k] if k <= len(_LOWER) else np.tri(k, k, -1, dtype=bool)
            keep &= ~(cover & lower).any(1)  # ... and b comes first
        if keep.all():
            continue
        if not keep.any():
            return False
        doms[r] = [k for k, ok in zip(doms[r], keep, strict=True) if ok]
        for p in nbrs[r]:
            cons[p] = cons[p][keep] if p[0] == r else cons[p][:, keep]
            dirty.add(p[1] if p[0] == r else p[0])
    return True


def _reduced(game: Game, allowed: list[np.ndarray], q: list[list[int]]):
    """Domains (strategy indices, by increasing loss then index) and the constraint tables
    between them after ``_reduce`` (all-compatible pairs dropped), or None if infeasible."""
    doms = [sorted(np.flatnonzero(a).tolist(), key=lambda k, qi=qi: (qi[k], k))
            for a, qi in zip(allowed, q, strict=True)]
    if not all(doms):
        return None
    cons = {p: c[np.ix_(doms[p[0]], doms[p[1]])] for p, c in game.compatible.items()}
    if not _reduce(doms, cons):
        return None
    return doms, {p: c for p, c in cons.items() if not c.all()}


# Search results: the choice is the exact optimum; or the budget stopped the search after
# the optimal value was proven (choice optimal-valued, tie-break unfinished); or before
# (choice: the best found so far, or None).
_EXACT, _VALUE, _INCUMBENT = "exact", "value", "incumbent"


def _bucket_search(doms: list[list[int]], cons: dict, qz: _Quantised, bound: int | None):
    """Sum mode when bucket elimination is exact (every bucket table within BUCKET_LIMIT),
    else None. Depth-first search along the reverse elimination order; the bound at depth x
    is the exact best completion value of the levels >= x, so the search walks straight to
    an optimal leaf. Phase 1 finds the optimal sum (ties pruned); if its descent met a tie
    (two children with the same bound), phase 2 visits only the optimal-valued leaves (ties
    kept) and keeps the smallest ``code``, pruning partial choices whose digits already
    lose to it."""
    n = len(doms)
    elim, widest = _elimination_order(n, set(cons), [len(d) for d in doms])
    if widest > BUCKET_LIMIT:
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
        tot = sum(t.reshape([size[v] if v in s else 1 for v in scope]) for s, t in bucket[x])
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
        if nodes > NODE_LIMIT:
            raise _Budget
        return acc + sum(t[tuple(pos[v] for v in s)] for s, t in terms[x])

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


def _memo_search(doms: list[list[int]], cons: dict, qz: _Quantised, mode: str,
                 bound: int | None):
    """Depth-first branch and bound along a static order with forward checking on bit masks
    and a cache of the sub-problems met: the levels after depth m depend on the past only
    through their remaining domains, so (remaining domains) -> exact best completion, or a
    proven lower bound, is reused across branches. Bound: the best value of each remaining
    domain, consecutive levels taken in pairs (best compatible pair). Values are exact
    integers: ``code`` (sum mode) or (product, ``code``) pairs compared lexicographically
    (product modes), so the optimum is unique and no tie is explored twice. Past the node
    budget it returns the best complete choice met so far."""
    n = len(doms)
    order = _static_order(n, cons)
    at = {r: x for x, r in enumerate(order)}
    ys = [[qz.code(r, k) for k in doms[r]] for r in order]
    fwd: list[list[list[tuple[int, int]]]] = [[[] for _ in doms[r]] for r in order]
    nxt = [[-1] * len(doms[r]) for r in order]  # nxt[x][a]: mask of level x + 1 allowed
    for (i, j), c in cons.items():
        if at[i] > at[j]:
            i, j, c = j, i, c.T
        for a, mk in enumerate(_masks(c)):
            fwd[at[i]][a].append((at[j] - at[i] - 1, mk))
            if at[j] == at[i] + 1:
                nxt[at[i]][a] = mk
    full = tuple((1 << len(doms[r])) - 1 for r in order)
    memo: dict[tuple[int, ...], tuple] = {}
    nodes, pick = 0, [0] * n  # pick: the current path

    def expand() -> None:
        nonlocal nodes
        nodes += 1
        if nodes > NODE_LIMIT:
            raise _Budget

    def children(m: int, a: int, tail: list[int]) -> tuple[int, ...] | None:
        nd = tail.copy()
        for k, mk in fwd[m][a]:
            x = nd[k] & mk
            if not x:
                return None
            nd[k] = x
        return tuple(nd)

    def low(d: int) -> int:  # the lowest set bit: the best value of a domain
        return (d & -d).bit_length() - 1

    def rest_bound(m: int, dom: tuple[int, ...]) -> tuple:
        """(best value of level m, bound on the levels after it): their best values, levels
        1-2, 3-4, ... taken in pairs (best pair of values compatible with each other)."""
        mins = [ys[m + k][(d & -d).bit_length() - 1] for k, d in enumerate(dom)]
        tot = sum(mins) - mins[0]
        for k in range(1, len(dom) - 1, 2):
            yi, yj, dj, nx, mj = ys[m + k], ys[m + k + 1], dom[k + 1], nxt[m + k], mins[k + 1]
            best, x = math.inf, dom[k]
            while x:
                a = (x & -x).bit_length() - 1
                x &= x - 1
                if yi[a] + mj >= best:
                    break
                z = dj & nx[a]
                if z:
                    v = yi[a] + yj[(z & -z).bit_length() - 1]
                    if v < best:
                        best = v
            tot += best - mins[k] - mj
        return mins[0], tot

    if mode == "sum":
        inc = [math.inf if bound is None else bound, None]  # incumbent (value, path)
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

        def run() -> bool:
            return f(full, inc[0])[1]
    else:
        sign = 1 if mode == "min-prod" else -1
        ps = [[qz.q[r][k] if sign > 0 else qz.hold[r] - qz.q[r][k] for k in doms[r]]
              for r in order]
        inc = [(sign * math.inf, 0), None]
        acc = [(1, 0)] * (n + 1)

        def better(p, y, bp, by) -> bool:
            return sign * p < sign * bp or (p == bp and y < by)

        def f(dom: tuple[int, ...], bp, by) -> tuple:
            """Like the sum mode's, values and budget being (product, code) pairs."""
            m = n - len(dom)
            if len(dom) == 1:
                a = low(dom[0])
                p, y = ps[m][a], ys[m][a]
                if better(acc[m][0] * p, acc[m][1] + y, *inc[0]):
                    inc[:] = (acc[m][0] * p, acc[m][1] + y), [*pick[:m], a]
                return p, y, better(p, y, bp, by)
            hit = memo.get(dom)
            if hit is not None and (hit[2] or not better(hit[0], hit[1], bp, by)):
                return hit
            first = [low(d) for d in dom]
            rp = math.prod(ps[m + k][a] for k, a in enumerate(first) if k)
            ry = sum(ys[m + k][a] for k, a in enumerate(first) if k)
            p0, y0 = ps[m][first[0]] * rp, ys[m][first[0]] + ry
            if not better(p0, y0, bp, by):
                memo[dom] = res = (p0, y0, False, -1)
                return res
            expand()
            best, arg, d, tail = None, -1, dom[0], list(dom[1:])
            while d:
                a = low(d)
                d &= d - 1
                p, y = ps[m][a], ys[m][a]
                cp, cy = best if best is not None and better(*best, bp, by) else (bp, by)
                if not better(p * rp, y + ry, cp, cy):
                    break  # values come in increasing order
                nd = children(m, a, tail)
                if nd is not None:
                    pick[m], acc[m + 1] = a, (acc[m][0] * p, acc[m][1] + y)
                    sub = cp / p if isinstance(cp, float) else Fraction(cp) / p
                    vp, vy, ex = f(nd, sub, cy - y)[:3]
                    if ex and (best is None or better(p * vp, y + vy, *best)):
                        best, arg = (p * vp, y + vy), a
            if best is not None and better(*best, bp, by):
                memo[dom] = res = (*best, True, arg)
            else:
                memo[dom] = res = (bp, by, False, -1)
            return res

        def run() -> bool:
            return f(full, *inc[0])[2]

    def choice(path: list[int]) -> tuple[int, ...]:
        out = [0] * n
        for x, a in enumerate(path):
            out[order[x]] = doms[order[x]][a]
        return tuple(out)

    try:
        if not run():
            return None, nodes, _EXACT
    except _Budget:
        return (None if inc[1] is None else choice(inc[1])), nodes, _INCUMBENT
    path, dom = [], full  # follow the cached best values down
    for m in range(n):
        a = low(dom[0]) if len(dom) == 1 else memo[dom][-1]
        path.append(a)
        if m + 1 < n:
            dom = children(m, a, list(dom[1:]))
    return choice(path), nodes, _EXACT


def _search(game: Game, allowed: list[np.ndarray], qz: _Quantised, mode: str,
            bound: int | None = None) -> tuple[tuple[int, ...] | None, int, str]:
    """The compatible choice with ``allowed[i][c_i]`` of smallest key, or None.

    Keys: ``mode="sum"``: (sum of losses, loss vector, strategy indices), i.e. the sum of
    ``qz.code``; only choices with that sum ``< bound`` count, if given. ``"min-prod"``
    (positive losses): (product of losses, then the same); ``"max-prod"`` (positive gains):
    (largest product of gains, then the same). Returns (choice, search nodes, status), the
    status ``_EXACT``, ``_VALUE`` or ``_INCUMBENT`` (see there) after NODE_LIMIT nodes.
    """
    if game.n == 0:
        return (), 0, _EXACT
    red = _reduced(game, allowed, qz.q)
    if red is None:
        return None, 0, _EXACT
    doms, cons = red
    if mode == "sum":
        out = _bucket_search(doms, cons, qz, bound)
        if out is not None:
            return out
    return _memo_search(doms, cons, qz, mode, bound)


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
    """The fallback for games too large to solve exactly (``MAX_EXACT_ROBOTS``):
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


def solve(game: Game, rule: str = "utilitarian") -> GameSolution:
    """Exact optimum of ``rule`` with the module's tie-breaks (see the module docstring).

    Raises ``InfeasibleGame`` if no compatible joint choice exists (for
    ``nash-bargaining``: no compatible individually rational one). Past ``NODE_LIMIT``
    nodes in one search it returns the best choice known (``greedy`` if none), with
    ``exact=False`` (and ``optimal=True`` if only the tie-break was left). Games of more
    than ``MAX_EXACT_ROBOTS`` robots get ``anytime`` (``exact=False``, ``optimal=False``).
    """
    if game.n > MAX_EXACT_ROBOTS:
        return anytime(game, rule)
    qz = _Quantised(game, rule)
    if game.n and math.prod(u.size for u in game.payoffs) <= ENUMERATE_LIMIT:
        choice = _enumerate(game, qz, rule)
        if choice is None:
            raise InfeasibleGame(f"no feasible joint choice under {rule!r}")
        return qz.solution(choice, 0)
    q, n = qz.q, game.n
    full = [np.ones(len(x), bool) for x in q]
    nodes, status = 0, _EXACT

    def run(allowed, mode, bound=None):
        nonlocal nodes, status
        choice, k, st = _search(game, allowed, qz, mode, bound)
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
