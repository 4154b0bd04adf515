"""The game's data and its exact keys: rules, solver limits, ``Game``, ``GameSolution``
and ``_Quantised`` (integer losses and the tie-breaking keys every solver shares)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .conflicts import motion_conflicts

RULES = ("utilitarian", "nash-bargaining", "nash-loss")
# Quantum of the loss scale, relative to the largest |payoff| in the game: losses (and so
# gains and every rule's objective) that differ by less than this compare as equal.
TIE_TOL = 1e-12


@dataclass(frozen=True)
class Limits:
    """How much work one ``solve`` may do, and which method serves which game.

    ``node_limit``: search-node budget of one search (nodes: expanded search nodes, 10-20 us
    each in the cached branch and bound, so about 0.3 s at the budget). A safety net: the
    exact runs of the paper's scenarios stay well below it (sim2-12: at most 7 826). Past it
    the search stops and returns its best compatible choice (``greedy`` if it has none), and
    the solution says ``exact=False``; ``optimal`` tells whether the optimal value had been
    proven already (only the tie-break among optimal choices unfinished).

    ``enumerate_limit``: games with at most this many joint choices are solved by
    enumerating them all at once (numpy): faster than any search below it (two robots: 18 x
    18 with the planner's 14 candidates, 3 slower steps and hold).

    ``bucket_limit``: largest bucket table (entries) for which a search uses bucket
    elimination (exact bounds); beyond it the cached branch and bound. 14 strategies: scopes
    of 4 robots fit.

    ``max_exact_robots``: games with more robots skip the exact search and go to
    ``anytime``: the exact key folds every robot's tie-break digits into one integer
    (``_Quantised``), which grows as k ** (2 n) for k strategies, and a dense game that large
    could not be searched within a cycle anyway. Such games only arise in dense crowds: a
    game is a connected set of robots whose chosen motions conflict, not every robot within
    range.

    ``dfs_node_limit``: search-node budget of the compiled search (``dfs``), which serves
    the sum searches (the utilitarian rule's, nash-bargaining's fallback, nash-loss's
    first) in place of the searches above; past it, its best choice so far
    (``exact=False``, ``optimal=False``), or, if it met none, the searches above as they
    would run without it (their own budget). nash-loss's bounded searches take only its
    exact answer (filtered by the bound), else the searches above. 0: off. Its nodes cost
    0.03-0.7 us each (docs/benchmarks.md, "The compiled game search").

    ``dfs_cache_bits``: the compiled search's sub-problem cache holds 2 ** this many
    entries (lossy beyond: an entry may be overwritten, never misread).

    ``dfs_retry_limit``: a compiled search that met no choice at all within
    ``dfs_node_limit`` nodes runs again within this many (if more) before the searches
    above: the planner's jams get a small budget and this, its full one, only when the
    small one found nothing (38 of about 10,000 jams of a 3,000-robot random swap, whose
    Python searches cost 0.3 s each; docs/benchmarks.md, "Games found by their members").
    0: no second run.
    """

    node_limit: int = 20_000
    enumerate_limit: int = 4096
    bucket_limit: int = 40_000
    max_exact_robots: int = 48
    dfs_node_limit: int = 1_000_000
    dfs_cache_bits: int = 14
    dfs_retry_limit: int = 0

    def __post_init__(self) -> None:
        for name in ("node_limit", "enumerate_limit", "bucket_limit", "max_exact_robots",
                     "dfs_node_limit", "dfs_cache_bits", "dfs_retry_limit"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f"solver limit {name} must be an integer >= 0, got {v!r}")
        if not 1 <= self.dfs_cache_bits <= 20:  # 2 ** 20 keys: 8 MB per robot, for each game
            raise ValueError(f"solver limit dfs_cache_bits must be in 1..20, got "
                             f"{self.dfs_cache_bits!r}")


#: The default limits (``solve``'s default).
LIMITS = Limits()


class _Budget(Exception):
    pass


class InfeasibleGame(ValueError):
    """No joint choice (for ``nash-bargaining``: no individually rational one) is compatible."""


# Search results: the choice is the exact optimum; or the budget stopped the search after
# the optimal value was proven (choice optimal-valued, tie-break unfinished); or before
# (choice: the best found so far, or None).
_EXACT, _VALUE, _INCUMBENT = "exact", "value", "incumbent"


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

