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
(connected components, so a chain A-B-C is one game). We split such a group further, into
the connected components of its *conflict graph* (an edge joins two robots within range
when some pair of their strategies conflicts): robots whose motions cannot interfere have
nothing to settle. For the utilitarian rule this is exactly the same optimum, tie-breaks
included (the sum and the loss vector separate over independent parts); for the Nash rules
each part gets its own product, so a robot with nothing to gain in one corner of a crowd no
longer zeroes the product of robots elsewhere. It is what keeps a 1,000-robot crowd from
becoming one 1,000-robot game (``docs/benchmarks.md``).

Safety between games: robots of different games either are more than
``interaction_range`` apart, and in one cycle each moves at most one step, so
``interaction_range >= 2 step + d_min`` (checked at start-up) keeps them ``d_min`` apart;
or they are within range but no pair of their strategies conflicts over the horizon, which
contains the one step actually taken.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from . import game, policy
from .planners import FahpPlanner

__all__ = ["FahpCgtPlanner"]


#: Patience, the generic jam-breaker: in a game, holding is scored honestly as a candidate,
#: times PATIENCE ** (cycles the robot has already held in a row). Scored honestly and no
#: more, holding beats every sideways move on distance, so in a symmetric jam "everybody
#: holds" is the optimum of every rule for ever (measured: the exact 4- and 8-robot swaps
#: froze); a robot that has waited grows impatient and moves. Measured on the Sim II swaps
#: (exact + 2 noise seeds, horizon 12, range 10 R), mean increase 2/4/8/12 robots:
#: PATIENCE 0.9 -> 1.26/3.57/7.07/15.3%; 0.7 -> 1.85/3.96/8.51/20.2%; a fixed hold worth
#: half the worst safe move (HOLD_DISCOUNT, PATIENCE = None) -> 1.85/4.10/15.4/25.9%.
PATIENCE: float | None = 0.9
#: Used only when PATIENCE is None: hold is worth this fraction of the worst safe move.
HOLD_DISCOUNT = 0.5
#: Pairs per block of the batched conflict test (bounds its temporaries to ~100 MB).
PAIR_BLOCK = 4096


def _hold_payoff(move_scores, hold_score, held=0):
    if not len(move_scores):
        return float(hold_score)
    if PATIENCE is not None:
        return float(hold_score) * PATIENCE ** held
    return HOLD_DISCOUNT * float(move_scores.min())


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
        r0 = origin[i] - origin[j]
        now = np.hypot(r0[:, 0], r0[:, 1])
        d = np.minimum(d_min, np.maximum(now * (1 - 1e-9), radii[i] + radii[j]))
        conf = game.pair_conflicts(r0, disp[i], disp[j], d)
        out.append(conf & strat[i][:, :, None] & strat[j][:, None, :])
    s = disp.shape[1]
    return np.concatenate(out) if out else np.zeros((0, s, s), dtype=bool)


def _conflict_components(n, pairs, conf):
    """[(members, pair indices)] of the conflict graph's components of >= 2 robots, sorted
    by smallest member (members sorted)."""
    hit = np.flatnonzero(conf.any(axis=(1, 2)))
    if not len(hit):
        return []
    edges = pairs[hit]
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    by_label: dict[int, list[int]] = {}
    for p, lab in zip(hit.tolist(), labels[edges[:, 0]].tolist(), strict=True):
        by_label.setdefault(lab, []).append(p)
    groups = [(np.flatnonzero(labels == lab), np.array(ps)) for lab, ps in by_label.items()]
    return sorted(groups, key=lambda g: int(g[0][0]))


def _settle(members, pairs, conf, strat, pay, rule):
    """Columns (strategy per member; the last column is hold) of one component's game, or
    None if it has no feasible joint choice; and whether the choice is exact.

    ``pay`` (n, S) payoffs over all columns. Up to ``game.MAX_EXACT_ROBOTS`` members the
    game is solved exactly (``game.solve``); beyond, by the anytime ``parallel_greedy``.
    """
    local = np.full(len(strat), -1)
    local[members] = np.arange(len(members))
    lp = local[pairs]
    if len(members) > game.MAX_EXACT_ROBOTS:
        p = np.where(strat[members], pay[members], -np.inf)
        return game.parallel_greedy(p, lp, conf), False
    opts = [np.flatnonzero(strat[r]) for r in members]
    comp = {(a, b): ~c[np.ix_(opts[a], opts[b])]
            for (a, b), c in zip(lp.tolist(), conf, strict=True)}
    try:
        sol = game.solve(game.Game(tuple(pay[r, o] for r, o in zip(members, opts,
                                                                       strict=True)), comp),
                         rule)
    except game.InfeasibleGame:
        return None, True
    return np.array([o[k] for o, k in zip(opts, sol.choice, strict=True)]), sol.exact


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
        self.game_log: list[tuple[int, list[int]]] = []  # (cycle, robots of one game)
        self.stats = {"games": 0, "largest_game": 0, "infeasible_games": 0, "inexact_games": 0,
                      "anytime_games": 0, "game_robot_steps": 0}

    def plan(self, state, rng):
        disp = np.zeros_like(state.est)
        headings = state.headings.copy()
        idx = np.flatnonzero(state.active)
        if not len(idx):
            return disp, headings
        c = self.candidates(state, rng, idx, np.flatnonzero(~state.active))
        choice = policy.choose_moves(c)
        if len(idx) > 1:
            self._play(state.k, c, idx, choice)
        moving = choice >= 0
        disp[idx[moving]] = c.points[moving, choice[moving]] - c.origin[moving]
        self.held[idx] = np.where(choice < 0, self.held[idx] + 1, 0)
        blocked = idx[choice < 0]  # no safe move, or the game said hold: look elsewhere
        headings[blocked] = policy.turn_in_place(state.est[blocked], headings[blocked],
                                                 self.goals[blocked], self.fov)
        return disp, headings

    def _play(self, k, c, idx, choice) -> None:
        """Settle the games of this cycle; writes each player's pick into ``choice``
        (a candidate index, or -2: hold by the game's decision)."""
        s, n = self.s, len(idx)
        tree = cKDTree(c.origin)
        reach = s.d_min + 2 * s.horizon * float(self.steps[idx].max())
        pairs = tree.query_pairs(max(reach, s.interaction_range), output_type="ndarray")
        if len(pairs):  # robots play only within one group of mutual interaction range
            near = tree.query_pairs(s.interaction_range, output_type="ndarray")
            graph = coo_matrix((np.ones(len(near)), (near[:, 0], near[:, 1])), shape=(n, n))
            group = connected_components(graph, directed=False)[1]
            pairs = pairs[group[pairs[:, 0]] == group[pairs[:, 1]]]
        if not len(pairs):
            return
        kk = c.points.shape[1]  # column kk: hold
        disp = np.concatenate([c.points - c.origin[:, None, :], np.zeros((n, 1, 2))], axis=1)
        strat = np.concatenate([c.feasible, np.ones((n, 1), bool)], axis=1)
        radii = self.radii[idx]
        conf = _conflicts(c.origin, s.horizon * disp, strat, radii, pairs, s.d_min)
        games = _conflict_components(n, pairs, conf)
        if not games:
            return
        pay = np.concatenate([c.scores, np.zeros((n, 1))], axis=1)
        for members, ps in games:
            for a in members:
                pay[a, kk] = _hold_payoff(c.scores[a, c.feasible[a]], c.hold_score[a],
                                          self.held[idx[a]])
            self.stats["games"] += 1
            self.game_log.append((k, [int(i) for i in idx[members]]))
            self.stats["game_robot_steps"] += len(members)
            self.stats["largest_game"] = max(self.stats["largest_game"], len(members))
            self.stats["anytime_games"] += len(members) > game.MAX_EXACT_ROBOTS
            cols, exact = _settle(members, pairs[ps], conf[ps], strat, pay, s.rule)
            if cols is None and s.horizon > 1:  # the horizon was too strict: one step
                one = _conflicts(c.origin, disp, strat, radii, pairs[ps], s.d_min)
                cols, exact = _settle(members, pairs[ps], one, strat, pay, s.rule)
            if cols is None:  # even holding conflicts (noise): everybody holds
                self.stats["infeasible_games"] += 1
                cols, exact = np.full(len(members), kk), True
            self.stats["inexact_games"] += not exact
            choice[members] = np.where(cols < kk, cols, -2)
