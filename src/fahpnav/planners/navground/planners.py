"""navground's behaviours (HRVO, HL, SocialForce, ORCA) as baseline planners.

``navground.core`` (optional dependency: ``pip install 'fahpnav[navground]'``) provides the
behaviours only; our simulator moves the robots and judges safety on the true state, exactly
as for the pyrvo ORCA baseline (``fahpnav.planners.orca``). One ``navground.core.Behavior``
per robot, Omni (holonomic) kinematics. Each decision cycle, for every active robot ``i``:

* the behaviour's frame: origin at robot ``i``'s estimate, lengths in ``L`` = the largest
  radius (navground's float32 core then sees numbers of order 1-10, not 1000 px coordinates,
  and its constants -- ORCA/HRVO's 2e-3 push-away -- are fractions of R); times in seconds;
* its position is 0, its orientation the goal direction (HL searches around it), its velocity
  and actuated velocity the command it got last cycle (what the simulator applied);
* its neighbours: every other robot within ``sensing_range`` (the role navground.sim's
  ``BoundedStateEstimation`` plays), at its estimate, with its last velocity -- a parked robot
  (arrived, stuck) with zero velocity;
* static obstacles and the bounds in the form the behaviour honours: ORCA, HL, SocialForce
  take segments (HL also a zero-radius disc per polygon vertex: its segments have square
  caps); HRVO ignores segments (a ``// TODO`` in navground) and takes discs, so polygons and
  walls reach it as disc chains; SocialForce measures a disc from its centre, so circles
  reach ORCA and SocialForce as polygons;
* its target is ``Target.Velocity(pref)``: straight at the goal at ``max_speed``
  (``distance / dt`` for the last step), plus, if ``perturb > 0``, a vector of ``perturb``
  times that speed in a direction drawn from the run's generator -- the preferred velocity
  of ``OrcaPlanner``;
* ``compute_cmd(dt, Frame.absolute)``; the displacement is the command's velocity times dt,
  kept within ``max_speed``. A zero preferred velocity (on the goal) or a non-finite command
  means stop (navground returns NaN for a zero target velocity).

Parameters: one config per planner (``configs``), lengths in R, times in s; every navground
property is set and read back (``_set``) -- navground accepts misspelt names silently.
"""
from __future__ import annotations

import math
import time

import numpy as np
from scipy.spatial import cKDTree

from ...core.geometry import norms, unit_vectors
from ..fahp import RouteMixin
from .configs import (
    HlConfig,
    HrvoConfig,
    NavgroundConfig,
    NavgroundOrcaConfig,
    SocialForceConfig,
)
from .geometry import Geometry, disc_chain, edges

__all__ = ["HrvoPlanner", "HlPlanner", "SocialForcePlanner", "NavgroundOrcaPlanner",
           "NAVGROUND_PLANNERS"]

NAVGROUND_MISSING = "the {} planner needs navground: pip install 'fahpnav[navground]'"
#: navground's core is float32: a read-back value may differ from the one set by rounding.
READBACK_RTOL = 1e-6
#: Below this preferred speed (L/s) the robot is on its goal: stop, do not ask navground
#: (a zero target velocity gives a NaN command).
MIN_PREF_SPEED = 1e-9


def _import_core(name: str):
    try:
        import navground.core as core
    except ImportError:
        raise ValueError(NAVGROUND_MISSING.format(name)) from None
    return core


def _set(b, name: str, value) -> None:
    """Set ``name`` on behaviour ``b`` (a registered property or a built-in attribute) and
    read it back; raise if the name is unknown or the value did not take."""
    if name in b.properties:
        b.set(name, value)
        got = b.get(name)
    elif isinstance(getattr(type(b), name, None), property):
        setattr(b, name, value)
        got = getattr(b, name)
    else:
        raise ValueError(f"navground {b.type or type(b).__name__}: no parameter {name!r}")
    ok = got == value if isinstance(value, bool | int) else \
        math.isclose(float(got), float(value), rel_tol=READBACK_RTOL, abs_tol=1e-12)
    if not ok:
        raise ValueError(f"navground {b.type}: {name} set to {value!r} reads back {got!r}")



#: ``_within`` measures every (robot, robot) pair up to this many, and asks a k-d tree
#: beyond: the tree cost 80 us a cycle for the paper's 1 to 12 robots (a cost, not a
#: setting: the same neighbours either way, tested).
DENSE_NEIGHBORS = 400


def _within(est, idx, r):
    """For each robot of ``idx``: the robots within ``r`` of it (itself included), as
    ``cKDTree(est).query_ball_point(est[idx], r)`` finds them (squared distances against
    r squared, ascending indices)."""
    if len(idx) * len(est) > DENSE_NEIGHBORS:
        return cKDTree(est).query_ball_point(est[idx], r)
    d = est[idx][:, None, :] - est[None, :, :]
    close = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1] <= r * r
    return [np.flatnonzero(row).tolist() for row in close]


class _NavgroundPlanner(RouteMixin):
    name = ""
    behavior = ""
    Config: type[NavgroundConfig] = NavgroundConfig
    # which static geometry the behaviour honours
    circles_as_polygons = True
    walls_as_discs = False
    # pass static things (obstacles, parked robots) only if reachable before the goal
    clip_static_to_goal = False
    corner_discs = False

    def __init__(self, config: NavgroundConfig | None = None):
        self.base = config if config is not None else self.Config()
        self.config = self.base
        self.stats: dict = {}

    def properties(self) -> dict:
        """navground's registered properties of this behaviour -> value (its units)."""
        return {}

    def _geometry(self, world, L: float) -> Geometry:
        cfg = self.config
        obst, walls, circles = edges(world, self.circles_as_polygons,
                                      getattr(cfg, "circle_sides", 16))
        cc = np.array([c.center for c in circles], dtype=float).reshape(-1, 2)
        cr = np.array([c.radius for c in circles], dtype=float)
        if self.walls_as_discs and isinstance(cfg, HrvoConfig):
            r, s = cfg.wall_disc_radius * L, cfg.wall_disc_spacing * L
            oc, orr = disc_chain(obst, +1.0, r, s)   # into the obstacle
            wc, wr = disc_chain(walls, -1.0, r, s)   # out of the bounds
            return Geometry(np.zeros((0, 2, 2)), np.concatenate([cc, oc, wc]),
                             np.concatenate([cr, orr, wr]), L)
        if self.corner_discs and len(obst):  # HL's segments have square caps: add vertices
            cc, cr = np.concatenate([cc, obst[:, 0]]), np.concatenate([cr, np.zeros(len(obst))])
        return Geometry(np.concatenate([obst, walls]), cc, cr, L)

    def reset(self, scenario) -> None:
        core = _import_core(self.name)
        self.config = cfg = self.base.resolve(scenario)
        self._reset_routes(scenario, cfg)
        s = scenario
        self.core, self.n, self.dt = core, s.n, float(s.dt)
        self.L = L = float(s.radii().max())
        self.goals, self.radii = s.goals(), s.radii()
        self.vmax = np.array([r.max_speed for r in s.robots], dtype=float)
        margin = cfg.margin(s)
        self.margin_px = margin * L
        self.range = cfg.sensing_range * L
        self.geometry = self._geometry(s.world, L)
        self.behaviors = []
        for r in s.robots:
            b = core.Behavior.make_type(self.behavior)
            b.kinematics = core.kinematics.OmnidirectionalKinematics(r.max_speed / L, 1e3)
            if not math.isclose(b.max_speed, r.max_speed / L, rel_tol=READBACK_RTOL):
                raise ValueError(f"navground {self.behavior}: max_speed did not take")
            for k, v in {"radius": r.radius / L, "safety_margin": margin,
                         "horizon": cfg.horizon, "optimal_speed": r.max_speed / L,
                         **self.properties()}.items():
                _set(b, k, v)
            b.position = (0.0, 0.0)  # the frame's origin, for good: nothing moves it
            self.behaviors.append(b)
        # each behaviour's environment state, kept: reading the property costs 5 us a
        # robot a cycle (pybind's), as every set does; the object is the behaviour's own
        self.envs = [b.environment_state for b in self.behaviors]
        self.vel = np.zeros((s.n, 2))  # last command, world units / s
        self.stats = {"safety_margin_used": margin,
                      "navground_properties": self.properties(), "nan_commands": 0,
                      "static_segments": len(self.geometry.segments), "navground_calls": 0,
                      "static_discs": len(self.geometry.disc_radii), "navground_s": 0.0}

    def preferred(self, est, active, rng, goals=None):
        """Preferred velocities (N, 2), world units / s: OrcaPlanner's (toward ``goals``:
        the route's virtual goals, or the goals)."""
        to_goal = (self.goals if goals is None else goals) - est
        dist = norms(to_goal)
        speed = np.minimum(self.vmax, dist / self.dt)
        unit = unit_vectors(to_goal, dist)
        pref = unit * speed[:, None]
        if self.config.perturb > 0:
            a = rng.uniform(0.0, 2.0 * np.pi, self.n)
            # np.stack, not np.c_: the same array, without the index trick's 40 us a cycle
            pref += (self.config.perturb * speed)[:, None] * np.stack((np.cos(a), np.sin(a)), 1)
        pref[~active] = 0.0
        return pref, unit

    def plan(self, state, rng):
        core, L, dt = self.core, self.L, self.dt
        est = np.asarray(state.est, dtype=float)
        active = np.asarray(state.active, dtype=bool)
        pref, unit = self.preferred(est, active, rng, self._virtual_goals(state, self.goals))
        idx = np.flatnonzero(active)
        disp = np.zeros((self.n, 2))
        if not len(idx):
            self.vel = disp
            return disp
        # everything in the behaviours' units (L, L/s) as Python floats: the glue is the cost
        vel = getattr(state, "velocities", None)  # unicycles: their true velocities
        vel = self.vel if vel is None else vel
        p_l, v_l = est / L, np.where(active[:, None], vel, 0.0) / L
        r_l = (self.radii / L).tolist()
        pref_l, heading = pref / L, np.arctan2(unit[:, 1], unit[:, 0])
        near = _within(est, idx, self.range)
        reach = np.full(len(idx), self.range)
        if self.clip_static_to_goal:
            dist = norms(self.goals[idx] - est[idx])
            reach = np.minimum(reach, dist + self.radii[idx] + self.margin_px)
        segs, discs = self.geometry.near_all(est[idx], reach)
        geo, absolute = self.geometry, core.Frame.absolute
        Neighbor, Disc, Segment = core.Neighbor, core.Disc, core.LineSegment
        t_ng = 0.0
        for a, (i, nbrs) in enumerate(zip(idx.tolist(), near, strict=True)):
            p = pref_l[i]
            if math.hypot(p[0], p[1]) <= MIN_PREF_SPEED:
                continue
            b, o = self.behaviors[i], p_l[i]
            b.orientation = float(heading[i])
            b.twist = b.actuated_twist = core.Twist2(v_l[i], 0.0, absolute)
            js = [j for j in sorted(nbrs) if j != i and (active[j] or math.dist(
                est[i], est[j]) - self.radii[j] <= reach[a])]
            env = self.envs[i]
            env.neighbors = [Neighbor(q, r_l[j], w, j) for j, q, w in
                             zip(js, (p_l[js] - o).tolist(), v_l[js].tolist(), strict=True)]
            env.line_obstacles = [Segment(q[0], q[1]) for q in
                                  (geo.segments_l[segs[a]] - o).tolist()]
            k = discs[a]
            env.static_obstacles = [Disc(q, r) for q, r in
                                    zip((geo.centers_l[k] - o).tolist(),
                                        geo.radii_l[k].tolist(), strict=True)]
            b.target = core.Target.Velocity(p)
            t0 = time.perf_counter()
            cmd = b.compute_cmd(dt, absolute)
            t_ng += time.perf_counter() - t0
            cx, cy = (float(x) * L for x in cmd.velocity)
            if not (math.isfinite(cx) and math.isfinite(cy)):
                self.stats["nan_commands"] += 1
                continue
            speed = math.hypot(cx, cy)
            if speed > self.vmax[i]:
                cx, cy = cx * self.vmax[i] / speed, cy * self.vmax[i] / speed
            disp[i] = cx * dt, cy * dt
        self.stats["navground_s"] += t_ng
        self.stats["navground_calls"] += len(idx)
        self.vel = disp / dt  # what the simulator will apply (within the cap)
        return disp


class NavgroundOrcaPlanner(_NavgroundPlanner):
    """navground's ORCA: line segments for polygons and walls, circles as polygons."""

    name, behavior, Config = "navground-orca", "ORCA", NavgroundOrcaConfig
    config: NavgroundOrcaConfig

    def properties(self) -> dict:
        c = self.config
        return {"time_horizon": c.time_horizon, "static_time_horizon": c.static_time_horizon,
                "max_neighbors": int(c.max_neighbors), "effective_center": False,
                "treat_obstacles_as_agents": False}

    def reset(self, scenario) -> None:
        super().reset(scenario)
        # ORCA looks at line obstacles within static_time_horizon * speed + radius
        reach = (self.config.static_time_horizon * self.vmax.max() / self.L + 2.0) * self.L
        self.range = max(self.range, reach)


class HrvoPlanner(_NavgroundPlanner):
    """navground's HRVO: discs only (it ignores line obstacles): circles exactly, polygons
    and walls as disc chains. Its velocity obstacles have no time horizon: a wall or parked
    robot anywhere within range ahead forbids driving towards it, even to a goal short of it
    (sim2-2: a robot stopped 1 R before its goal, 3.5 R from the wall). So static things are
    passed only if within reach before the goal (distance to goal + R + margin)."""

    name, behavior, Config = "hrvo", "HRVO", HrvoConfig
    config: HrvoConfig
    circles_as_polygons, walls_as_discs, clip_static_to_goal = False, True, True

    def properties(self) -> dict:
        c = self.config
        return {"max_neighbors": int(c.max_neighbors),
                "uncertainty_offset": int(c.uncertainty_offset)}


class HlPlanner(_NavgroundPlanner):
    """navground's Human-like: line segments and discs (with their radius), both honoured."""

    name, behavior, Config = "hl", "HL", HlConfig
    config: HlConfig
    circles_as_polygons, corner_discs = False, True

    def reset(self, scenario) -> None:
        # navground 0.7's HL reads its effective horizon before its first prepare_eval sets
        # it (uninitialised: the first command goes along the orientation); one warm-up call
        super().reset(scenario)
        for b in self.behaviors:
            b.target = self.core.Target.Velocity((1.0, 0.0))
            b.compute_cmd(self.dt)

    def properties(self) -> dict:
        c = self.config
        return {"eta": c.eta, "tau": c.tau, "aperture": c.aperture,
                "resolution": int(c.resolution), "barrier_angle": c.barrier_angle,
                "epsilon": c.epsilon}


class SocialForcePlanner(_NavgroundPlanner):
    """navground's SocialForce: line segments (distance to the segment); circles as
    polygons, since it measures a disc from its centre."""

    name, behavior, Config = "social-force", "SocialForce", SocialForceConfig
    config: SocialForceConfig

    def properties(self) -> dict:
        c = self.config
        return {"tau": c.tau, "step_duration": c.step_duration, "phi": c.phi, "c": c.c,
                "v_a": c.v_a, "v_r": c.v_r, "u_a": c.u_a, "u_r": c.u_r}


NAVGROUND_PLANNERS = {p.name: p for p in (HrvoPlanner, HlPlanner, SocialForcePlanner,
                                          NavgroundOrcaPlanner)}
