"""FAHP-CGT: the FAHP step policy plus the cooperative game of section 4.2.

Each cycle, the active robots within ``interaction_range`` of each other (connected
components, so a chain A-B-C is one game) settle a joint move: strategies are each robot's
feasible FAHP candidates plus "hold"; payoffs are the FAHP scores (eq. 24); a pair of moves
is excluded when the two disks would come closer than ``d_min`` at any instant of the
simultaneous straight-line motion -- continued for ``horizon`` cycles at constant velocity,
so that robots start to give way before it is too late (eq. 23 checks only the end points of
one step). The chosen rule (``fahpnav.game.RULES``) picks the joint move exactly. A robot
alone uses FAHP only. Arrived robots are parked and block as static disks.

Two additions of ours to the game, both generic (see ``SLOW_FRACTIONS`` and ``_pass_sides``
for the measurements):

* *slower steps*: besides its candidates and "hold", a robot in a game may take a fraction
  of its goal-ward step, so that giving way can cost time instead of path;
* *pass sides*: an approaching pair keeps the side on which its current motion already
  passes clear; a pair on a collision course passes on the right (both robots keep the
  other on their left). Without it the side of each pass is re-decided every cycle from
  near-tied payoffs, and the smallest perturbation (0.3 px of position noise) sends the
  crowd swinging left and right.

Safety between games: robots of different games are more than ``interaction_range`` apart,
and in one cycle each moves at most one step, so ``interaction_range >= 2 step + d_min``
guarantees that they cannot come closer than ``d_min`` -- checked at start-up.
"""

from __future__ import annotations

import numpy as np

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


def _hold_payoff(move_scores, hold_score, held=0):
    if not len(move_scores):
        return float(hold_score)
    if PATIENCE is not None:
        return float(hold_score) * PATIENCE ** held
    return HOLD_DISCOUNT * float(move_scores.min())


#: Fractions of the goal-ward step offered as extra strategies in a game (when the goal-ward
#: move is feasible: they lie on its swept segment). Payoff: the FAHP score interpolated
#: between hold and the goal-ward move (exact for the distance objective, which is linear in
#: progress). Measured (utilitarian, horizon 24, pass sides on; exact run / mean over 20
#: noise seeds): sim2-8 3.82 / 4.68%, sim2-12 6.26 / 9.33%; without them, at horizon 12,
#: sim2-8 4.56 / 5.9% and sim2-12 13.7 / 13.4% (10 seeds) -- a robot that can only swerve
#: or stop pays for every yield in path.
SLOW_FRACTIONS = (0.75, 0.5, 0.25)


def _d_min(origin, d_min, radii):
    """Per-pair distances: ``d_min``, except that a pair whose estimated centres are already
    closer (localisation noise can do that) is held to "get no closer than now, and never
    closer than R_i + R_j": otherwise even holding conflicts and the game has no solution."""
    now = np.linalg.norm(origin[:, None, :] - origin[None, :, :], axis=-1)
    return np.minimum(d_min, np.maximum(now * (1 - 1e-9), radii[:, None] + radii[None, :]))


def _pass_sides(origin, prev, d_min):
    """(n, n) side of each pair's pass: +1 on the right, -1 on the left (``game.pass_side_ok``).

    The side on which the pair's current relative motion (last cycle's displacements
    ``prev``) already passes: it misses by ``|cross(r0, w)| / |w|``; when that is below
    ``d_min`` (a collision course, or one of them stood still) the side is not yet decided
    and the pair passes on the right, like traffic. Measured on Sim II/III (20 noise seeds,
    utilitarian, horizon 24, slower steps on): sim2-12 9.33%, sim3-1 0.87%, sim3-3 0.94%;
    right-hand passing for every pair instead forces crossing robots in the warehouse into
    the wrong order (sim3-1 1.74%, sim3-3 6.2%, 6 seeds), and deciding by the current motion
    up to 1.5 d_min does too (sim3-3 8.7%); without any pass rule sim2-12 is 16.7%.
    """
    r0 = origin[:, None, :] - origin[None, :, :]
    w = prev[:, None, :] - prev[None, :, :]
    cross = r0[..., 0] * w[..., 1] - r0[..., 1] * w[..., 0]
    clear = np.abs(cross) > d_min * np.linalg.norm(w, axis=-1)
    return np.where(clear, np.sign(cross), 1.0)


def _game(origin, ends, pays, d_min, radii, sides=None):
    """The game with eq. 23's exclusion made continuous (``game.motion_conflicts``), per-pair
    distances from ``_d_min``; with ``sides``, also ``game.pass_side_ok`` on the pairs that
    can conflict."""
    also = None
    if sides is not None:
        def also(i, j):
            return game.pass_side_ok(origin[i], ends[i], origin[j], ends[j], sides[i, j])
    return game.Game.from_motion(origin, ends, pays, _d_min(origin, d_min, radii), also)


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
                      "game_robot_steps": 0, "side_relaxed_games": 0}

    def plan(self, state, rng):
        s = self.s
        disp = np.zeros_like(state.est)
        headings = state.headings.copy()
        idx = np.flatnonzero(state.active)
        if not len(idx):
            return disp, headings
        c = self.candidates(state, rng, idx, np.flatnonzero(~state.active))
        choice = policy.choose_moves(c)
        h = float(s.horizon)
        end = {}  # robot (position in idx) -> end point the game chose for it
        for comp in game.components(c.origin, s.interaction_range):
            if len(comp) < 2:
                continue
            moves = [np.flatnonzero(c.feasible[a]) for a in comp]
            ends, pays = [], []
            for a, m in zip(comp, moves, strict=True):
                pts, u = [c.points[a, m]], [c.scores[a, m]]
                if c.feasible[a, 0]:  # slower goal-ward steps
                    f = np.asarray(SLOW_FRACTIONS, float)
                    pts.append(c.origin[a] + f[:, None] * (c.points[a, 0] - c.origin[a]))
                    u.append(f * c.scores[a, 0] + (1 - f) * c.hold_score[a])
                pts.append(c.origin[a][None])
                u.append([_hold_payoff(c.scores[a, m], c.hold_score[a], self.held[idx[a]])])
                ends.append(np.vstack(pts))
                pays.append(np.concatenate(u))
            origin = c.origin[comp]
            radii = self.radii[idx[comp]]
            ahead = [o + h * (e - o) for o, e in zip(origin, ends, strict=True)]
            sides = _pass_sides(origin, self.prev[idx[comp]], s.d_min)
            self.stats["games"] += 1
            self.game_log.append((state.k, [int(idx[a]) for a in comp]))
            self.stats["game_robot_steps"] += len(comp)
            self.stats["largest_game"] = max(self.stats["largest_game"], len(comp))
            # strictest first: horizon with pass sides, horizon alone, this step alone
            picks = None
            tries = [(ahead, sides), (ahead, None)] + ([(ends, None)] if h > 1 else [])
            for level, (e, sd) in enumerate(tries):
                try:
                    sol = game.solve(_game(origin, e, pays, s.d_min, radii, sd), s.rule)
                except game.InfeasibleGame:
                    continue
                picks = sol.choice
                self.stats["inexact_games"] += not sol.exact
                self.stats["side_relaxed_games"] += level > 0
                break
            if picks is None:  # even holding conflicts (noise): everybody holds
                self.stats["infeasible_games"] += 1
                picks = [len(e) - 1 for e in ends]
            for a, m, p, e in zip(comp, moves, picks, ends, strict=True):
                if p == len(e) - 1:
                    choice[a] = -2  # hold by the game's decision
                else:
                    choice[a] = m[p] if p < len(m) else 0  # 0: a slower goal-ward step
                    end[a] = e[p]
        for a, i in enumerate(idx):
            if choice[a] >= 0:
                disp[i] = end.get(a, c.points[a, choice[a]]) - c.origin[a]
        self.prev = disp.copy()
        self.held[idx] = np.where(choice < 0, self.held[idx] + 1, 0)
        blocked = idx[choice < 0]  # no safe move, or the game said hold: look elsewhere
        headings[blocked] = policy.turn_in_place(state.est[blocked], headings[blocked],
                                                 self.goals[blocked], self.fov)
        return disp, headings
