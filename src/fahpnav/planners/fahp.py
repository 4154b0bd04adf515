"""``fahp``: the FAHP step policy of section 4.1 for every robot, the other robots seen
only as static disks (the feasibility test keeps clear of them). It shows what the game
prevents, and how it jams; ``fahp-cgt`` (``fahpnav.planners.fahp_cgt``) adds the game
through the ``_decide`` hook.

Every tunable is a field of ``FahpConfig``; the ``paper`` profile sets each to the paper's
reading (docs/paper-profile.md), ``fahpnav`` (the default) to ours.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..core import ahp
from ..core.geometry import norms, unit_vectors, wrap_angle
from ..sim.sensing import ray_angles, scan
from .candidates import (
    SWEEP_MARGIN,
    choose_moves,
    evaluate,
    ray_directions,
    swept_clear,
    turn_in_place,
)
from .config import Config, ConfigError, param
from .motion import Motion
from .route import Roadmap, Routes

__all__ = ["FahpPlanner", "FahpConfig"]

#: The paper's readings of the FAHP step (docs/paper-profile.md gives the sentence for each).
PAPER_FAHP = {"method": "chang", "goalward": False, "subgoal": "boundary",
              "feasibility": "ray", "turn_on_hold": False, "route": "straight",
              "kinematics": "ignore"}

#: The route switch, shared by every planner that steers at a goal (FAHP's distance and
#: rotation objectives, ORCA's and navground's preferred velocity): SPEC 6.
ROUTE_DOC = ("'straight': the distance objective (or the preferred velocity) aims at the "
             "goal; 'geodesic': at a waypoint on the shortest path over the static map "
             "(planners/route.py: a visibility roadmap, one search per robot), so a goal behind "
             "a shelf or a pocket is reached round it; 'auto': straight until the robot has "
             "gone route_after cycles without getting closer to its goal, then geodesic for "
             "the rest of its trip; open space is unchanged by either")
ROUTES = ("straight", "geodesic", "auto")
ROUTE_MARGIN_DOC = "routes keep this much more than the robot's radius from obstacles"
ROUTE_AFTER_DOC = ("route: auto switches a robot to its route after this many cycles "
                   "without coming R/4 closer (straight line) to its goal than before; a "
                   "robot driving at its goal comes R/2 closer every cycle")


def baseline_route(route: str = "geodesic") -> Any:
    """The ``route`` field of a baseline (ORCA, navground): the route layer given equally."""
    return param(route, ROUTE_DOC + " (geodesic by measurement for the baselines too: a "
                 "100-robot warehouse, ORCA 65 -> 94 arrived; SPEC 6 gives the route to every "
                 "planner)", "choice", choices=ROUTES)


def baseline_route_margin() -> Any:
    """The ``route_margin`` field of a baseline: 1 R, its measured best."""
    return param(1.0, ROUTE_MARGIN_DOC + ": 1.0 by measurement for ORCA (a 100-robot "
                 "warehouse, 3 seeds: 94 arrived and no collision at 1.0, 91 and 5-10 "
                 "colliding pairs at 0.5; docs/crowds.md)", "float", lo=0.0, unit="R")


def route_after_param() -> Any:
    return param(20, ROUTE_AFTER_DOC, "int", lo=1, unit="cycles")


def route_parked_param() -> Any:
    """The ``route_parked`` field of every planner with a route layer."""
    return param(20, "a robot that has gone this many cycles without getting R/4 closer "
                 "(straight line) to its goal routes round the robots parked at their "
                 "goals (or as stuck) as well as the map, from then on; 0: never. Without "
                 "it a robot whose route runs through a gap a parked robot closes goes "
                 "back and forth for ever (a 100-robot random swap, seed 1: 98 -> 100 "
                 "arrived); every robot from the start costs path (docs/crowds.md)",
                 "int", lo=0, unit="cycles")


def _stall_tick(closest, since, d, quarter) -> None:
    """One cycle of a stall count, in place: ``since`` counts the cycles without getting
    ``quarter`` (R/4) closer than the last mark ``closest``, which moves only then (the
    simulator's stuck rule counts progress so)."""
    closer = d < closest - quarter
    closest[closer] = d[closer]
    since[:] = np.where(closer, 0, since + 1)


class RouteMixin:
    """The route layer for a planner (``route``, ``route_margin``, ``route_after`` in its
    config). With ``auto`` each robot steers at its goal until it stalls, then follows its
    route: a robot once routed stays routed."""

    routes: Routes | None = None

    def _reset_routes(self, scenario, cfg) -> None:
        self.routes = None
        self._routed = np.full(scenario.n, cfg.route == "geodesic")
        if cfg.route in ("geodesic", "auto"):
            rm = Roadmap.shared(scenario.world, float(scenario.radii().max()),
                               cfg.route_margin)
            self.routes = Routes(rm, scenario.goals(), scenario.starts())
        self._route_after = int(getattr(cfg, "route_after", 0))
        self._closest = np.hypot(*(scenario.goals() - scenario.starts()).T)
        self._since = np.zeros(scenario.n, int)
        self._quarter = 0.25 * scenario.radii()
        self._radii = scenario.radii()
        self._parked_after = int(getattr(cfg, "route_parked", 0))
        self._stall = (self._closest.copy(), np.zeros(scenario.n, int),
                       np.zeros(scenario.n, bool))

    def _waypoints(self, state, on):
        """The route layer's query; robots stalled ``route_parked`` cycles (the estimate's
        straight-line distance is the measure) route round the parked robots too."""
        assert self.routes is not None
        if self._parked_after:
            closest, since, aware = self._stall
            est, active = np.asarray(state.est, float), np.asarray(state.active, bool)
            _stall_tick(closest, since, np.hypot(*(self.routes.goals - est).T), self._quarter)
            aware |= active & (since >= self._parked_after)
            if aware.any():  # blockers matter only to aware robots: no k-d tree before
                self.routes.set_blockers(est[~active], self._radii[~active], aware)
        return self.routes.waypoints(state.est, on)

    def _on_route(self, state, goals) -> np.ndarray:
        """(n,) the robots that follow their route this cycle (``auto``: those that have
        stalled once; the estimate's straight-line distance is the measure)."""
        if self._route_after and not self._routed.all():
            d = np.hypot(*(np.asarray(goals) - np.asarray(state.est)).T)
            _stall_tick(self._closest, self._since, d, self._quarter)
            self._routed |= np.asarray(state.active, bool) & (self._since >= self._route_after)
        return self._routed & np.asarray(state.active, bool)

    def _targets(self, state, goals) -> np.ndarray:
        """Where each robot steers this cycle: its waypoint, or its goal."""
        if self.routes is None:
            return goals
        on = self._on_route(state, goals)
        if not on.any():
            return goals
        w, _ = self._waypoints(state, on)
        return np.where(on[:, None], w, goals)

    def _virtual_goals(self, state, goals) -> np.ndarray:
        """For velocity planners: a point in the waypoint's direction as far away as the
        route's remaining length (the goal itself without a route)."""
        if self.routes is None:
            return goals
        on = self._on_route(state, goals)
        if not on.any():
            return goals
        est = np.asarray(state.est, float)
        w, rem = self._waypoints(state, on)
        d = w - est
        n = np.hypot(d[:, 0], d[:, 1])
        unit = unit_vectors(d, n)
        virtual = est + unit * (n + rem)[:, None]
        return np.where(on[:, None], virtual, goals)

    def distance_to_goal(self, positions) -> np.ndarray | None:
        """The distance still to go along the route of each robot that follows one (the
        straight line for the others; None: no route layer): the simulator's stuck rule
        measures progress by it."""
        if self.routes is None:
            return None
        p = np.asarray(positions, float)
        straight = np.hypot(*(self.routes.goals - p).T)
        return np.where(self._routed, self.routes.remaining(p, straight), straight)


@dataclass(frozen=True)
class FahpConfig(Config):
    """The FAHP step (section 4.1): the decision engine and the candidates."""

    PROFILES = {"fahpnav": {}, "paper": PAPER_FAHP}

    preference: Any = param(
        "dist", "pairwise preferences of (distance, safety, rotation): a preset name "
        "(dist, safety: the paper's), rows as text '1,2,4;1/2,1,1;1/4,1,1', or a matrix",
        "any")
    method: str = param(
        "crisp", "weighting method: crisp (Saaty's eigenvector; default by measurement, "
        "README), buckley, chang (the paper's extent analysis: zero weights, see SPEC)",
        "choice", choices=ahp.METHODS)
    spread: float = param(1.0, "fuzzy spread d of Table 1 (buckley and chang; crisp has "
                          "no spread and ignores it)", "float", lo=0.0)
    goalward: bool = param(
        True, "offer a step straight at the goal besides the rays (ours: rays every pi/12 "
        "that turn with the heading make a robot whose goal lies between two rays zig-zag; "
        "without it sim2-12 exact: 14.1% instead of 6.3%)", "bool")
    subgoal: str = param(
        "step", "where candidates lie: 'step' (one cycle's travel, max_speed x dt, "
        "re-decided every cycle: ours) or 'boundary' (the LiDAR range, the paper: the robot "
        "drives to the chosen point, then decides again)", "choice",
        choices=("step", "boundary"))
    feasibility: str = param(
        "swept", "which candidates are movable: 'swept' (the inflated disk sweeps the move "
        "clear: ours, SPEC 2) or 'ray' (the candidate's ray reaches it: the paper)",
        "choice", choices=("swept", "ray"))
    sweep_margin: float = param(
        SWEEP_MARGIN, "inflation of the swept disk (covers the 3% position noise, ~6 sigma)",
        "float", lo=0.0, hi=1.0, unit="R")
    turn_on_hold: bool = param(
        True, "a robot with no movable candidate turns by fov/2 toward its goal's side (the "
        "rays cover only the front half-plane: without it a robot facing a pocket never "
        "backs out)", "bool")
    safety: str = param(
        "all", "what the safety objective keeps clear of: 'all' the LiDAR sees (obstacles "
        "and every robot, the paper) or 'static' (obstacles, walls and parked robots: moving "
        "robots are the game's business)", "choice", choices=("all", "static"))
    kinematics: str = param(
        "aware", "'aware': plan the moves robots will really make (a unicycle's turn-rate "
        "and acceleration limits, src/fahpnav/sim/kinematics.py, from its speed and turn "
        "rate now): a move is movable only if it leaves room to brake before the static "
        "world, and the game checks the true moves (braking included); 'ignore': plan as "
        "if every robot were holonomic. The same for holonomic robots (docs/kinematics.md)",
        "choice", choices=("aware", "ignore"))
    route: str = param("straight", ROUTE_DOC, "choice", choices=ROUTES)
    route_margin: float = param(
        0.5, ROUTE_MARGIN_DOC + ": 0.5 by measurement for fahp-cgt (docs/crowds.md): "
        "warehouses of 50-200 robots +19-24% -> +11-13% path over the straight line, sim3-3 "
        "4.9 -> 0.5% over driving alone; at 1.0 the route keeps robots out of gaps under 4 R "
        "and sends them round", "float", lo=0.0, unit="R")
    route_after: int = route_after_param()
    route_parked: int = route_parked_param()

    def validate(self, where: str) -> None:
        shape = _shape(self.preference)
        if shape is not None and shape != (3, 3):  # before the cells: '1,2;3,4' is 2x2
            raise ConfigError(f"{where}.preference: expected a 3x3 matrix (distance, safety, "
                              f"rotation), got {'x'.join(map(str, shape))}")
        try:
            w = self.weights()
        except (ahp.FAHPError, TypeError, ValueError) as exc:
            raise ConfigError(f"{where}.preference: {exc}") from None
        if len(w) != 3:  # the objectives are exactly distance, safety and rotation
            raise ConfigError(f"{where}.preference: expected a 3x3 matrix (distance, safety, "
                              f"rotation), got {len(w)}x{len(w)}")

    def weights(self) -> np.ndarray:
        """W_obj of the preference (``fahpnav.core.ahp.weights``)."""
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ahp.ZeroWeightWarning)  # echoed in the config
            return ahp.weights(self.preference, self.method, self.spread).weights


def _shape(preference) -> tuple[int, ...] | None:
    """The rows x columns a preference gives (text rows by ';', cells by ','; a preset
    name: None, checked by ``ahp``), or None if it has none."""
    if isinstance(preference, str):
        if preference in ahp.PRESETS or (";" not in preference and "," not in preference):
            return None
        rows = preference.split(";")
        return (len(rows), max(len(r.split(",")) for r in rows))
    try:
        return np.shape(preference)
    except ValueError:  # ragged rows: ahp names them
        return None


class FahpPlanner(RouteMixin):
    """FAHP step policy for every robot; robots see each other only as static disks."""

    name = "fahp"
    Config: type[FahpConfig] = FahpConfig
    config: FahpConfig

    def __init__(self, config: FahpConfig | None = None, robots_static: bool = True):
        self.base = config if config is not None else self.Config()
        self.config = self.base
        self.robots_static = robots_static
        self.stats: dict = {}

    def reset(self, scenario) -> None:
        s = scenario
        rays = {r.lidar.rays for r in s.robots}
        fovs = {r.lidar.fov for r in s.robots}
        if len(rays) > 1 or len(fovs) > 1:
            raise ValueError("all robots must share the LiDAR ray count and field of view")
        self.config = cfg = self.base.resolve(s)
        self.s = s
        self.rays, self.fov = rays.pop(), fovs.pop()
        self.radii = s.radii()
        self.steps = s.steps()
        self.goals = s.goals()
        self.ranges = np.array([r.lidar.range for r in s.robots])
        # candidates' distance: one cycle's travel, or the sensing boundary (the paper)
        self.reach = self.ranges if cfg.subgoal == "boundary" else self.steps
        self.target = np.full((s.n, 2), np.nan)  # the sub-goal a robot drives to (paper)
        self.w_obj = cfg.weights()
        self._reset_routes(s, cfg)
        self.aims = self.goals  # where each robot steers this cycle (waypoint or goal)
        self.motion = Motion(s)
        self.turn_to = np.full(s.n, np.nan)  # a unicycle's heading while it turns in place
        self.stats = {}

    def candidates(self, state, rng, idx, static_others):
        """Scored candidates of robots ``idx``; ``static_others`` robots block as disks."""
        s, cfg = self.s, self.config
        est = state.est[idx]
        angles = ray_angles(state.headings[idx], self.rays, self.fov)
        dirs = ray_directions(angles)  # once: the scan's rays are the candidates'
        noise = None if state.range_noise is None else state.range_noise[idx]
        if cfg.safety == "all" and s.n > 1:  # every other robot is seen
            readings = scan(s.world, est, angles, self.ranges[idx], others=state.est,
                            radii=self.radii, exclude=idx, sigma=state.sigma, rng=rng,
                            noise=noise, dirs=dirs)
        else:  # the parked robots only: the others are the game's (ray feasibility too);
            # a robot alone has none (its own disk, excluded, cost a lone decision 5 us in
            # the scan and 5 in the swept test: docs/benchmarks.md)
            parked = ~np.asarray(state.active)
            readings = scan(s.world, est, angles, self.ranges[idx], others=state.est[parked],
                            radii=self.radii[parked], sigma=state.sigma, rng=rng,
                            noise=noise, dirs=dirs)
        disks = self._disks(state, idx, static_others)
        return evaluate(s.world, est, state.headings[idx], self.aims[idx], self.radii[idx],
                        self.reach[idx], angles, readings, self.ranges[idx], self.w_obj,
                        s.goal_tolerance, disks, margin=cfg.sweep_margin,
                        goalward=cfg.goalward, ray_test=cfg.feasibility == "ray", dirs=dirs)

    def _disks(self, state, idx, static_others):
        """The robots ``static_others`` as disks a move of robots ``idx`` keeps clear of
        (``evaluate``'s ``static_disks``), or None."""
        if not len(static_others) or self.s.n == 1:  # alone: only its own disk
            return None
        where = np.full(self.s.n, -1)  # where robot i itself is among the disks, or -1
        where[static_others] = np.arange(len(static_others))
        return state.est[static_others], self.radii[static_others], where[idx]

    def _admissible(self, state, c, idx, static_others):
        """``c`` with the moves a unicycle could not stop after before the static world
        made unmovable (``kinematics: aware``; ``Motion.stopping_ends``), and those it
        would only turn toward: choosing one, it turns, its fan turns with it, and the best
        move flips to the fan's other edge (it rocks in place; sim1-safety). With none left
        it turns in place and keeps the turn (``_keep_turning``)."""
        out = self.motion.stopping_ends(state, idx, c.points - c.origin[:, None, :])
        if out is None:
            return c
        chord, stop, still = out
        disks = self._disks(state, idx, static_others)
        margin = self.config.sweep_margin
        n, k = chord.shape[:2]
        ok = swept_clear(self.s.world, c.origin, c.origin[:, None, :] + chord,
                         self.radii[idx], disks, margin) & ~still
        if disks is not None:  # the braking tail starts where the chord ends
            disks = (disks[0], disks[1], np.repeat(disks[2], k))
        ends = (c.origin[:, None, :] + chord).reshape(-1, 2)
        ok &= swept_clear(self.s.world, ends, (c.origin[:, None, :] + stop).reshape(-1, 1, 2),
                          np.repeat(self.radii[idx], k), disks, margin).reshape(n, k)
        feasible = c.feasible & (ok | ~self.motion.uni[idx][:, None])
        return replace(c, feasible=feasible, scores=np.where(feasible, c.scores, 0.0))

    def _keep_turning(self, state, idx, blocked, headings, disp):
        """A unicycle that turns in place goes on turning to that heading while it holds,
        until it faces it (one cycle turns it only so far): asked anew each cycle, the side
        of the goal flips as it turns past it and it rocks for ever (sim1-safety); a turn
        asked once after ``wait_turn`` held cycles would stop after one cycle, and two
        robots head-on in an aisle wait for ever. A robot that moves ends its turn."""
        uni = self.motion.uni[idx]
        if not uni.any():  # holonomic robots turn as they move: nothing to keep, no turn_to
            return headings
        going = self.turn_to[idx]
        holding = ~(np.abs(disp[idx]) > 0).any(axis=1)
        left = np.abs(wrap_angle(going - state.headings[idx]))
        keep = uni & holding & np.isfinite(going) & (left > 1e-3)
        headings[idx[keep]] = going[keep]
        new = np.isin(idx, blocked) & uni & ~keep
        self.turn_to[idx] = np.where(keep, going, np.where(new, headings[idx], np.nan))
        return headings

    def _decide(self, state, c, idx, choice, disp) -> None:
        """A hook after the FAHP choice (``choice`` per robot of ``idx``, -1: none feasible;
        ``disp`` their moves), for planners that revise it; FAHP alone keeps it."""

    def _turners(self, c, idx, choice) -> np.ndarray:
        """Of robots ``idx``, those that turn in place this cycle: no movable candidate at
        all, so it looks elsewhere (a robot the game holds while it had a move waits facing
        its way: turning it every held cycle lost its forward rays, docs/crowds.md)."""
        return ~c.feasible.any(axis=1)

    def _in_transit(self, state, idx) -> np.ndarray:
        """Of robots ``idx``, those still driving to a sub-goal (``subgoal: boundary``): more
        than one step from it."""
        gap = norms(self.target[idx] - state.est[idx])
        return np.isfinite(gap) & (gap > self.steps[idx])

    def plan(self, state, rng):
        disp = np.zeros_like(state.est)
        headings = state.headings.copy()
        idx = np.flatnonzero(state.active)
        self.aims = self._targets(state, self.goals)
        boundary = self.config.subgoal == "boundary"
        if boundary and len(idx):  # robots on their way keep going, one step at a time
            go = self._in_transit(state, idx)
            disp[idx[go]] = self.target[idx[go]] - state.est[idx[go]]
            idx = idx[~go]
        if not len(idx):
            return (self._capped(disp) if boundary else disp), headings
        others = np.arange(self.s.n) if self.robots_static else np.flatnonzero(~state.active)
        c = self.candidates(state, rng, idx, others)
        if self.config.kinematics == "aware":
            c = self._admissible(state, c, idx, others)
        choice = choose_moves(c)
        moving = choice >= 0
        disp[idx[moving]] = c.points[moving, choice[moving]] - c.origin[moving]
        self._decide(state, c, idx, choice, disp)
        if boundary:
            moved = norms(disp[idx]) > 0
            self.target[idx] = np.where(moved[:, None], state.est[idx] + disp[idx], np.nan)
        blocked = idx[self._turners(c, idx, choice)]
        if self.config.turn_on_hold:
            if len(blocked):
                headings[blocked] = turn_in_place(state.est[blocked], headings[blocked],
                                                  self.aims[blocked], self.fov)
            if self.config.kinematics == "aware":
                headings = self._keep_turning(state, idx, blocked, headings, disp)
        if self.config.kinematics == "aware" and state.velocities is not None:
            # a unicycle still rolling brakes straight: it is asked no turn until at rest
            # (what Motion predicts of a hold), then turns where it was to
            rolling = self.motion.uni & (np.hypot(*state.velocities.T) > 0)
            headings[rolling] = state.headings[rolling]
        return (self._capped(disp) if boundary else disp), headings

    def _capped(self, disp):
        """Moves toward a sub-goal beyond one step cover one step of it (the simulator's
        cap, done here so that the planner plans what it executes)."""
        norm = norms(disp)
        over = norm > self.steps
        disp[over] *= (self.steps[over] / norm[over])[:, None]
        return disp
