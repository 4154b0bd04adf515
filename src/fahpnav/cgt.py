"""FAHP-CGT: the FAHP step policy plus the cooperative game of section 4.2.

Each cycle, active robots within ``interaction_range`` of each other whose candidate motions
can conflict settle a joint move: strategies are each robot's feasible FAHP candidates plus
"hold"; payoffs are the FAHP scores (eq. 24); a pair of moves is excluded when the two disks
would come closer than ``d_min`` at any instant of the simultaneous straight-line motion --
continued for ``horizon`` cycles at constant velocity, so that robots start to give way
before it is too late (eq. 23 checks only the end points of one step). The chosen rule
(``fahpnav.game.RULES``) picks the joint move exactly. A robot alone uses FAHP only. Arrived
robots are parked and block as static disks.

Who plays with whom. The paper forms one game of all robots within interaction range
(connected components, so a chain A-B-C is one game). We compute the same optimum without
building that game: games grow from actual conflicts (``FahpCgtPlanner._play``): everybody
starts at its own best strategy, robots whose choices conflict play a game, and a game whose
settled moves conflict with an outsider takes it in, until nothing conflicts. For the
utilitarian rule (the default) the group's optimum separates over such independent parts,
tie-breaks included, so the choice is the same as one game over the group (tested cycle by
cycle on sim2-8, sim2-12 and sim3-3, exact and noisy) and a 1,000-robot crowd costs only the
games that exist (``docs/benchmarks.md``). For the Nash rules each game has its own
product: over a whole group, any robot left untouched by the conflict has zero loss and
zeroes nash-loss's product for everybody, so only the per-game reading lets those rules
decide anything. A game larger than ``game.MAX_EXACT_ROBOTS`` is settled by the anytime
``game.parallel_greedy`` and counted.

Safety between games: robots of different games either are more than
``interaction_range`` apart, and in one cycle each moves at most one step, so
``interaction_range >= 2 step + d_min`` (checked at start-up) keeps them ``d_min`` apart;
or they are within range and the growth loop has checked that their chosen moves do not
conflict over the horizon, which contains the one step actually taken.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from . import game
from .planners import FahpPlanner

__all__ = ["FahpCgtPlanner"]


#: Patience, the generic jam-breaker: in a game, holding is scored honestly as a candidate,
#: times PATIENCE ** (cycles the robot has already held in a row). Scored honestly and no
#: more, holding beats every sideways move on distance, so in a symmetric jam "everybody
#: holds" is the optimum of every rule for ever (measured: the exact 4- and 8-robot swaps
#: froze); a robot that has waited grows impatient and moves. Measured on the Sim II swaps
#: (exact + 2 noise seeds, horizon 12, range 10 R, before the slower steps and pass sides
#: existed; with them, 0.7 to 0.97 measured the same), mean increase 2/4/8/12 robots:
#: PATIENCE 0.9 -> 1.26/3.57/7.07/15.3%; 0.7 -> 1.85/3.96/8.51/20.2%; a fixed hold worth
#: half the worst safe move (HOLD_DISCOUNT, PATIENCE = None) -> 1.85/4.10/15.4/25.9%.
PATIENCE: float | None = 0.9
#: Used only when PATIENCE is None: hold is worth this fraction of the worst safe move.
HOLD_DISCOUNT = 0.5
#: Games of up to this many robots are solved together, one batch per size and cycle
#: (``game.solve_batch``: 18 ** 3 joint choices per game with 13 rays; its temporaries are
#: (games x 18 ** 3) arrays, tens of MB for hundreds of games).
BATCH_ROBOTS = 3
#: Joint choices per block of batched games (bounds the temporaries to ~100 MB).
BATCH_ELEMS = 1 << 21
#: Fractions of the goal-ward step offered as extra strategies in a game (when the goal-ward
#: move is feasible: they lie on its swept segment). Payoff: the FAHP score interpolated
#: between hold and the goal-ward move (exact for the distance objective, which is linear in
#: progress). Measured (utilitarian, horizon 24, pass sides on; exact run / mean over 20
#: noise seeds): sim2-8 3.82 / 4.68%, sim2-12 6.26 / 9.33%; without them, at horizon 12,
#: sim2-8 4.56 / 5.9% and sim2-12 13.7 / 13.4% (10 seeds) -- a robot that can only swerve
#: or stop pays for every yield in path.
SLOW_FRACTIONS = (0.75, 0.5, 0.25)
#: Pairs per block of the batched conflict test (bounds its temporaries to ~100 MB).
PAIR_BLOCK = 4096


def _hold_payoffs(scores, feasible, hold_score, held):
    """Each robot's payoff for holding in a game: its hold score x PATIENCE ** (cycles
    already held), or HOLD_DISCOUNT x its worst feasible move if PATIENCE is None; the
    plain hold score for a robot with no feasible move."""
    if PATIENCE is not None:
        out = hold_score * PATIENCE ** held.astype(float)
    else:
        out = HOLD_DISCOUNT * np.where(feasible, scores, np.inf).min(axis=1)
    return np.where(feasible.any(axis=1), out, hold_score)


def _conflicts(origin, disp, strat, radii, pairs, d_min):
    """(P, S, S) bool: strategies a, b of pair p = (i, j) conflict when the two move by
    ``disp`` (S strategies each, ``strat`` marks the real ones) simultaneously.

    A pair whose estimated centres are already closer than ``d_min`` (localisation noise can
    do that) is held to "get no closer than now, and never closer than R_i + R_j":
    otherwise even holding conflicts and the game has no solution.
    """
    out = []
    for lo in range(0, len(pairs), PAIR_BLOCK):
        i, j = pairs[lo:lo + PAIR_BLOCK, 0], pairs[lo:lo + PAIR_BLOCK, 1]
        r0, d = _pair_offsets(origin, radii, i, j, d_min)
        conf = game.pair_conflicts(r0, disp[i], disp[j], d)
        out.append(conf & strat[i][:, :, None] & strat[j][:, None, :])
    s = disp.shape[1]
    return np.concatenate(out) if out else np.zeros((0, s, s), dtype=bool)


def _pair_offsets(origin, radii, i, j, d_min):
    """p_i - p_j and the pair's separation to keep (see ``_conflicts``)."""
    r0 = origin[i] - origin[j]
    now = np.hypot(r0[:, 0], r0[:, 1])
    return r0, np.minimum(d_min, np.maximum(now * (1 - 1e-9), radii[i] + radii[j]))


def _settle(members, pairs, forbid, strat, pay, rule):
    """Columns (strategy per member) of one game, or None if it has no feasible joint
    choice; and whether the choice is exact. ``forbid`` (P, S, S): the strategy pairs its
    pairs may not take together; ``pay`` (n, S) payoffs over all columns. Up to
    ``game.MAX_EXACT_ROBOTS`` members the game is solved exactly (``game.solve``); beyond,
    by the anytime ``parallel_greedy``.
    """
    local = np.full(len(strat), -1)
    local[members] = np.arange(len(members))
    lp = local[pairs]
    if len(members) > game.MAX_EXACT_ROBOTS:
        p = np.where(strat[members], pay[members], -np.inf)
        return game.parallel_greedy(p, lp, forbid), False
    opts = [np.flatnonzero(strat[r]) for r in members]
    comp = {(a, b): ~c[np.ix_(opts[a], opts[b])]
            for (a, b), c in zip(lp.tolist(), forbid, strict=True) if c.any()}
    g = game.Game(tuple(pay[r, o] for r, o in zip(members, opts, strict=True)), comp)
    try:
        sol = game.solve(g, rule)
    except game.InfeasibleGame:
        return None, True
    return np.array([o[k] for o, k in zip(opts, sol.choice, strict=True)]), sol.exact


def _pair_sides(origin, prev, pairs, d_min) -> np.ndarray:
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


def _pass_sides(origin, prev, d_min) -> np.ndarray:
    """``_pair_sides`` of every pair, as an (n, n) matrix."""
    n = len(origin)
    i, j = np.divmod(np.arange(n * n), n)
    return _pair_sides(origin, prev, np.stack([i, j], axis=1), d_min).reshape(n, n)


class FahpCgtPlanner(FahpPlanner):
    name = "fahp-cgt"

    def __init__(self):
        super().__init__(robots_static=False)

    def reset(self, scenario) -> None:
        super().reset(scenario)
        s = scenario
        if s.rule not in game.RULES:
            raise ValueError(f"unknown arbitration rule {s.rule!r}; choose one of "
                             f"{', '.join(game.RULES)}")
        need = 2 * float(self.steps.max()) + s.d_min
        if s.interaction_range < need:
            raise ValueError(
                f"planner.interaction_range {s.interaction_range:g} is below 2 x step + d_min "
                f"= {need:g}: robots in different games could collide within one step")
        self.held = np.zeros(s.n, dtype=int)
        self.prev = np.zeros((s.n, 2))  # last cycle's displacements: the current motion
        self.game_log: list[tuple[int, list[int]]] = []  # (cycle, robots of one game)
        self.stats = {"games": 0, "largest_game": 0, "infeasible_games": 0, "inexact_games": 0,
                      "anytime_games": 0, "game_robot_steps": 0}

    def _decide(self, state, c, idx, choice, disp) -> None:
        """The game on top of the FAHP choices (``FahpPlanner.plan``'s hook)."""
        if len(idx) > 1:
            self._play(state.k, c, idx, choice, disp)
        self.prev = disp.copy()
        self.held[idx] = np.where(choice < 0, self.held[idx] + 1, 0)

    def _pairs(self, origin, idx) -> np.ndarray:
        """Pairs that may play together: both in one group of mutual interaction range
        (connected components, a chain counts), and close enough to meet within the
        horizon; and each robot's range group."""
        s, n = self.s, len(origin)
        tree = cKDTree(origin)
        reach = s.d_min + 2 * s.horizon * float(self.steps[idx].max())
        pairs = tree.query_pairs(max(reach, s.interaction_range), output_type="ndarray")
        near = tree.query_pairs(s.interaction_range, output_type="ndarray")
        graph = coo_matrix((np.ones(len(near)), (near[:, 0], near[:, 1])), shape=(n, n))
        group = connected_components(graph, directed=False)[1]
        return pairs[group[pairs[:, 0]] == group[pairs[:, 1]]], group

    def _play(self, k, c, idx, choice, disp) -> None:
        """Settle the games of this cycle: writes each player's pick into ``choice`` (a
        candidate index, 0 for a slower goal-ward step, -2: hold by the game's decision) and
        its displacement into ``disp``.

        Games grow from the conflicts of what robots would do alone: everybody starts at its
        best strategy (zero loss: its best move, or holding when the patience-scored hold
        is worth more); robots whose choices conflict (over the horizon, with the pass-side
        rule) form a game, solved exactly; where a game's settled moves conflict with a
        robot outside it, that robot (or that other game) joins, and the larger game is
        solved again, until no pair conflicts. Each game's optimum ignores the robots
        outside it, and the combination is compatible with all of them, so it is the
        optimum of one game over the whole group (the sum of losses separates over
        independent parts, and a robot outside every game has zero loss), at the cost of
        only the games that exist: full (strategy x strategy) tables are computed only for
        pairs that need them.
        """
        s, n = self.s, len(idx)
        pairs, group = self._pairs(c.origin, idx)
        if not len(pairs):
            return
        kk = c.points.shape[1]  # columns: kk candidates, the slower steps, hold (last)
        f = np.asarray(SLOW_FRACTIONS, float)
        slow_end = c.origin[:, None, :] + f[None, :, None] * (c.points[:, :1] - c.origin[:, None])
        ends = np.concatenate([c.points, slow_end, c.origin[:, None, :]], axis=1)
        step = ends - c.origin[:, None, :]
        slow_ok = np.repeat(c.feasible[:, :1], len(f), axis=1)
        strat = np.concatenate([c.feasible, slow_ok, np.ones((n, 1), bool)], axis=1)
        hold = kk + len(f)
        pay = np.concatenate([c.scores, f * c.scores[:, :1] + (1 - f) * c.hold_score[:, None],
                              np.zeros((n, 1))], axis=1)
        pay[:, hold] = _hold_payoffs(c.scores, c.feasible, c.hold_score, self.held[idx])
        sides = _pair_sides(c.origin, self.prev[idx], pairs, s.d_min)
        ctx = _Round(c.origin, step, strat, self.radii[idx], pairs, sides, pay, s.d_min,
                     float(s.horizon), s.rule)
        cur = _zero_loss(np.where(strat, pay, -np.inf), group)
        label = np.full(n, -1)  # the game each robot is in
        solved: dict[tuple, tuple] = {}
        a, b = pairs[:, 0], pairs[:, 1]
        while True:
            inside = (label[a] >= 0) & (label[a] == label[b])
            ps = np.flatnonzero(~inside)
            clash = ctx.clash(ps, cur)
            if not clash.any():
                break
            edges = np.vstack([pairs[ps[clash]], pairs[inside]])
            graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
            lab = connected_components(graph, directed=False)[1]
            in_game = np.zeros(n, bool)
            in_game[edges.ravel()] = True
            label = np.where(in_game, lab, -1)
            games = _groups(label)
            fresh = [m for m in games if tuple(m.tolist()) not in solved]
            if s.rule == "utilitarian":  # small games of one size: all at once
                for size in range(2, min(BATCH_ROBOTS, game.MAX_EXACT_ROBOTS) + 1):
                    solved.update(ctx.settle_batch([m for m in fresh if len(m) == size]))
            for members in fresh:
                if tuple(members.tolist()) not in solved:
                    solved[tuple(members.tolist())] = ctx.settle(members)
            for members in games:
                key = tuple(members.tolist())
                cur[members] = solved[key][0]
        grouped = np.zeros(n, bool)
        grouped[pairs.ravel()] = True  # in a range group with others: the game's choice
        g = np.flatnonzero(grouped)
        choice[g] = np.where(cur[g] < kk, cur[g], np.where(cur[g] < hold, 0, -2))
        disp[idx[g]] = step[g, cur[g]]
        for members in _groups(label):
            _, exact, infeasible = solved[tuple(members.tolist())]
            self.stats["games"] += 1
            self.game_log.append((k, [int(r) for r in idx[members]]))
            self.stats["game_robot_steps"] += len(members)
            self.stats["largest_game"] = max(self.stats["largest_game"], len(members))
            self.stats["anytime_games"] += len(members) > game.MAX_EXACT_ROBOTS
            self.stats["inexact_games"] += not exact
            self.stats["infeasible_games"] += infeasible


def _zero_loss(pay, group) -> np.ndarray:
    """Each robot's best strategy as the group's game ranks them: the lowest index whose
    loss quantises to 0 (``game.TIE_TOL`` x the largest |payoff| in the group)."""
    top = pay.max(axis=1)
    scale = np.zeros(group.max() + 1)
    np.maximum.at(scale, group, np.abs(np.where(np.isfinite(pay), pay, 0.0)).max(axis=1))
    tol = game.TIE_TOL * np.where(scale > 0, scale, 1.0)[group]
    zero = np.rint((top[:, None] - pay) / tol[:, None]) == 0
    return np.argmax(zero, axis=1)


def _groups(label) -> list[np.ndarray]:
    """Members (sorted) of each label >= 0, by smallest member."""
    order = np.argsort(label, kind="stable")
    order = order[label[order] >= 0]
    if not len(order):
        return []
    cuts = np.flatnonzero(np.diff(label[order])) + 1
    return sorted(np.split(order, cuts), key=lambda m: int(m[0]))


class _Round:
    """One cycle's candidates, pairs and payoffs; the tables a game needs, computed once per
    pair. The constraints: no conflict over the horizon, and the pass-side rule on pairs
    that can meet within it. Everybody holding always satisfies both (a pair at rest keeps
    its distance, and the side rule binds only approaching pairs), so a game has no
    feasible choice only when localisation noise has put two estimates closer than
    R_i + R_j; its robots then all hold."""

    def __init__(self, origin, step, strat, radii, pairs, sides, pay, d_min, horizon, rule):
        self.origin, self.step, self.strat, self.radii = origin, step, strat, radii
        self.pairs, self.sides, self.pay = pairs, sides, pay
        self.d_min, self.h, self.rule = d_min, horizon, rule
        s = step.shape[1]
        self.table = np.zeros((len(pairs), s, s), bool)  # horizon conflicts, where known
        self.known = np.zeros(len(pairs), bool)
        self.code = pairs[:, 0] * len(strat) + pairs[:, 1]  # a pair's key, and their order
        self.order = np.argsort(self.code)

    def clash(self, ps, cur) -> np.ndarray:
        """Do pairs ``ps``' current strategies ``cur`` break the constraints?"""
        i, j = self.pairs[ps, 0], self.pairs[ps, 1]
        r0, d = _pair_offsets(self.origin, self.radii, i, j, self.d_min)
        di, dj = self.step[i, cur[i]], self.step[j, cur[j]]
        out = game.pair_conflicts(r0, (self.h * di)[:, None], (self.h * dj)[:, None],
                                  d)[:, 0, 0]
        wrong = ~out & ~game.pair_sides_ok(r0, di[:, None], dj[:, None], self.sides[ps])[:, 0, 0]
        if wrong.any():  # the side rule binds only pairs that can meet at all
            k = np.flatnonzero(wrong)
            out[k] = self._tables(ps[k]).any(axis=(1, 2))
        return out

    def _tables(self, ps):
        """Horizon conflict tables of pairs ``ps``, computed once per pair and cycle."""
        new = ps[~self.known[ps]]
        self.table[new] = _conflicts(self.origin, self.h * self.step, self.strat, self.radii,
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
        at = order[np.minimum(np.searchsorted(code[order], want), len(code) - 1)]
        return np.where(code[at] == want, at, -1)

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
        per = max(1, BATCH_ELEMS // pay.shape[2] ** m.shape[1])  # games per block
        cols = np.concatenate([game.solve_batch(pay[lo:lo + per], {
            k: v[lo:lo + per] for k, v in comp.items()}) for lo in range(0, len(m), per)])
        return {tuple(g): (c, True, False)
                for g, c in zip(m.tolist(), cols, strict=True) if c[0] >= 0}

    def settle(self, members):
        """(columns, exact, infeasible) of the game of ``members``; everybody holds if it has
        no feasible joint choice."""
        inn = np.zeros(len(self.strat), bool)
        inn[members] = True
        ps = np.flatnonzero(inn[self.pairs[:, 0]] & inn[self.pairs[:, 1]])
        cols, exact = _settle(members, self.pairs[ps], self.forbidden(ps), self.strat,
                              self.pay, self.rule)
        if cols is not None:
            return cols, exact, False
        return np.full(len(members), self.step.shape[1] - 1), True, True
