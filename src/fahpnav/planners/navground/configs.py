"""The navground baselines' parameters, one config per behaviour; lengths in R, times in s
(docs/baselines.md: the table and the grids behind the SocialForce values)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ...sim.scenario import D_MIN_R
from ..config import AUTO, Config, ConfigError, param
from ..config import _is_auto as isauto
from ..fahp import baseline_route, baseline_route_margin, route_after_param, route_parked_param

__all__ = ["NavgroundConfig", "NavgroundOrcaConfig", "HrvoConfig", "HlConfig",
           "SocialForceConfig"]


@dataclass(frozen=True)
class NavgroundConfig(Config):
    """Shared by every navground planner. Like ORCA's, these have no paper profile:
    ``profile: paper`` leaves them as they are."""

    PROFILES = {"fahpnav": {}, "paper": {}}

    horizon: float = param(
        5.0, "navground's Behavior.horizon: ORCA and HRVO consider neighbours within 2 x "
        "horizon, HL searches that far", "float", lo=1e-9, unit="R")
    safety_margin: Any = param(
        "d_min", "'d_min': robot pairs plan at d_min (navground inflates only the planning "
        "robot: the margin is d_min - 2 R, 0.1 R by default, the clearance of orca and "
        "fahp-cgt), or a number", "any", unit="R")
    d_min: float = param(AUTO, "the clearance behind safety_margin 'd_min' (AUTO: 2.1 R)",
                         "float", lo=0.0, unit="scenario units")
    sensing_range: float = param(
        AUTO, "robots and obstacles within this are passed to the behaviour (AUTO: 2 x "
        "horizon, what navground looks at anyway)", "float", lo=0.0, unit="R")
    perturb: float = param(0.01, "preferred-velocity perturbation, a fraction of the "
                           "preferred speed (orca's symmetry breaking; 0 = none)", "float",
                           lo=0.0)
    route: str = baseline_route()
    route_margin: float = baseline_route_margin()
    route_after: int = route_after_param()
    route_parked: int = route_parked_param()

    def validate(self, where: str) -> None:
        m = self.safety_margin
        if m != "d_min" and (isinstance(m, bool) or not isinstance(m, int | float) or m < 0):
            raise ConfigError(f"{where}.safety_margin: expected 'd_min' or a number >= 0, "
                              f"got {m!r}")

    def resolve(self, scenario):
        r = float(scenario.radii().max())
        out = self
        if isauto(self.d_min):
            out = out.replace(d_min=D_MIN_R * r)
        if isauto(self.sensing_range):
            out = out.replace(sensing_range=2.0 * self.horizon)
        return out

    def margin(self, scenario) -> float:
        """The safety margin in R (resolving 'd_min')."""
        cfg = self.resolve(scenario)
        r = float(scenario.radii().max())
        return (float(cfg.safety_margin) if cfg.safety_margin != "d_min"
                else max(0.0, cfg.d_min - 2.0 * r) / r)


@dataclass(frozen=True)
class NavgroundOrcaConfig(NavgroundConfig):
    """navground's ORCA (RVO2 inside), set like orca's for a cross-check. Circles become
    polygons (static discs would be ORCA agents, taking only half of the avoidance)."""

    time_horizon: float = param(5.0, "time horizon toward robots (orca's)", "float",
                                lo=1e-9, unit="s")
    static_time_horizon: float = param(5.0, "time horizon toward obstacles", "float",
                                       lo=1e-9, unit="s")
    max_neighbors: int = param(10, "neighbours considered (the property is max_neighbors, "
                               "the attribute max_number_of_neighbors)", "int", lo=1)
    circle_sides: int = param(16, "circles as circumscribed polygons of this many sides",
                              "int", lo=3)


@dataclass(frozen=True)
class HrvoConfig(NavgroundConfig):
    """navground's HRVO (Snape et al. 2011). It ignores line obstacles: walls and polygons
    reach it as disc chains."""

    max_neighbors: int = param(
        16, "robots and obstacle discs share the count (the nearest are kept); 1000 gave "
        "more overlaps on random-swap-50 (3 pairs vs 0)", "int", lo=1)
    uncertainty_offset: int = param(0, "exact neighbour states", "int", lo=0)
    wall_disc_radius: float = param(
        1.0, "discs of the chains covering walls and polygon edges (1 R every 1 R: bulges "
        "<= 0.13 R; 2 R / 2 R left 2 of 4 robots stuck in sim3-3's aisles)", "float",
        lo=1e-9, unit="R")
    wall_disc_spacing: float = param(1.0, "spacing of the chains' discs", "float",
                                     lo=1e-9, unit="R")

    def validate(self, where: str) -> None:
        super().validate(where)
        if not self.wall_disc_spacing < 2 * self.wall_disc_radius:
            raise ConfigError(f"{where}.wall_disc_spacing: must be below 2 x "
                              "wall_disc_radius (the discs must overlap)")


@dataclass(frozen=True)
class HlConfig(NavgroundConfig):
    """navground's Human-like (HL; Guzzi et al. 2013)."""

    horizon: float = param(10.0, "the search distance", "float", lo=1e-9, unit="R")
    eta: float = param(
        0.5, "speed <= free distance / eta: at 2 R/s it slows within 1 R of an obstacle; "
        "with eta >= dt a cycle never covers the free distance", "float", lo=1e-9, unit="s")
    tau: float = param(
        0.0, "relaxation (navground's 0.125 s blends the last velocity into the command, "
        "which then is not the free one: 3 obstacle hits on random-swap-50, 0 with 0)",
        "float", lo=0.0, unit="s")
    aperture: float = param(math.pi, "directions searched around the goal direction",
                            "float", lo=1e-9, unit="rad")
    resolution: int = param(101, "directions sampled (navground clamps above 361)", "int",
                            lo=1, hi=361)
    barrier_angle: float = param(math.pi / 2, "navground's default", "float", lo=0.0,
                                 unit="rad")
    epsilon: float = param(0.0, "navground's default", "float", lo=0.0)


@dataclass(frozen=True)
class SocialForceConfig(NavgroundConfig):
    """navground's SocialForce (Helbing & Molnar 1995; pure Python). Its defaults are for
    pedestrians in metres and it ignores radii (the neighbour potential v_a exp(-b / v_r)
    falls off with the distance between centres, the obstacle potential u_a exp(-d / u_r)
    with the centre's distance to a segment): rescaled here for robots at 2 R/s, chosen by
    two small grids (docs/baselines.md)."""

    horizon: float = param(3.0, "robots and walls within 2 x horizon are passed", "float",
                           lo=1e-9, unit="R")
    tau: float = param(1.0, "relaxation: a stopped robot's drive is v0 / tau", "float",
                       lo=1e-9, unit="s")
    step_duration: float = param(1.0, "the neighbour's predicted step (navground's)",
                                 "float", lo=1e-9, unit="s")
    phi: float = param(1.75, "field of view (Helbing's)", "float", lo=0.0, unit="rad")
    c: float = param(0.5, "weight of forces from behind (Helbing's)", "float", lo=0.0)
    v_a: float = param(80.0, "neighbour repulsion: 2.4 R/s^2 at 2.1 R, 0.06 at 4 R",
                       "float", lo=1e-9, unit="R^2/s^2")
    v_r: float = param(0.5, "neighbour repulsion length", "float", lo=1e-9, unit="R")
    u_a: float = param(300.0, "obstacle repulsion: 18 R/s^2 at 1.05 R, 0.4 at 2 R; "
                       "potential above full speed's kinetic energy", "float", lo=1e-9,
                       unit="R^2/s^2")
    u_r: float = param(0.25, "obstacle repulsion length (>= 0.5 closes sim3-3's aisles)",
                       "float", lo=1e-9, unit="R")
    circle_sides: int = param(16, "circles as polygons (it measures a disc from its centre)",
                              "int", lo=3)
