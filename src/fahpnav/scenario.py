"""Scenario schema: a plain dict (as read from YAML) validated into frozen, typed objects.

No file I/O here (see ``fahpnav.io``). Every parameter except the world, the robots' starts
and goals and their radius has a default that scales with the robot radius R, so the same
defaults serve a 20-pixel robot and a 1.1-metre one:

====================  ==========================  ===========================================
key                   default                     why
====================  ==========================  ===========================================
robot.max_speed       2 R per second              one decision cycle moves R/2 at dt = 0.25
sim.dt                0.25 s                      decision cycle; step = max_speed * dt
robot.lidar.range     10 R                        games start early enough to give way gently
robot.lidar.rays      13 over [-pi/2, pi/2]       the paper's pi/12 resolution (section 4.1)
planner.d_min         2 R + 0.1 R                 disks never closer than 0.1 R edge to edge
planner.interaction   lidar range                 the paper: robots meet when in sensing range
sim.goal_tolerance    0.1 R                       ~7 sigma of the 3% position noise
sim.time_limit        4 x longest straight run / max_speed + 200 dt
planner.horizon       24 cycles                   joint moves checked as if held 24 cycles
sim.stuck_steps       200 decision cycles         no progress of R/4 toward the goal in that
                                                  many cycles: the robot is reported stuck
====================  ==========================  ===========================================
"""

from __future__ import annotations

import difflib
import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from . import fahp
from .world import Circle, Polygon, Rect, World

#: Names the scenario may give (the registry in ``fahpnav.planners`` builds them).
PLANNER_NAMES = ("fahp-cgt", "fahp", "orca")
#: Arbitration rules of ``fahpnav.game``.
RULE_NAMES = ("utilitarian", "nash-bargaining", "nash-loss")

__all__ = ["ScenarioError", "Scenario", "RobotSpec", "Lidar", "from_dict", "to_dict"]


class ScenarioError(ValueError):
    """A scenario that cannot be used; the message names the key and the problem."""


@dataclass(frozen=True)
class Lidar:
    range: float
    rays: int = 13
    fov: float = math.pi  # radians, centred on the heading


@dataclass(frozen=True)
class RobotSpec:
    start: tuple[float, float]
    goal: tuple[float, float]
    radius: float
    max_speed: float
    heading: float  # radians; default: facing the goal
    lidar: Lidar


@dataclass(frozen=True)
class Scenario:
    name: str
    world: World
    robots: tuple[RobotSpec, ...]
    description: str = ""
    dt: float = 0.25
    time_limit: float = 0.0
    goal_tolerance: float = 0.0
    stuck_steps: int = 200
    preference: tuple[tuple[float, ...], ...] = fahp.PRESETS["dist"]
    preference_name: str = "dist"
    method: str = "crisp"
    spread: float = 1.0
    planner: str = "fahp-cgt"
    rule: str = "utilitarian"
    d_min: float = 0.0
    interaction_range: float = 0.0
    horizon: int = 24
    noise: float = 0.0

    @property
    def n(self) -> int:
        return len(self.robots)

    def starts(self) -> np.ndarray:
        return np.array([r.start for r in self.robots], dtype=float)

    def goals(self) -> np.ndarray:
        return np.array([r.goal for r in self.robots], dtype=float)

    def radii(self) -> np.ndarray:
        return np.array([r.radius for r in self.robots], dtype=float)

    def steps(self) -> np.ndarray:
        return np.array([r.max_speed * self.dt for r in self.robots], dtype=float)

    def with_(self, **changes) -> Scenario:
        return replace(self, **changes)


# --------------------------------------------------------------------------- parsing

_TOP = {"name", "description", "world", "robot", "robots", "sim", "fahp", "planner", "noise"}
_WORLD = {"bounds", "obstacles"}
_ROBOT = {"radius", "max_speed", "heading", "lidar"}
_ROBOT_ITEM = _ROBOT | {"start", "goal"}
_LIDAR = {"range", "rays", "fov"}
_SIM = {"dt", "time_limit", "goal_tolerance", "stuck_steps"}
_FAHP = {"preference", "method", "spread"}
_PLANNER = {"name", "rule", "d_min", "interaction_range", "horizon"}
_NOISE = {"sigma"}


def _keys(d, allowed, where):
    if not isinstance(d, dict):
        raise ScenarioError(f"{where}: expected a mapping, got {type(d).__name__}")
    for k in d:
        if k not in allowed:
            close = difflib.get_close_matches(str(k), sorted(allowed), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else \
                f"; valid keys: {', '.join(sorted(allowed))}"
            raise ScenarioError(f"{where}: unknown key {k!r}{hint}")
    return d


def _num(v, where, *, positive=False, nonneg=False, integer=False):
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ScenarioError(f"{where}: expected a number, got {v!r}")
    v = int(v) if integer else float(v)
    if integer and not float(v).is_integer():
        raise ScenarioError(f"{where}: expected an integer, got {v!r}")
    if not math.isfinite(v):
        raise ScenarioError(f"{where}: must be finite, got {v!r}")
    if positive and v <= 0:
        raise ScenarioError(f"{where}: must be > 0, got {v:g}")
    if nonneg and v < 0:
        raise ScenarioError(f"{where}: must be >= 0, got {v:g}")
    return v


def _point(v, where):
    if not isinstance(v, list | tuple) or len(v) != 2:
        raise ScenarioError(f"{where}: expected a point [x, y], got {v!r}")
    return (_num(v[0], f"{where}[0]"), _num(v[1], f"{where}[1]"))


def _obstacle(o, where):
    if not isinstance(o, dict) or len(o) != 1:
        raise ScenarioError(f"{where}: expected one of circle:, rect:, polygon:, got {o!r}")
    (kind, spec), = o.items()
    kinds = {"circle", "rect", "polygon"}
    if kind not in kinds:
        close = difflib.get_close_matches(str(kind), sorted(kinds), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ScenarioError(f"{where}: unknown obstacle type {kind!r}{hint}")
    try:
        if kind == "circle":
            _keys(spec, {"center", "radius"}, f"{where}.circle")
            return Circle(_point(spec.get("center"), f"{where}.circle.center"),
                          _num(spec.get("radius"), f"{where}.circle.radius", positive=True))
        if kind == "rect":
            _keys(spec, {"min", "max"}, f"{where}.rect")
            return Rect(_point(spec.get("min"), f"{where}.rect.min"),
                        _point(spec.get("max"), f"{where}.rect.max"))
        if not isinstance(spec, list):
            raise ScenarioError(f"{where}.polygon: expected a list of points")
        return Polygon(tuple(_point(p, f"{where}.polygon[{i}]") for i, p in enumerate(spec)))
    except ValueError as exc:
        if isinstance(exc, ScenarioError):
            raise
        raise ScenarioError(f"{where}: {exc}") from None


def _preference(v, where):
    if isinstance(v, str):
        if v in fahp.PRESETS:
            return fahp.PRESETS[v], v
        try:
            m = fahp.parse_matrix(v)
        except fahp.FAHPError as exc:
            if ";" not in v:
                raise ScenarioError(f"{where}: unknown preset {v!r}; use one of "
                                    f"{', '.join(fahp.PRESETS)} or a matrix") from None
            raise ScenarioError(f"{where}: {exc}") from None
    else:
        try:
            m = fahp.validate_matrix(v)
        except fahp.FAHPError as exc:
            raise ScenarioError(f"{where}: {exc}") from None
    return tuple(tuple(float(x) for x in row) for row in m), "custom"


def _check_placement(world: World, robots: list[RobotSpec], source: str) -> None:
    """Starts and goals inside the bounds and off the obstacles, starts not overlapping.

    Vectorised (fleets of thousands): all points in one clearance query, the start pairs
    through a cKDTree; the first problem in robot order (start before goal) is reported."""
    from scipy.spatial import cKDTree

    starts = np.array([r.start for r in robots])
    radii = np.array([r.radius for r in robots])
    pts = np.stack([starts, np.array([r.goal for r in robots])], axis=1).reshape(-1, 2)
    rad = np.repeat(radii, 2)
    lo, hi = np.array(world.bounds[:2]), np.array(world.bounds[2:])
    outside = ((pts < lo + rad[:, None]) | (pts > hi - rad[:, None])).any(axis=1)
    blocked = ~outside & (world.clearance(pts, float(np.max(rad, initial=0.0))) < rad)
    for k in np.flatnonzero(outside | blocked)[:1]:
        where = f"{source}: robots[{k // 2}].{('start', 'goal')[k % 2]} {pts[k].tolist()}"
        if outside[k]:
            raise ScenarioError(f"{where} is outside the bounds (with the robot radius "
                                f"{rad[k]:g})")
        raise ScenarioError(f"{where}: the robot disk overlaps an obstacle")
    pairs = cKDTree(starts).query_pairs(2 * float(radii.max()), output_type="ndarray")
    if len(pairs):
        pairs = np.sort(pairs, axis=1)
        i, j = pairs[:, 0], pairs[:, 1]
        bad = np.linalg.norm(starts[i] - starts[j], axis=1) < radii[i] + radii[j]
        if bad.any():
            i, j = min(zip(i[bad].tolist(), j[bad].tolist(), strict=True))
            raise ScenarioError(f"{source}: robots[{i}] and robots[{j}] overlap at the start")


def from_dict(d: dict, source: str = "scenario") -> Scenario:
    """Validate a scenario mapping into a ``Scenario``; errors name ``source`` and the key."""
    _keys(d, _TOP, source)
    for req in ("world", "robots"):
        if req not in d:
            raise ScenarioError(f"{source}: missing required key {req!r}")
    name = str(d.get("name", "scenario"))
    w = _keys(d["world"], _WORLD, f"{source}: world")
    b = w.get("bounds")
    if not isinstance(b, list | tuple) or len(b) != 4:
        raise ScenarioError(f"{source}: world.bounds: expected [xmin, ymin, xmax, ymax]")
    bounds = tuple(_num(x, f"{source}: world.bounds[{i}]") for i, x in enumerate(b))
    if bounds[2] <= bounds[0] or bounds[3] <= bounds[1]:
        raise ScenarioError(f"{source}: world.bounds: max must exceed min, got {list(bounds)}")
    obs = w.get("obstacles") or []
    if not isinstance(obs, list):
        raise ScenarioError(f"{source}: world.obstacles: expected a list")
    world = World(bounds, tuple(_obstacle(o, f"{source}: world.obstacles[{i}]")
                                for i, o in enumerate(obs)))

    base = _keys(d.get("robot") or {}, _ROBOT, f"{source}: robot")
    items = d["robots"]
    if not isinstance(items, list) or not items:
        raise ScenarioError(f"{source}: robots: expected a non-empty list")

    sim = _keys(d.get("sim") or {}, _SIM, f"{source}: sim")
    dt = _num(sim.get("dt", 0.25), f"{source}: sim.dt", positive=True)

    robots = []
    for i, item in enumerate(items):
        where = f"{source}: robots[{i}]"
        r = _keys(item, _ROBOT_ITEM, where)
        merged = {**base, **r}
        for req in ("start", "goal", "radius"):
            if req not in merged:
                raise ScenarioError(f"{where}: missing {req!r} (set it here or under robot:)")
        start = _point(merged["start"], f"{where}.start")
        goal = _point(merged["goal"], f"{where}.goal")
        radius = _num(merged["radius"], f"{where}.radius", positive=True)
        speed = _num(merged.get("max_speed", 2.0 * radius), f"{where}.max_speed", positive=True)
        heading = _num(merged.get("heading", math.atan2(goal[1] - start[1],
                                                        goal[0] - start[0])), f"{where}.heading")
        lid = _keys(merged.get("lidar") or {}, _LIDAR, f"{where}.lidar")
        lidar = Lidar(
            range=_num(lid.get("range", 10.0 * radius), f"{where}.lidar.range", positive=True),
            rays=_num(lid.get("rays", 13), f"{where}.lidar.rays", positive=True, integer=True),
            fov=_num(lid.get("fov", math.pi), f"{where}.lidar.fov", positive=True),
        )
        if lidar.fov > 2 * math.pi:
            raise ScenarioError(f"{where}.lidar.fov: at most 2 pi, got {lidar.fov:g}")
        robots.append(RobotSpec(start, goal, radius, speed, heading, lidar))
    _check_placement(world, robots, source)
    radii = np.array([r.radius for r in robots])

    rmax = float(radii.max())
    straight = max(math.dist(r.start, r.goal) for r in robots)
    vmin = min(r.max_speed for r in robots)
    time_limit = _num(sim.get("time_limit", 4.0 * straight / vmin + 200 * dt),
                      f"{source}: sim.time_limit", positive=True)
    goal_tol = _num(sim.get("goal_tolerance", 0.1 * rmax), f"{source}: sim.goal_tolerance",
                    positive=True)
    stuck = _num(sim.get("stuck_steps", 200), f"{source}: sim.stuck_steps", positive=True,
                 integer=True)

    fz = _keys(d.get("fahp") or {}, _FAHP, f"{source}: fahp")
    pref, pref_name = _preference(fz.get("preference", "dist"), f"{source}: fahp.preference")
    method = fz.get("method", "crisp")
    if method not in fahp.METHODS:
        raise ScenarioError(f"{source}: fahp.method: unknown {method!r}; choose one of "
                            f"{', '.join(fahp.METHODS)}")
    spread = _num(fz.get("spread", 1.0), f"{source}: fahp.spread", nonneg=True)
    try:
        fahp.weights(pref, method, spread)
    except fahp.FAHPError as exc:
        raise ScenarioError(f"{source}: fahp.preference: {exc}") from None

    pl = _keys(d.get("planner") or {}, _PLANNER, f"{source}: planner")
    d_min = _num(pl.get("d_min", 2.1 * rmax), f"{source}: planner.d_min", positive=True)
    if d_min < 2 * rmax:
        raise ScenarioError(f"{source}: planner.d_min {d_min:g} is below two robot radii "
                            f"{2 * rmax:g}: robots could touch")
    rng_default = min(r.lidar.range for r in robots)
    interaction = _num(pl.get("interaction_range", rng_default),
                       f"{source}: planner.interaction_range", positive=True)
    horizon = _num(pl.get("horizon", 24), f"{source}: planner.horizon", positive=True,
                   integer=True)
    pname, rule = str(pl.get("name", "fahp-cgt")), str(pl.get("rule", "utilitarian"))
    if pname not in PLANNER_NAMES:
        raise ScenarioError(f"{source}: planner.name: unknown planner {pname!r}; choose one of "
                            f"{', '.join(PLANNER_NAMES)}")
    if rule not in RULE_NAMES:
        raise ScenarioError(f"{source}: planner.rule: unknown arbitration rule {rule!r}; "
                            f"choose one of {', '.join(RULE_NAMES)}")
    noise = _keys(d.get("noise") or {}, _NOISE, f"{source}: noise")
    sigma = _num(noise.get("sigma", 0.0), f"{source}: noise.sigma", nonneg=True)
    return Scenario(
        name=name, world=world, robots=tuple(robots), description=str(d.get("description", "")),
        dt=dt, time_limit=time_limit, goal_tolerance=goal_tol, stuck_steps=stuck,
        preference=pref, preference_name=pref_name, method=method, spread=spread,
        planner=pname, rule=rule,
        d_min=d_min, interaction_range=interaction, horizon=horizon, noise=sigma,
    )


def _obstacle_dict(o) -> dict:
    if isinstance(o, Circle):
        return {"circle": {"center": list(o.center), "radius": o.radius}}
    if isinstance(o, Rect):
        return {"rect": {"min": list(o.min), "max": list(o.max)}}
    return {"polygon": [list(p) for p in o.vertices]}


def to_dict(s: Scenario) -> dict:
    """The fully resolved scenario: loadable again by ``from_dict`` to the same ``Scenario``."""
    pref = s.preference_name if s.preference_name in fahp.PRESETS else \
        [list(row) for row in s.preference]
    return {
        "name": s.name,
        "description": s.description,
        "world": {"bounds": list(s.world.bounds),
                  "obstacles": [_obstacle_dict(o) for o in s.world.obstacles]},
        "robots": [
            {"start": list(r.start), "goal": list(r.goal), "radius": r.radius,
             "max_speed": r.max_speed, "heading": r.heading, "lidar": asdict(r.lidar)}
            for r in s.robots
        ],
        "sim": {"dt": s.dt, "time_limit": s.time_limit, "goal_tolerance": s.goal_tolerance,
                "stuck_steps": s.stuck_steps},
        "fahp": {"preference": pref, "method": s.method, "spread": s.spread},
        "planner": {"name": s.planner, "rule": s.rule, "d_min": s.d_min,
                    "interaction_range": s.interaction_range, "horizon": s.horizon},
        "noise": {"sigma": s.noise},
    }
