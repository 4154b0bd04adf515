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

from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial import cKDTree

from ..core import game
from ..core.geometry import wrap_angle
from ..core.spatial import component_labels
from ..sim.scenario import D_MIN_R
from .config import AUTO, ConfigError, param
from .config import _is_auto as isauto
from .fahp import PAPER_FAHP, ROUTE_DOC, ROUTES, FahpConfig, FahpPlanner
from .game_round import BATCH_ELEMS, Round, groups, pair_sides, zero_loss
from .retreat import Retreats

#: The planner's budget of the compiled game search (``FahpCgtConfig.dfs_node_limit``).
DFS_NODE_LIMIT = 100_000
#: A game of more robots than JAM_ROBOTS is a jam, searched within JAM_NODE_LIMIT nodes
#: (``FahpCgtConfig.jam_robots``, ``jam_node_limit``).
JAM_ROBOTS, JAM_NODE_LIMIT = 12, 20_000

__all__ = ["FahpCgtPlanner", "FahpCgtConfig"]


#: The paper's readings of the game (docs/paper-profile.md gives the sentence for each).
PAPER_CGT = {**PAPER_FAHP, "rule": "nash-loss", "horizon": 1, "conflict": "end-points",
             "hold": False, "patience": 1.0, "slow_fractions": (), "pass_sides": False,
             "interaction": "sensing", "hold_below_best": False, "wait_turn": 0,
             "safety": "all", "horizon_clip": False, "max_game": 0, "retreat_after": 0}


@dataclass(frozen=True)
class FahpCgtConfig(FahpConfig):
    """FAHP plus the cooperative game (section 4.2): who plays, the strategies, the
    exclusion of colliding pairs, the arbitration rule, and the solver's limits."""

    PROFILES = {"fahpnav": {}, "paper": PAPER_CGT}
    GAME_ONLY = frozenset({"rule", "batch_robots", "batch_elems", "node_limit",
                           "enumerate_limit", "bucket_limit", "max_exact_robots",
                           "dfs_node_limit", "dfs_cache_bits", "jam_robots",
                           "jam_node_limit"})

    safety: str = param(
        "static", "what the safety objective keeps clear of: 'all' the LiDAR sees (the "
        "paper) or 'static' (obstacles, walls, parked robots; moving robots are the game's "
        "business): Sim II over 5 seeds 2.82 / 4.44 / 9.47% (4 / 8 / 12 robots) with 'all', "
        "0.91 / 2.04 / 4.09% with 'static' (horizon 24; docs/crowds.md)", "choice",
        choices=("all", "static"))
    route: str = param("geodesic", ROUTE_DOC + "; geodesic by measurement: a 100-robot "
                       "warehouse 96 -> 100 arrived, path +31 -> +23% (docs/crowds.md)",
                       "choice", choices=ROUTES)
    rule: str = param(
        "utilitarian", "arbitration rule: utilitarian (min sum of losses; default by "
        "measurement, README), nash-bargaining, nash-loss (eq. 21 as printed)", "choice",
        choices=game.RULES)
    d_min: float = param(AUTO, "centre distance two robots' moves must keep (AUTO: 2.1 R)",
                         "float", lo=0.0, unit="scenario units")
    interaction_range: float = param(
        AUTO, "robots this close (centre to centre, chains join) are in one range group "
        "(AUTO: the LiDAR range); at least 2 steps + d_min", "float", lo=0.0,
        unit="scenario units")
    interaction: str = param(
        "range", "who meets whom: 'range' (within interaction_range) or 'sensing' (the "
        "paper: one of the two is within the other's LiDAR fan, 'within the sensing "
        "boundary')", "choice", choices=("range", "sensing"))
    horizon: int = param(
        12, "a joint move is checked as if continued this many cycles at constant "
        "velocity, so robots start to give way in time (only with conflict: swept). With "
        "max_game 12 (docs/crowds.md, 5 seeds): sim2-12 5.19% at 12 vs 4.09% at 24, but a "
        "100-robot random swap 10x cheaper at 12 (314 vs 4,056 us per robot-step) for the "
        "same arrivals", "int", lo=1, unit="cycles")
    horizon_clip: bool = param(
        True, "a move is continued over the horizon only as far as the static world lets "
        "the robot go on (its ray reading), not through a wall: robots on both sides of "
        "a door, or along a shelf, do not conflict through it", "bool")
    max_game: int = param(
        12, "adaptive horizon: the members of a game of more robots than this are checked "
        "again with their horizon halved (down to horizon_min), until every game fits: a "
        "long horizon for a few robots meeting, a short one in a crowd, where 24 cycles of "
        "constant velocity chain 50-142 robots into one gridlocked game (docs/crowds.md); "
        "0: off", "int", lo=0)
    horizon_min: int = param(
        6, "the adaptive horizon stops halving here: robots that all meet at one place (a "
        "circle swap) form one game at any horizon, and below 6 cycles (3 R) the crowds "
        "measured no better (docs/crowds.md)", "int", lo=1, unit="cycles")
    conflict: str = param(
        "swept", "which pairs of moves collide: 'swept' (the disks come closer than d_min "
        "at any instant of the simultaneous motion: ours, SPEC 3) or 'end-points' (eq. 23: "
        "the end points only; robots that swap through each other pass unnoticed)",
        "choice", choices=("swept", "end-points"))
    hold: bool = param(
        True, "offer 'hold position' as a strategy, so that a safe joint choice always "
        "exists (SPEC 3); the paper's strategies are the candidates only", "bool")
    wait_turn: int = param(
        8, "a robot the game has held this many cycles in a row (and every as many more) "
        "turns in place as one with no move does, so that its fan covers the way back: two "
        "robots meeting head-on where neither can swerve (a corridor) otherwise wait for "
        "ever; 0: never", "int", lo=0, unit="cycles")
    retreat_after: int = param(
        40, "a robot that has not come R/4 closer to its goal for this many cycles, in a "
        "narrow place, head-on with a robot just ahead, gives way if its way back is the "
        "shorter (the lower index keeps the way on a tie): it backs out along its own path, "
        "and the robots it holds behind it do too (planners/retreat.py; unicycles too: "
        "their corridors 2 -> 48 of 88 home, benchmarks/unicycle_passages.py); 40 by "
        "measurement "
        "(corridors of 2-14 robots, 65 runs: 335 -> 365 of 371 home; on the first 44, 24 "
        "cycles brought 243 of 250 and 40 cycles 249, docs/crowds.md); 0: never", "int",
        lo=0, unit="cycles")
    retreat_cycles: int = param(
        60, "a robot gives way for this many cycles (driving back, then waiting there), "
        "then steers at its goal again", "int", lo=1, unit="cycles")
    retreat_width: float = param(
        4.5, "a narrow place: the narrowest of 8 chords through it below this, too little "
        "for two robots to pass (2 R each, d_min 2.1 R between centres), for 4 R along the "
        "robot's way (a door is none); elsewhere nobody gives way", "float", lo=0.0,
        unit="R")
    retreat_extra: float = param(
        4.0, "a robot giving way backs out along its own path to the first wide place "
        "behind it, and this much path beyond (room for the others to come out)", "float",
        lo=0.0, unit="R")
    hold_below_best: bool = param(
        True, "holding is worth at most the robot's best move, so a robot in no conflict "
        "moves as FAHP alone does (else its patience-scored hold could beat its sideways "
        "moves in front of a shelf: a hold-move-hold limit cycle, docs/crowds.md)", "bool")
    patience: float = param(
        0.9, "holding is worth its honest score x patience ** (cycles held in a row): "
        "scored honestly, 'everybody holds' wins every symmetric jam for ever (the exact "
        "4- and 8-robot swaps froze); measured 2/4/8/12 robots: 0.9 -> "
        "1.26/3.57/7.07/15.3%, 0.7 -> 1.85/3.96/8.51/20.2% (horizon 12, before slower "
        "steps and pass sides)", "float", lo=0.0, hi=1.0)
    slow_fractions: tuple = param(
        (0.75, 0.5, 0.25), "fractions of the goal-ward step offered as extra strategies, "
        "payoff interpolated between hold and the full step, so that giving way can cost "
        "time instead of path: without them sim2-8 4.56 / 5.9%, sim2-12 13.7 / 13.4% "
        "(exact / 10 seeds, horizon 12); with them 3.82 / 4.68%, 6.26 / 9.33%",
        "fractions")
    pass_sides: bool = param(
        True, "each approaching pair keeps the side its motion already passes on, or "
        "passes on the right on a collision course (without: sim2-12 16.7% over 20 seeds, "
        "9.33% with)", "bool")
    batch_robots: int = param(
        3, "games of up to this many robots are solved together, one batch per size and "
        "cycle (utilitarian; results do not depend on it)", "int", lo=1)
    batch_elems: int = param(
        BATCH_ELEMS, "joint choices per block of batched games (bounds memory to ~100 MB; "
        "results do not depend on it, tested)", "int", lo=1)
    node_limit: int = param(game.LIMITS.node_limit, "search-node budget of one exact "
                            "search (past it: best found, counted inexact)", "int", lo=1)
    enumerate_limit: int = param(game.LIMITS.enumerate_limit, "games with at most this "
                                 "many joint choices are enumerated", "int", lo=0)
    bucket_limit: int = param(game.LIMITS.bucket_limit, "largest bucket-elimination "
                              "table", "int", lo=0)
    max_exact_robots: int = param(game.LIMITS.max_exact_robots, "larger games go to the "
                                  "anytime method (counted)", "int", lo=1)
    dfs_node_limit: int = param(
        DFS_NODE_LIMIT, "search-node budget of the compiled exact search (utilitarian; "
        "past it: its best choice, counted inexact; 0: off, the Python searches instead): "
        "1e5, not the solver's 1e6, bounds the jams of a big crowd (5,000-robot random swap: "
        "the search 43 -> 15 us per robot-step, 99.82% arrived, no collision; 15 of 18 runs "
        "of 100-1,000 robots identical, the other 3 as good: docs/benchmarks.md); games of "
        "more than jam_robots get jam_node_limit instead", "int", lo=0)
    jam_robots: int = param(
        JAM_ROBOTS, "a game of more robots than this is a jam: its compiled search gets "
        "jam_node_limit nodes, not dfs_node_limit (that only if it met no choice at all; "
        "utilitarian; the other rules' searches "
        "go on in Python past the compiled budget). 12: every game of the paper's scenes "
        "(at most 12 robots, sim2-12's all in one) keeps the full budget, which its "
        "nash-loss searches need (seed 0: 2 games inexact at 2e4, its path +0.2 points); "
        "the 24-47-robot jams of a big crowd are bounded", "int", lo=0)
    jam_node_limit: int = param(
        JAM_NODE_LIMIT, "search-node budget of a jam's compiled search (past it: its best "
        "choice, counted inexact; none met: dfs_node_limit, then the Python searches): 2e4 "
        "by measurement (5,000-robot random swap, seed 0, "
        "against 1e5: the search 20.2 -> 13.0 us per robot-step, 4,991 -> 4,997 arrived, no "
        "collision, path +4.73 -> +4.76%; greedy games above 24 robots instead: 4,952; at "
        "1,000 robots 999 -> 1,000 arrived; docs/benchmarks.md, 'Bounded games'; with the "
        "second budget for a jam that met no choice since, 4,990 arrived, 95 inexact: 'Games "
        "found by their members')", "int",
        lo=1)
    dfs_cache_bits: int = param(
        game.LIMITS.dfs_cache_bits, "the compiled search caches 2 ** this many "
        "sub-problems (12 / 14 / 16: 7.1 / 6.3 / 7.6 s for those games)", "int", lo=1, hi=20)

    def limits(self) -> game.Limits:
        return game.Limits(self.node_limit, self.enumerate_limit, self.bucket_limit,
                           self.max_exact_robots, self.dfs_node_limit, self.dfs_cache_bits)

    def jam(self) -> tuple[int, game.Limits] | None:
        """(jam_robots, the solver's limits for a jam: ``limits()`` with the jam's budget);
        None for a rule other than utilitarian, whose searches past the compiled budget go
        on in Python (nash-loss's bounded searches), so a smaller budget would cost more."""
        if self.rule != "utilitarian":
            return None
        # a jam whose small budget met no choice at all gets the full one before the
        # Python searches (``Limits.dfs_retry_limit``)
        return self.jam_robots, replace(self.limits(), dfs_node_limit=self.jam_node_limit,
                                        dfs_retry_limit=self.dfs_node_limit)

    def resolve(self, scenario) -> FahpCgtConfig:
        rmax = float(scenario.radii().max())
        d_min = D_MIN_R * rmax if isauto(self.d_min) else self.d_min
        if d_min < 2 * rmax:
            raise ConfigError(f"planner.d_min {d_min:g} is below two robot radii "
                              f"{2 * rmax:g}: robots could touch")
        rng = (min(r.lidar.range for r in scenario.robots) if isauto(self.interaction_range)
               else self.interaction_range)
        need = 2 * float(scenario.steps().max()) + d_min
        if rng < need:
            # name what the user gave: the LiDAR range (the default), or the range itself
            what = (f"the LiDAR range {rng:g} (planner.interaction_range's default)"
                    if isauto(self.interaction_range) else
                    f"planner.interaction_range {rng:g}")
            raise ConfigError(
                f"{what} is below 2 x step + d_min = {need:g} (step: max_speed x sim.dt): "
                "robots in different games could collide within one step")
        return self.replace(d_min=d_min, interaction_range=rng)


class FahpCgtPlanner(FahpPlanner):
    name = "fahp-cgt"
    Config: type[FahpCgtConfig] = FahpCgtConfig
    config: FahpCgtConfig

    def __init__(self, config: FahpCgtConfig | None = None):
        super().__init__(config, robots_static=False)

    def reset(self, scenario) -> None:
        super().reset(scenario)
        s = scenario
        self.limits = self.config.limits()
        self.jam = self.config.jam()
        self.held = np.zeros(s.n, dtype=int)
        self.prev = np.zeros((s.n, 2))  # last cycle's displacements: the current motion
        self.game_log: list[tuple[int, list[int]]] = []  # (cycle, robots of one game)
        cfg = self.config
        # unicycles give way too since the game tests their chord of this cycle
        # (``Motion.predict``): before, backing out (turning round in the passage) let 3
        # pairs overlap in one of 8 corridor runs, and they were left out (docs/crowds.md)
        self.retreats = Retreats(self.goals, self.radii, cfg.retreat_after,
                                 cfg.retreat_cycles, cfg.retreat_width, cfg.retreat_extra)

        self.stats = {"games": 0, "largest_game": 0, "infeasible_games": 0, "inexact_games": 0,
                      "inexact_solves": 0, "anytime_games": 0, "game_robot_steps": 0,
                      "horizon_cuts": 0}

    def plan(self, state, rng):
        self._headings = state.headings  # for the sensing fan (interaction: sensing)
        self._state = state  # for the motion model (kinematics: aware)
        return super().plan(state, rng)

    def _targets(self, state, goals) -> np.ndarray:
        """The route layer's aims, but where a robot gives way (``planners.retreat``)."""
        aims = super()._targets(state, goals)
        if not self.retreats.on:
            return aims
        out = self.retreats.aims(self.s.world, state.est, state.active, self.held, aims)
        self.stats["retreats"] = self.retreats.stats["retreats"]
        return out

    def _turners(self, c, idx, choice) -> np.ndarray:
        w = self.config.wait_turn
        waited = (self.held[idx] >= w) & (self.held[idx] % w == 0) if w else False
        return super()._turners(c, idx, choice) | waited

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
        cfg, n = self.config, len(origin)
        tree = cKDTree(origin)
        h = cfg.horizon if cfg.conflict == "swept" else 1
        reach = cfg.d_min + 2 * h * float(self.reach[idx].max())
        pairs = tree.query_pairs(max(reach, cfg.interaction_range), output_type="ndarray")
        near = tree.query_pairs(cfg.interaction_range, output_type="ndarray")
        if cfg.interaction == "sensing":
            near = near[self._sensed(origin, idx, near)]
        group = component_labels(n, near)
        return pairs[group[pairs[:, 0]] == group[pairs[:, 1]]], group

    def _sensed(self, origin, idx, pairs) -> np.ndarray:
        """(P,) True where one robot of the pair lies within the other's LiDAR fan (the
        paper's 'within the sensing boundary'; the range is checked by the caller)."""
        i, j = pairs[:, 0], pairs[:, 1]
        head = self._headings[idx]
        rel = origin[j] - origin[i]
        bear = np.arctan2(rel[:, 1], rel[:, 0])
        half = self.fov / 2
        sees_j = np.abs(wrap_angle(bear - head[i])) <= half
        sees_i = np.abs(wrap_angle(bear + np.pi - head[j])) <= half
        return sees_j | sees_i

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
        cfg, n = self.config, len(idx)
        pairs, group = self._pairs(c.origin, idx)
        if not len(pairs):
            return
        kk = c.points.shape[1]  # columns: kk candidates, the slower steps, hold (last)
        f = np.asarray(cfg.slow_fractions, float)
        slow_end = c.origin[:, None, :] + f[None, :, None] * (c.points[:, :1] - c.origin[:, None])
        ends = np.concatenate([c.points, slow_end, c.origin[:, None, :]], axis=1)
        step = ends - c.origin[:, None, :]
        # what robots will really do with each command (unicycles: turn rate, braking)
        moves, lasts, first = (self.motion.predict(self._state, idx, step)
                               if cfg.kinematics == "aware" else (step, None, None))
        slow_ok = np.repeat(c.feasible[:, :1], len(f), axis=1)
        # hold: a strategy (ours), or only for a robot with no movable candidate (paper)
        can_hold = np.ones((n, 1), bool) if cfg.hold else ~c.feasible.any(axis=1)[:, None]
        strat = np.concatenate([c.feasible, slow_ok, can_hold], axis=1)
        hold = kk + len(f)
        pay = np.concatenate([c.scores, f * c.scores[:, :1] + (1 - f) * c.hold_score[:, None],
                              np.zeros((n, 1))], axis=1)
        pay[:, hold] = _hold_payoffs(c.feasible, c.hold_score, self.held[idx], cfg.patience)
        if cfg.hold_below_best:  # a robot that can move gains nothing by stopping
            best = np.where(strat[:, :hold], pay[:, :hold], -np.inf).max(axis=1)
            pay[:, hold] = np.where(np.isfinite(best), np.minimum(pay[:, hold], best),
                                    pay[:, hold])
        prev = self.prev[idx]
        vel = self._state.velocities
        if cfg.kinematics == "aware" and vel is not None:  # unicycles: how they move now
            prev = np.where(self.motion.uni[idx, None], vel[idx] * self.s.dt, prev)
        sides = (pair_sides(c.origin, prev, pairs, cfg.d_min) if cfg.pass_sides
                 else np.zeros(len(pairs)))
        hr = np.full(n, float(cfg.horizon))  # each robot's horizon (adaptive: max_game)
        extent = (self._extent(c, idx, moves) if cfg.horizon_clip and cfg.conflict == "swept"
                  else None)
        if lasts is not None and np.isfinite(lasts).any() and cfg.conflict == "swept":
            extent = lasts if extent is None else np.minimum(extent, lasts)  # braking
        ctx = Round(c.origin, moves, strat, self.radii[idx], pairs, sides, pay, cfg.d_min,
                    float(cfg.horizon), cfg.rule, self.limits, cfg.batch_elems, jam=self.jam,
                    endpoints=cfg.conflict == "end-points", extent=extent, first=first)
        solved: dict[tuple, tuple] = {}
        while True:
            cur, label, solved = self._grow(ctx, pairs, group, strat, pay, solved)
            big = [m for m in groups(label)
                   if len(m) > cfg.max_game and hr[m].max() > cfg.horizon_min]
            if not cfg.max_game or not big:
                break
            cut = np.zeros(n, bool)
            for m in big:  # too large a game: its members look less far ahead
                hr[m] = np.maximum(float(cfg.horizon_min), np.floor(hr[m] / 2))
                cut[m] = True
            self.stats["horizon_cuts"] += len(big)
            ctx.set_horizon(np.minimum(hr[pairs[:, 0]], hr[pairs[:, 1]]))
            # a settled game none of whose members changed horizon stays settled
            solved = {key: v for key, v in solved.items() if not cut[list(key)].any()}
        self._apply(k, idx, choice, disp, pairs, step, cur, label, solved, kk, hold)

    def _extent(self, c, idx, step) -> np.ndarray:
        """(n, S) how many cycles each strategy's move can be continued before the robot's
        disk (inflated by the sweep margin) meets the static world, at least 1 (the move
        itself is feasible): the static map along each move's direction, read by one ray
        per strategy."""
        cfg = self.config
        length = np.hypot(step[..., 0], step[..., 1])  # (n, S)
        ang = np.arctan2(step[..., 1], step[..., 0])
        reach = cfg.horizon * float(length.max(initial=0.0)) + float(self.radii.max()) * 2
        free = self.s.world.raycast(c.origin, ang, reach)  # inf: nothing within reach
        r = self.radii[idx][:, None] * (1.0 + cfg.sweep_margin)
        with np.errstate(divide="ignore", invalid="ignore"):
            cycles = np.where(length > 0, (free - r) / length, np.inf)
        return np.maximum(1.0, np.where(np.isfinite(cycles), np.floor(cycles), np.inf))

    def _grow(self, ctx: Round, pairs, group, strat, pay, solved: dict):
        """Games grown from conflicts until no pair conflicts (``_play``'s method): each
        robot's strategy column, the game each robot is in (-1: none), and the settled
        games by members (``solved``: those already settled, reused)."""
        cfg, n = self.config, len(strat)
        cur = zero_loss(np.where(strat, pay, -np.inf), group)
        label = np.full(n, -1)  # the game each robot is in
        a, b = pairs[:, 0], pairs[:, 1]
        # robots whose strategy changed since their pairs were last tested: a pair outside
        # every game that did not clash then cannot clash now unless one of its robots
        # changed (a pair that clashed joined a game, and a game's pairs stay inside as it
        # grows), so only those pairs are tested again, not every pair each round (the
        # pairs' horizons, ``ctx.h``, change only between calls of ``_grow``)
        changed = np.ones(n, bool)
        while True:
            inside = (label[a] >= 0) & (label[a] == label[b])
            ps = np.flatnonzero(~inside & (changed[a] | changed[b]))
            clash = ctx.clash(ps, cur)
            if not clash.any():
                break
            edges = np.vstack([pairs[ps[clash]], pairs[inside]])
            lab = component_labels(n, edges)
            in_game = np.zeros(n, bool)
            in_game[edges.ravel()] = True
            label = np.where(in_game, lab, -1)
            games = groups(label)
            fresh = [m for m in games if tuple(m.tolist()) not in solved]
            if cfg.rule == "utilitarian":  # small games of one size: all at once
                for size in range(2, min(cfg.batch_robots, self.limits.max_exact_robots) + 1):
                    solved.update(ctx.settle_batch([m for m in fresh if len(m) == size]))
            for members in fresh:
                key = tuple(members.tolist())
                if key not in solved:
                    solved[key] = ctx.settle(members)
                # every solve not exact (a budget stop, the anytime method), also of a
                # game that then grew: its choice decided who joined (``inexact_games``
                # counts the final games only)
                self.stats["inexact_solves"] += not solved[key][1]
            before = cur.copy()
            for members in games:
                key = tuple(members.tolist())
                cur[members] = solved[key][0]
            changed = cur != before
        return cur, label, solved

    def _apply(self, k, idx, choice, disp, pairs, step, cur, label, solved, kk, hold):
        """Write the settled strategies into ``choice`` and ``disp``; count the games."""
        n = len(cur)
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


def _hold_payoffs(feasible, hold_score, held, patience):
    """Each robot's payoff for holding in a game: its hold score x patience ** (cycles
    already held); the plain hold score for a robot with no feasible move. (A fixed hold
    worth half the worst safe move was measured worse: 1.85/4.10/15.4/25.9% on Sim II.)"""
    out = hold_score * patience ** held.astype(float)
    return np.where(feasible.any(axis=1), out, hold_score)
