"""One cycle of FAHP-CGT's games (``FahpCgtPlanner._play``): the candidates, pairs and
payoffs of the cycle, the conflict tables a game needs (computed once per pair), the
pass-side rule, and settling a game exactly (``fahpnav.core.game``) or by the anytime
method."""

from __future__ import annotations

import itertools

import numpy as np

from ..core import game

__all__ = ["Round", "pair_sides", "pass_sides", "zero_loss", "groups", "BATCH_ELEMS",
           "PAIR_BLOCK"]

#: Joint choices per block of batched games (bounds the temporaries to ~100 MB).
BATCH_ELEMS = 1 << 21
#: Pairs per block of the batched conflict test (bounds its temporaries to ~100 MB).
PAIR_BLOCK = 4096


def _conflicts(origin, disp, strat, radii, pairs, d_min, endpoints=False, scale=None,
               extent=None):
    """(P, S, S) bool: strategies a, b of pair p = (i, j) conflict when the two move by
    ``disp`` (S strategies each, ``strat`` marks the real ones) simultaneously, each
    displacement times the pair's ``scale`` (P,) if given (its horizon) -- but at most
    ``extent`` (n, S) cycles for a strategy that far from the static world -- or, with
    ``endpoints``, when their end points are too close: the paper's eq. 23.

    A pair whose estimated centres are already closer than ``d_min`` (localisation noise can
    do that) is held to "get no closer than now, and never closer than R_i + R_j":
    otherwise even holding conflicts and the game has no solution.
    """
    out = []
    for lo in range(0, len(pairs), PAIR_BLOCK):
        i, j = pairs[lo:lo + PAIR_BLOCK, 0], pairs[lo:lo + PAIR_BLOCK, 1]
        r0, d = _pair_offsets(origin, radii, i, j, d_min)
        test = game.endpoint_conflicts if endpoints else game.pair_conflicts
        if scale is None:
            conf = test(r0, disp[i], disp[j], d)
        elif extent is None:
            h = scale[lo:lo + PAIR_BLOCK, None, None]
            conf = test(r0, h * disp[i], h * disp[j], d)
        else:
            h = scale[lo:lo + PAIR_BLOCK, None]
            conf = game.clipped_conflicts(r0, disp[i], disp[j], np.minimum(h, extent[i]),
                                          np.minimum(h, extent[j]), d)
        out.append(conf & strat[i][:, :, None] & strat[j][:, None, :])
    s = disp.shape[1]
    return np.concatenate(out) if out else np.zeros((0, s, s), dtype=bool)


def _pair_offsets(origin, radii, i, j, d_min):
    """p_i - p_j and the pair's separation to keep (see ``_conflicts``)."""
    r0 = origin[i] - origin[j]
    now = np.hypot(r0[:, 0], r0[:, 1])
    return r0, np.minimum(d_min, np.maximum(now * (1 - 1e-9), radii[i] + radii[j]))


def _settle(members, pairs, forbid, strat, pay, rule, limits):
    """Columns (strategy per member) of one game, or None if it has no feasible joint
    choice; and whether the choice is exact. ``forbid`` (P, S, S): the strategy pairs its
    pairs may not take together; ``pay`` (n, S) payoffs over all columns. Up to
    ``limits.max_exact_robots`` members the game is solved exactly (``game.solve``); beyond,
    by the anytime ``parallel_greedy``.
    """
    local = np.full(len(strat), -1)
    local[members] = np.arange(len(members))
    lp = local[pairs]
    if len(members) > limits.max_exact_robots:
        p = np.where(strat[members], pay[members], -np.inf)
        return game.parallel_greedy(p, lp, forbid), False
    opts = [np.flatnonzero(strat[r]) for r in members]
    comp = {(a, b): ~c.take(opts[a], 0).take(opts[b], 1)
            for (a, b), c in zip(lp.tolist(), forbid, strict=True) if c.any()}
    g = game.Game(tuple(pay[r, o] for r, o in zip(members, opts, strict=True)), comp)
    try:
        sol = game.solve(g, rule, limits)
    except game.InfeasibleGame:
        return None, True
    return np.array([o[k] for o, k in zip(opts, sol.choice, strict=True)]), sol.exact


def pair_sides(origin, prev, pairs, d_min) -> np.ndarray:
    """(P,) side of each pair's pass: +1 on the right, -1 on the left (``game.pass_side_ok``).

    The side on which the pair's current relative motion (last cycle's displacements
    ``prev``) already passes: it misses by ``|cross(r0, w)| / |w|``; when that is below
    ``d_min`` (a collision course, or one of them stood still) the side is not yet decided
    and the pair passes on the right, like traffic. Measured on Sim II/III (20 noise seeds,
    utilitarian, horizon 24, slower steps on): sim2-12 9.33%, sim3-1 0.87%, sim3-3 0.94%;
    right-hand passing for every pair instead forces crossing robots in the warehouse into
    the wrong order (sim3-1 1.74%, sim3-3 6.2%, 6 seeds), and deciding by the current motion
    up to 1.5 d_min does too (sim3-3 8.7%); without any pass rule sim2-12 is 16.7%.
    """
    i, j = pairs[:, 0], pairs[:, 1]
    r0, w = origin[i] - origin[j], prev[i] - prev[j]
    cross = r0[:, 0] * w[:, 1] - r0[:, 1] * w[:, 0]
    clear = np.abs(cross) > d_min * np.hypot(w[:, 0], w[:, 1])
    return np.where(clear, np.sign(cross), 1.0)


def pass_sides(origin, prev, d_min) -> np.ndarray:
    """``pair_sides`` of every pair, as an (n, n) matrix."""
    n = len(origin)
    i, j = np.divmod(np.arange(n * n), n)
    return pair_sides(origin, prev, np.stack([i, j], axis=1), d_min).reshape(n, n)



def zero_loss(pay, group) -> np.ndarray:
    """Each robot's best strategy as the group's game ranks them: the lowest index whose
    loss quantises to 0 (``game.TIE_TOL`` x the largest |payoff| in the group)."""
    top = pay.max(axis=1)
    scale = np.zeros(group.max() + 1)
    np.maximum.at(scale, group, np.abs(np.where(np.isfinite(pay), pay, 0.0)).max(axis=1))
    tol = game.TIE_TOL * np.where(scale > 0, scale, 1.0)[group]
    zero = np.rint((top[:, None] - pay) / tol[:, None]) == 0
    return np.argmax(zero, axis=1)


def groups(label) -> list[np.ndarray]:
    """Members (sorted) of each label >= 0, by smallest member."""
    idx = np.flatnonzero(label >= 0)  # sorted among the robots in games only, not all
    order = idx[np.argsort(label[idx], kind="stable")]
    if not len(order):
        return []
    cuts = np.flatnonzero(np.diff(label[order])) + 1
    bounds = [0, *cuts.tolist(), len(order)]
    # each label's members ascending (a stable sort), so its first is its smallest
    firsts = order[bounds[:-1]]
    return [order[bounds[k]:bounds[k + 1]] for k in np.argsort(firsts).tolist()]


class Round:
    """One cycle's candidates, pairs and payoffs; the tables a game needs, computed once per
    pair. The constraints: no conflict over the horizon, and the pass-side rule on pairs
    that can meet within it. Everybody holding always satisfies both (a pair at rest keeps
    its distance, and the side rule binds only approaching pairs), so a game has no
    feasible choice only when localisation noise has put two estimates closer than
    R_i + R_j; its robots then all hold."""

    def __init__(self, origin, step, strat, radii, pairs, sides, pay, d_min, horizon, rule,
                 limits=game.LIMITS, batch_elems=BATCH_ELEMS, endpoints=False, extent=None,
                 first=None, jam=None):
        self.origin, self.step, self.strat, self.radii = origin, step, strat, radii
        self.pairs, self.sides, self.pay = pairs, sides, pay
        self.d_min, self.rule = d_min, rule
        # each pair's horizon (a number: every pair's); end points: the move itself only
        self.h = np.broadcast_to(np.asarray(1.0 if endpoints else horizon, float),
                                 (len(pairs),))
        self.limits, self.batch_elems, self.endpoints = limits, batch_elems, endpoints
        self.jam = jam  # (robots, limits): a game of more robots is solved within those
        self.extent = extent  # (n, S) cycles each strategy can go on before the world
        # motions (n, S, 2) checked too, each as one straight simultaneous motion over
        # [0, 1] (``Motion.predict``'s ``first``): a unicycle's chord this cycle, exact but
        # for the arc's bulge; and its stopping path, that chord then braking to rest, an
        # approximation in time (the braking takes up to a few cycles, and two robots'
        # differ), not a timed or untimed exact test
        self.first = () if first is None else (first,) if isinstance(first, np.ndarray) \
            else tuple(first)  # one (n, S, 2) array is one motion, not n of them
        s = step.shape[1]
        self.table = np.zeros((len(pairs), s, s), bool)  # horizon conflicts, where known
        self.known = np.zeros(len(pairs), bool)
        self.code = pairs[:, 0] * len(strat) + pairs[:, 1]  # a pair's key, and their order
        self.order = np.argsort(self.code)
        self.sorted_code = self.code[self.order]
        # the pairs whose lower robot is i: self.order[by_first[i]:by_first[i + 1]]
        self.by_first = np.searchsorted(self.sorted_code,
                                        np.arange(len(strat) + 1) * len(strat))
        self._mark = np.zeros(len(strat), bool)  # ``within``'s scratch, all False

    def set_horizon(self, horizon) -> None:
        """New horizons per pair (P,): the tables of the pairs whose horizon changed are
        computed again when next needed."""
        h = np.asarray(horizon, float)
        self.known &= h == self.h
        self.h = h

    def clash(self, ps, cur) -> np.ndarray:
        """Do pairs ``ps``' current strategies ``cur`` break the constraints?"""
        i, j = self.pairs[ps, 0], self.pairs[ps, 1]
        r0, d = _pair_offsets(self.origin, self.radii, i, j, self.d_min)
        di, dj = self.step[i, cur[i]], self.step[j, cur[j]]
        test = game.endpoint_conflicts if self.endpoints else game.pair_conflicts
        if self.extent is None:
            h = self.h[ps][:, None]
            out = test(r0, (h * di)[:, None], (h * dj)[:, None], d)[:, 0, 0]
        else:  # end points are never clipped (extent is None with them)
            hi = np.minimum(self.h[ps], self.extent[i, cur[i]])[:, None]
            hj = np.minimum(self.h[ps], self.extent[j, cur[j]])[:, None]
            out = game.clipped_conflicts(r0, di[:, None], dj[:, None], hi, hj, d)[:, 0, 0]
        for f in self.first:
            out |= game.pair_conflicts(r0, f[i, cur[i]][:, None], f[j, cur[j]][:, None],
                                       d)[:, 0, 0]
        wrong = ~out & ~game.pair_sides_ok(r0, di[:, None], dj[:, None], self.sides[ps])[:, 0, 0]
        if wrong.any():  # the side rule binds only pairs that can meet at all
            k = np.flatnonzero(wrong)
            out[k] = self._tables(ps[k]).any(axis=(1, 2))
        return out

    def _tables(self, ps):
        """Horizon conflict tables of pairs ``ps``, computed once per pair and cycle."""
        new = ps[~self.known[ps]]
        self.table[new] = _conflicts(self.origin, self.step, self.strat, self.radii,
                                     self.pairs[new], self.d_min, self.endpoints, self.h[new],
                                     self.extent)
        for f in self.first:
            self.table[new] |= _conflicts(self.origin, f, self.strat, self.radii,
                                          self.pairs[new], self.d_min)
        self.known[new] = True
        return self.table[ps]

    def forbidden(self, ps) -> np.ndarray:
        """(P, S, S) strategy pairs that pairs ``ps`` may not take together."""
        bad = self._tables(ps)
        i, j = self.pairs[ps, 0], self.pairs[ps, 1]
        r0 = self.origin[i] - self.origin[j]
        wrong = ~game.pair_sides_ok(r0, self.step[i], self.step[j], self.sides[ps])
        return bad | (wrong & bad.any(axis=(1, 2))[:, None, None])

    def _pair_index(self, i, j):
        """Indices into ``pairs`` of robot pairs (i, j), i < j; -1 where not a pair."""
        code, order = self.code, self.order
        want = i * len(self.strat) + j
        at = order[np.minimum(np.searchsorted(self.sorted_code, want), len(code) - 1)]
        return np.where(code[at] == want, at, -1)

    def within(self, members) -> np.ndarray:
        """Indices into ``pairs`` of the pairs with both robots among ``members``
        (distinct robots, as ``groups`` gives them), ascending. Found through each member's
        own pairs (those where it is the lower robot), not by a pass over every pair of the
        cycle: that pass, once per game, grew with the crowd (2.2% of a 3,000-robot random
        swap's planning; docs/benchmarks.md, "Games found by their members")."""
        m = np.asarray(members, np.intp)
        lo, hi = self.by_first[m].tolist(), self.by_first[m + 1].tolist()
        parts = [self.order[a:b] for a, b in zip(lo, hi, strict=True) if b > a]
        if not parts:
            return np.zeros(0, np.intp)
        cand = np.concatenate(parts)
        mark = self._mark  # members marked for the look-up, unmarked at once
        mark[m] = True
        keep = mark[self.pairs[cand, 1]]
        mark[m] = False
        return np.sort(cand[keep])

    def settle_batch(self, games) -> dict:
        """``settle`` for many games of the same size at once (utilitarian:
        ``game.solve_batch``); those with no feasible choice are left out (``settle`` does
        their fallback)."""
        if not games:
            return {}
        m = np.array([g.tolist() for g in games])  # (G, n)
        comp = {}
        for a, b in itertools.combinations(range(m.shape[1]), 2):
            ps = self._pair_index(m[:, a], m[:, b])
            bad = np.zeros((len(m),) + self.table.shape[1:], bool)
            bad[ps >= 0] = self.forbidden(ps[ps >= 0])  # not a pair: too far to meet
            comp[(a, b)] = ~bad
        pay = np.where(self.strat[m], self.pay[m], -np.inf)  # (G, n, S)
        per = max(1, self.batch_elems // pay.shape[2] ** m.shape[1])  # games per block
        cols = np.concatenate([game.solve_batch(pay[lo:lo + per], {
            k: v[lo:lo + per] for k, v in comp.items()}) for lo in range(0, len(m), per)])
        return {tuple(g): (c, True, False)
                for g, c in zip(m.tolist(), cols, strict=True) if c[0] >= 0}

    def settle(self, members):
        """(columns, exact, infeasible) of the game of ``members``; everybody holds if it has
        no feasible joint choice."""
        ps = self.within(members)
        limits = (self.jam[1] if self.jam is not None and len(members) > self.jam[0]
                  else self.limits)
        cols, exact = _settle(members, self.pairs[ps], self.forbidden(ps), self.strat,
                              self.pay, self.rule, limits)
        if cols is not None:
            return cols, exact, False
        return np.full(len(members), self.step.shape[1] - 1), True, True
