"""ORCA (optimal reciprocal collision avoidance, van den Berg et al. 2011) as a baseline planner.

A thin wrapper of RVO2 2.0.3 through its Python bindings ``pyrvo`` (optional dependency:
``pip install 'fahpnav[orca]'``), behind the same planner interface as ours, so that the same
simulator moves the robots and judges collisions on the true state (see ``fahpnav.sim``).

One RVO2 agent per robot with the robot's maximum speed, its radius (by default plus the
same clearance our planner keeps: agent radii add up to the scenario's ``d_min``, see
``radius_margin``), and RVO2's time step set to the scenario's ``dt``. Each decision cycle:

* every agent is moved to the planner's view of its robot (``state.est``: noisy like ours)
  with ``set_agent_position``; its velocity stays the one RVO2 chose last cycle (the one the
  simulator applied, up to its cap at ``max_speed * dt``) -- or, for unicycle robots, is
  set to the robot's true velocity (``state.velocities``), which its turn-rate and
  acceleration limits make differ from the command;
* an active robot prefers to drive straight at its goal at ``max_speed`` (``distance / dt``
  for the last step), plus, if ``perturb > 0``, a vector of length ``perturb`` times that
  speed in a direction drawn from the run's generator (symmetry breaking, vanishing at the
  goal);
* a parked robot (arrived, stuck, or otherwise inactive) stays an agent with zero preferred
  and zero current velocity, so the others avoid it -- but ORCA's reciprocity assumes it
  takes half of the avoidance, which it never does (it is held in place);
* ``do_step()``; the displacement is the new velocity times ``dt`` (zero for parked robots).

Obstacles: rects and polygons as counter-clockwise polygons; circles as circumscribed
regular polygons (``circle_sides``, conservative: the polygon contains the circle); the
world's bounds as one clockwise rectangle, which RVO2 treats as an enclosing boundary (agents
stay inside it; a probe against four thin wall polygons just outside the bounds gave the
same motion up to float32 rounding, with 4 obstacle vertices instead of 24).

RVO2 computes in float32: distances are exact to about 1e-4 px at 1000 px coordinates, so a
"touching" ORCA pass at the bare radius registers in our simulator as an overlap of that
depth (one reason for the default margin).

ORCA is local: the preferred velocity points straight at the goal (no roadmap), so a robot
whose goal lies squarely behind a wall stops against it (a local minimum); it goes round an
obstacle only when the obstacle's edge lies on the goal side.

The parameter sweep behind the defaults is ``fahpnav.experiments.orca_sweep`` (docs/orca.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.geometry import norms, unit_vectors
from ..sim.obstacles import Circle
from ..sim.scenario import D_MIN_R
from .config import AUTO, Config, ConfigError, param
from .config import _is_auto as isauto
from .fahp import (
    RouteMixin,
    baseline_route,
    baseline_route_margin,
    route_after_param,
    route_parked_param,
)

__all__ = ["OrcaPlanner", "OrcaConfig", "obstacle_polygons", "circle_polygon"]

PYRVO_MISSING = "the orca planner needs pyrvo: pip install 'fahpnav[orca]'"


def _import_pyrvo():
    try:
        import pyrvo
    except ImportError:
        raise ValueError(PYRVO_MISSING) from None
    return pyrvo


def circle_polygon(center, radius: float, sides: int = 16) -> list[tuple[float, float]]:
    """Regular ``sides``-gon circumscribed about the circle, counter-clockwise."""
    r = radius / math.cos(math.pi / sides)
    cx, cy = center
    return [(cx + r * math.cos(2 * math.pi * (k + 0.5) / sides),
             cy + r * math.sin(2 * math.pi * (k + 0.5) / sides)) for k in range(sides)]


def obstacle_polygons(world, circle_sides: int = 16) -> list[list[tuple[float, float]]]:
    """The world as RVO2 obstacles: CCW polygons, then the bounds clockwise (if finite)."""
    polys = [list(p.vertices) for p in world.polygon_obstacles]  # CCW already
    polys += [circle_polygon(o.center, o.radius, circle_sides) for o in world.obstacles
              if isinstance(o, Circle)]
    x0, y0, x1, y1 = world.bounds
    if all(math.isfinite(v) for v in world.bounds):
        polys.append([(x0, y0), (x0, y1), (x1, y1), (x1, y0)])  # clockwise: a boundary
    return polys


@dataclass(frozen=True)
class OrcaConfig(Config):
    """ORCA's parameters; the defaults are the best setting of the sweep of docs/orca.md
    (``fahpnav.experiments.orca_sweep``). ORCA has no paper profile: ``profile: paper``
    leaves it as it is, so that a comparison under the paper's profile keeps its baseline.
    """

    PROFILES = {"fahpnav": {}, "paper": {}}

    time_horizon: float = param(5.0, "time horizon toward other agents", "float", lo=1e-9,
                                unit="s")
    time_horizon_obst: float = param(5.0, "time horizon toward obstacles", "float",
                                     lo=1e-9, unit="s")
    neighbor_dist: float = param(10.0, "neighbours considered within this distance",
                                 "float", lo=1e-9, unit="R")
    max_neighbors: int = param(10, "neighbours considered at most", "int", lo=1)
    perturb: float = param(
        0.01, "a random preferred-velocity perturbation of this fraction of the speed "
        "(symmetry breaking; 0 = plain ORCA: the exact 8- and 12-robot swaps jam)", "float",
        lo=0.0)
    radius_margin: Any = param(
        "d_min", "RVO2 plans with radius R (1 + margin); 'd_min' (default) gives ORCA the "
        "clearance fahp-cgt keeps (two radii add up to d_min); 0 plans exact contact, which "
        "float32 rounding and noise turn into overlaps (docs/orca.md)", "any")
    d_min: float = param(AUTO, "the clearance behind radius_margin 'd_min' (AUTO: 2.1 R)",
                         "float", lo=0.0, unit="scenario units")
    circle_sides: int = param(16, "circles become circumscribed polygons of this many sides",
                              "int", lo=3)
    route: str = baseline_route()
    route_margin: float = baseline_route_margin()
    route_after: int = route_after_param()
    route_parked: int = route_parked_param()

    def validate(self, where: str) -> None:
        m = self.radius_margin
        if m != "d_min" and (isinstance(m, bool) or not isinstance(m, int | float) or m < 0):
            raise ConfigError(f"{where}.radius_margin: expected 'd_min' or a number >= 0, "
                              f"got {m!r}")

    def resolve(self, scenario) -> OrcaConfig:
        if isauto(self.d_min):
            return self.replace(d_min=D_MIN_R * float(scenario.radii().max()))
        return self


class OrcaPlanner(RouteMixin):
    """ORCA through pyrvo (``OrcaConfig``; units in its fields' docs). With ``route:
    geodesic`` the preferred velocity points at the route's waypoint, at the speed of the
    whole remaining route (no slowing down at corners)."""

    name = "orca"
    Config: type[OrcaConfig] = OrcaConfig

    def __init__(self, config: OrcaConfig | None = None):
        self.base = config if config is not None else self.Config()
        self.config = self.base
        self.stats: dict = {}

    def margin(self, scenario) -> float:
        """The radius margin as a fraction of R (resolving ``"d_min"`` for ``scenario``)."""
        cfg = self.base.resolve(scenario)
        if cfg.radius_margin != "d_min":
            return float(cfg.radius_margin)
        rmax = float(scenario.radii().max())
        return max(0.0, cfg.d_min - 2.0 * rmax) / (2.0 * rmax)

    def reset(self, scenario) -> None:
        pyrvo = _import_pyrvo()
        s = scenario
        self.config = cfg = self.base.resolve(s)
        self._reset_routes(s, cfg)
        self.dt = float(s.dt)
        self.goals = s.goals()
        self.vmax = np.array([r.max_speed for r in s.robots], dtype=float)
        margin = self.margin(s)
        r0 = s.robots[0]
        sim = pyrvo.RVOSimulator(self.dt, cfg.neighbor_dist * r0.radius, cfg.max_neighbors,
                                 cfg.time_horizon, cfg.time_horizon_obst, r0.radius,
                                 r0.max_speed)
        for r in s.robots:
            sim.add_agent((float(r.start[0]), float(r.start[1])),
                          cfg.neighbor_dist * r.radius, cfg.max_neighbors, cfg.time_horizon,
                          cfg.time_horizon_obst, float(r.radius * (1.0 + margin)),
                          float(r.max_speed))
        polys = obstacle_polygons(s.world, cfg.circle_sides)
        for poly in polys:
            sim.add_obstacle([(float(x), float(y)) for x, y in poly])
        sim.process_obstacles()
        self.sim = sim
        self.n = s.n
        self.stats = {"radius_margin_used": margin, "rvo_obstacles": len(polys)}

    def plan(self, state, rng):
        sim, n, dt = self.sim, self.n, self.dt
        est = np.asarray(state.est, dtype=float)
        active = np.asarray(state.active, dtype=bool)
        to_goal = self._virtual_goals(state, self.goals) - est
        dist = norms(to_goal)
        speed = np.minimum(self.vmax, dist / dt)
        unit = unit_vectors(to_goal, dist)
        pref = unit * speed[:, None]
        if self.config.perturb > 0:
            a = rng.uniform(0.0, 2.0 * np.pi, n)
            pref += (self.config.perturb * speed)[:, None] * np.column_stack([np.cos(a), np.sin(a)])
        pref[~active] = 0.0
        vel = getattr(state, "velocities", None)  # unicycles: what they really do
        for i in range(n):
            sim.set_agent_position(i, (float(est[i, 0]), float(est[i, 1])))
            sim.set_agent_pref_velocity(i, (float(pref[i, 0]), float(pref[i, 1])))
            if not active[i]:
                sim.set_agent_velocity(i, (0.0, 0.0))
            elif vel is not None:
                sim.set_agent_velocity(i, (float(vel[i, 0]), float(vel[i, 1])))
        sim.do_step()
        disp = np.zeros((n, 2))
        for i in np.flatnonzero(active):
            disp[i] = sim.get_agent_velocity(int(i)).to_tuple()
        return disp * dt
