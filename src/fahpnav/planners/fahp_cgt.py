"""FAHP-CGT: the FAHP step policy plus the cooperative game of section 4.2.

Each cycle, active robots within ``interaction_range`` of each other whose candidate motions
can conflict settle a joint move: strategies are each robot's feasible FAHP candidates plus
"hold"; payoffs are the FAHP scores (eq. 24); a pair of moves is excluded when the two disks
would come closer than ``d_min`` at any instant of the simultaneous straight-line motion --
continued for ``horizon`` cycles at constant velocity, so that robots start to give way
before it is too late (eq. 23 checks only the end points of one step). The chosen rule
(``fahpnav.core.game.RULES``) picks the joint move exactly. A robot alone uses FAHP only. Arrived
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
decide anything. A game larger than ``Limits.max_exact_robots`` is settled by the anytime
``game.parallel_greedy`` and counted.

Safety between games: robots of different games either are more than
``interaction_range`` apart, and in one cycle each moves at most one step, so
``interaction_range >= 2 step + d_min`` (checked at start-up) keeps them ``d_min`` apart;
or they are within range and the growth loop has checked that their chosen moves do not
conflict over the horizon, which contains the one step actually taken.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..core import game
from .fahp import FahpPlanner
from .game_round import BATCH_ELEMS, Round, groups, pair_sides, zero_loss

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
#: Fractions of the goal-ward step offered as extra strategies in a game (when the goal-ward
#: move is feasible: they lie on its swept segment). Payoff: the FAHP score interpolated
#: between hold and the goal-ward move (exact for the distance objective, which is linear in
#: progress). Measured (utilitarian, horizon 24, pass sides on; exact run / mean over 20
#: noise seeds): sim2-8 3.82 / 4.68%, sim2-12 6.26 / 9.33%; without them, at horizon 12,
#: sim2-8 4.56 / 5.9% and sim2-12 13.7 / 13.4% (10 seeds) -- a robot that can only swerve
#: or stop pays for every yield in path.
SLOW_FRACTIONS = (0.75, 0.5, 0.25)


def _hold_payoffs(scores, feasible, hold_score, held):
    """Each robot's payoff for holding in a game: its hold score x PATIENCE ** (cycles
    already held), or HOLD_DISCOUNT x its worst feasible move if PATIENCE is None; the
    plain hold score for a robot with no feasible move."""
    if PATIENCE is not None:
        out = hold_score * PATIENCE ** held.astype(float)
    else:
        out = HOLD_DISCOUNT * np.where(feasible, scores, np.inf).min(axis=1)
    return np.where(feasible.any(axis=1), out, hold_score)



class FahpCgtPlanner(FahpPlanner):
    name = "fahp-cgt"

    def __init__(self, limits: game.Limits = game.LIMITS, batch_elems: int = BATCH_ELEMS):
        super().__init__(robots_static=False)
        self.limits, self.batch_elems = limits, batch_elems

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

    def _pairs(self, origin, idx) -> tuple[np.ndarray, np.ndarray]:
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
        sides = pair_sides(c.origin, self.prev[idx], pairs, s.d_min)
        ctx = Round(c.origin, step, strat, self.radii[idx], pairs, sides, pay, s.d_min,
                    float(s.horizon), s.rule, self.limits, self.batch_elems)
        cur = zero_loss(np.where(strat, pay, -np.inf), group)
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
            games = groups(label)
            fresh = [m for m in games if tuple(m.tolist()) not in solved]
            if s.rule == "utilitarian":  # small games of one size: all at once
                for size in range(2, min(BATCH_ROBOTS, self.limits.max_exact_robots) + 1):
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
        for members in groups(label):
            _, exact, infeasible = solved[tuple(members.tolist())]
            self.stats["games"] += 1
            self.game_log.append((k, [int(r) for r in idx[members]]))
            self.stats["game_robot_steps"] += len(members)
            self.stats["largest_game"] = max(self.stats["largest_game"], len(members))
            self.stats["anytime_games"] += len(members) > self.limits.max_exact_robots
            self.stats["inexact_games"] += not exact
            self.stats["infeasible_games"] += infeasible
