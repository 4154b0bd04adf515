"""Scenario schema: a plain dict (as read from YAML) validated into frozen, typed objects.

No file I/O here (see ``fahpnav.io``). Every parameter except the world, the robots' starts
and goals and their radius has a default that scales with the robot radius R, so the same
defaults serve a 20-pixel robot and a 1.1-metre one. The defaults live here only (the
constants below): ``from_dict`` and a ``Scenario`` built in Python fill the same ones.

====================  ==========================  ===========================================
key                   default                     why
====================  ==========================  ===========================================
robot.max_speed       2 R per second              one decision cycle moves R/2 at dt = 0.25
sim.dt                0.25 s                      decision cycle; step = max_speed * dt
robot.lidar.range     10 R                        games start early enough to give way gently
robot.lidar.rays      13 over [-pi/2, pi/2]       the paper's pi/12 resolution (section 4.1)
sim.goal_tolerance    0.1 R                       ~7 sigma of the 3% position noise
sim.time_limit        4 x longest straight run / max_speed + 200 dt
sim.stuck_steps       200 decision cycles         no progress of R/4 toward the goal in that
                                                  many cycles: the robot is reported stuck
robot.kinematics      holonomic                   as the paper simulates; unicycle: turn rate
                                                  and accelerations limited (sim/kinematics.py)
sim.substeps          4                           chords per cycle of a unicycle's arc
====================  ==========================  ===========================================

The ``planner:`` section names the planner and holds its parameters, checked by the
planner's own config (``fahpnav.planners``: the registry is a layer above); the ``fahp:``
section (preference, method, spread) is read as more planner parameters.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

import numpy as np
from scipy.spatial import cKDTree

from ..core.errors import did_you_mean
from .kinematics import SUBSTEPS, Kinematics, kinematics_dict, parse_kinematics
from .obstacles import Circle, Polygon, Rect
from .parsing import AUTO, MAX_NOISE, ScenarioError
from .parsing import is_auto as _auto
from .parsing import keys as _keys
from .parsing import num as _num
from .parsing import point as _point
from .world import World

__all__ = ["ScenarioError", "Scenario", "RobotSpec", "Lidar", "from_dict", "to_dict", "AUTO",
           "FAHP_SECTION"]

DT = 0.25                 # s, the decision cycle
SPEED_R = 2.0             # max speed in R per second: a step of R/2 per cycle at DT
LIDAR_RANGE_R = 10.0      # LiDAR range in R
LIDAR_RAYS = 13           # the paper: rays every pi/12 over [-pi/2, pi/2]
LIDAR_FOV = math.pi
D_MIN_R = 2.1             # centre distance the planners keep, in R
GOAL_TOL_R = 0.1          # arrival tolerance in R
STUCK_STEPS = 200         # cycles without R/4 of progress before a robot is reported stuck
TIME_LIMIT_FACTOR = 4.0   # time limit: this x the longest straight run at the slowest speed
TIME_LIMIT_EXTRA = 200    # ... plus this many cycles


@dataclass(frozen=True)
class Lidar:
    """``range`` (scenario units; AUTO: LIDAR_RANGE_R x the robot radius), ``rays`` over
    ``fov`` radians centred on the heading."""

    range: float = AUTO
    rays: int = LIDAR_RAYS
    fov: float = LIDAR_FOV


@dataclass(frozen=True)
class RobotSpec:
    """One robot: ``start`` and ``goal`` (x, y), ``radius`` R; ``max_speed`` (units per
    second; AUTO: SPEED_R x R), ``heading`` (radians; AUTO: facing the goal), ``lidar``
    (None: the default LiDAR with range LIDAR_RANGE_R x R), ``kinematics`` (holonomic by
    default; its AUTO limits scale with R: ``fahpnav.sim.kinematics``)."""

    start: tuple[float, float]
    goal: tuple[float, float]
    radius: float
    max_speed: float = AUTO
    heading: float = AUTO
    lidar: Lidar = field(default_factory=Lidar)
    kinematics: Kinematics = field(default_factory=Kinematics)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "start", (float(self.start[0]), float(self.start[1])))
        set_(self, "goal", (float(self.goal[0]), float(self.goal[1])))
        if not (math.isfinite(self.radius) and self.radius > 0):
            raise ScenarioError(f"robot radius must be a finite number > 0, got {self.radius!r}")
        if _auto(self.max_speed):
            set_(self, "max_speed", SPEED_R * self.radius)
        if _auto(self.heading):
            set_(self, "heading", math.atan2(self.goal[1] - self.start[1],
                                             self.goal[0] - self.start[0]))
        lidar = self.lidar
        if _auto(lidar.range):
            lidar = replace(lidar, range=LIDAR_RANGE_R * self.radius)
        set_(self, "lidar", lidar)
        set_(self, "kinematics", self.kinematics.resolve(self.radius))


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. Fields left AUTO are filled from the robots on construction
    (module docstring), so a Scenario made in Python runs like one loaded from YAML."""

    name: str
    world: World
    robots: tuple[RobotSpec, ...]
    description: str = ""
    dt: float = DT
    time_limit: float = AUTO
    goal_tolerance: float = AUTO
    stuck_steps: int = STUCK_STEPS
    substeps: int = SUBSTEPS
    planner: str = "fahp-cgt"
    planner_params: dict = field(default_factory=dict)   # the planner: section, as given
    fahp_params: dict = field(default_factory=dict)      # the fahp: section, as given
    noise: float = 0.0

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        robots = tuple(self.robots)
        if not robots:
            raise ScenarioError("a scenario needs at least one robot")
        set_(self, "robots", robots)
        rmax = max(r.radius for r in robots)
        if _auto(self.time_limit):
            straight = max(math.dist(r.start, r.goal) for r in robots)
            vmin = min(r.max_speed for r in robots)
            set_(self, "time_limit", TIME_LIMIT_FACTOR * straight / vmin
                 + TIME_LIMIT_EXTRA * self.dt)
        if _auto(self.goal_tolerance):
            set_(self, "goal_tolerance", GOAL_TOL_R * rmax)
        set_(self, "planner_params", dict(self.planner_params))
        set_(self, "fahp_params", dict(self.fahp_params))
        if isinstance(self.substeps, bool) or not isinstance(self.substeps, int) \
                or self.substeps < 1:
            raise ScenarioError(f"scenario substeps must be an integer >= 1, got "
                                f"{self.substeps!r}")
        for key in ("dt", "time_limit", "goal_tolerance"):
            v = getattr(self, key)
            if not (math.isfinite(v) and (v > 0 or (v == 0 and key == "goal_tolerance"))):
                raise ScenarioError(f"scenario {key} must be a finite number > 0, got {v!r}")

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
        """Each robot's step: the distance it covers in one decision cycle (max_speed x dt)."""
        return np.array([r.max_speed * self.dt for r in self.robots], dtype=float)

    def with_(self, **changes) -> Scenario:
        """A copy with scenario fields changed (``planner_params`` replaced whole)."""
        return replace(self, **changes)

    @property
    def params(self) -> dict:
        """The planner's parameters: the ``fahp:`` section's, then the ``planner:``
        section's (``planner:`` wins a key both give)."""
        return {**self.fahp_params, **self.planner_params}

    def with_kinematics(self, model: str) -> Scenario:
        """A copy whose every robot moves by ``model`` (holonomic or unicycle), with the
        limits it has."""
        return replace(self, robots=tuple(
            replace(r, kinematics=replace(r.kinematics, model=model)) for r in self.robots))

    def with_planner(self, name: str | None = None, **params) -> Scenario:
        """A copy with the planner renamed (if given) and ``params`` set on top of its
        parameters (checked when the planner is made)."""
        return replace(self, planner=self.planner if name is None else name,
                       planner_params={**self.planner_params, **params})

    def to_dict(self) -> dict:
        """The fully resolved scenario mapping (``to_dict``)."""
        return to_dict(self)


# --------------------------------------------------------------------------- parsing

_TOP = {"name", "description", "world", "robot", "robots", "sim", "fahp", "planner", "noise"}
_WORLD = {"bounds", "obstacles"}
_ROBOT = {"radius", "max_speed", "heading", "lidar", "kinematics"}
_ROBOT_ITEM = _ROBOT | {"start", "goal"}
_LIDAR = {"range", "rays", "fov"}
_SIM = {"dt", "time_limit", "goal_tolerance", "stuck_steps", "substeps"}
_FAHP = {"preference", "method", "spread"}
#: The keys of a scenario's ``fahp:`` section.
FAHP_SECTION = frozenset(_FAHP)
_NOISE = {"sigma"}



def check_noise(sigma, where: str = "noise") -> float:
    """``sigma`` as a float in [0, MAX_NOISE], else ``ScenarioError`` naming ``where``."""
    v = _num(sigma, where)
    if not 0 <= v <= MAX_NOISE:
        raise ScenarioError(f"{where}: expected a number in [0, {MAX_NOISE:g}] (0: the exact "
                            f"run; 0.03: the paper's 3%), got {v:g}")
    return v


def _obstacle(o, where):
    if not isinstance(o, dict) or len(o) != 1:
        raise ScenarioError(f"{where}: expected one of circle:, rect:, polygon:, got {o!r}")
    (kind, spec), = o.items()
    kinds = {"circle", "rect", "polygon"}
    if kind not in kinds:
        raise ScenarioError(f"{where}: unknown obstacle type {kind!r}; "
                            f"{did_you_mean(kind, sorted(kinds))}choose one of "
                            f"{', '.join(sorted(kinds))}")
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


def _check_placement(world: World, robots: list[RobotSpec], source: str) -> None:
    """Starts and goals inside the bounds and off the obstacles, starts not overlapping.

    Vectorised (fleets of thousands): all points in one clearance query, the start pairs
    through a cKDTree; the first problem in robot order (start before goal) is reported."""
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


def _close_pairs(a: np.ndarray, b: np.ndarray | None, radii: np.ndarray) -> list:
    """Pairs (i, j) with |a_i - b_j| < r_i + r_j (``b`` None: pairs within ``a``, i < j),
    in robot order; through a cKDTree, so thousands of robots cost milliseconds."""
    reach = 2 * float(radii.max())
    if b is None:
        pairs = cKDTree(a).query_pairs(reach, output_type="ndarray")
        pairs = np.sort(pairs, axis=1) if len(pairs) else np.empty((0, 2), dtype=int)
    else:
        hits = cKDTree(b).query_ball_point(a, reach)
        pairs = np.array([(i, j) for i, js in enumerate(hits) for j in js if i != j],
                         dtype=int).reshape(-1, 2)
    if not len(pairs):
        return []
    i, j = pairs[:, 0], pairs[:, 1]
    other = a if b is None else b
    bad = np.linalg.norm(a[i] - other[j], axis=1) < radii[i] + radii[j]
    return sorted(zip(i[bad].tolist(), j[bad].tolist(), strict=True))


def _check_goals(robots: list[RobotSpec], goal_tolerance: float, source: str) -> None:
    """Refuse goals no robot could ever reach because of another robot: the decision (the
    issue leaves it open) is an error, not a warning, since such a run can only end in a
    robot stuck or timed out.

    (a) Two goals closer than the two radii: the first robot home sits on the other's goal
    for good. (b) A robot that starts on its goal (within ``goal_tolerance``) and whose
    start is within the two radii of another robot's goal: it never moves, and the other
    circles forever. A swap (robot i's goal is robot j's start, and j drives away) is
    fine and is how the paper's Sim II is built. ``fahpnav generate`` never makes either
    (its goals keep ``d_min`` plus a margin apart, and every trip is long)."""
    if len(robots) < 2:
        return
    starts = np.array([r.start for r in robots])
    goals = np.array([r.goal for r in robots])
    radii = np.array([r.radius for r in robots])
    parked = np.linalg.norm(goals - starts, axis=1) <= goal_tolerance
    if parked.any():  # (b) first: its message says more than (a)'s, which mostly covers it
        for j, i in _close_pairs(starts, goals, radii):
            if parked[j]:
                raise ScenarioError(f"{source}: robots[{j}] starts on its own goal "
                                    f"{goals[j].tolist()} and on robots[{i}]'s goal "
                                    f"{goals[i].tolist()}: it never moves away, so "
                                    f"robots[{i}] could never arrive")
    for i, j in _close_pairs(goals, None, radii)[:1]:
        raise ScenarioError(f"{source}: robots[{i}] and robots[{j}] have goals "
                            f"{goals[i].tolist()} and {goals[j].tolist()} closer than their "
                            "two radii: whichever arrives first blocks the other for good")


def _parse_world(d: dict, source: str) -> World:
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
    return World(bounds, tuple(_obstacle(o, f"{source}: world.obstacles[{i}]")
                               for i, o in enumerate(obs)))


def _parse_robot(merged: dict, where: str) -> RobotSpec:
    for req in ("start", "goal", "radius"):
        if req not in merged:
            raise ScenarioError(f"{where}: missing {req!r} (set it here or under robot:)")
    start = _point(merged["start"], f"{where}.start")
    goal = _point(merged["goal"], f"{where}.goal")
    radius = _num(merged["radius"], f"{where}.radius", positive=True)
    speed = _num(merged.get("max_speed", SPEED_R * radius), f"{where}.max_speed",
                 positive=True)
    heading = _num(merged.get("heading", math.atan2(goal[1] - start[1], goal[0] - start[0])),
                   f"{where}.heading")
    lid = _keys(merged.get("lidar") or {}, _LIDAR, f"{where}.lidar")
    lidar = Lidar(
        range=_num(lid.get("range", LIDAR_RANGE_R * radius), f"{where}.lidar.range",
                   positive=True),
        rays=_num(lid.get("rays", LIDAR_RAYS), f"{where}.lidar.rays", positive=True,
                  integer=True),
        fov=_num(lid.get("fov", LIDAR_FOV), f"{where}.lidar.fov", positive=True),
    )
    if lidar.fov > 2 * math.pi:
        raise ScenarioError(f"{where}.lidar.fov: at most 2 pi, got {lidar.fov:g}")
    kin = parse_kinematics(merged.get("kinematics", "holonomic"), f"{where}.kinematics")
    return RobotSpec(start, goal, radius, speed, heading, lidar, kin)


def _parse_robots(d: dict, source: str) -> list[RobotSpec]:
    base = _keys(d.get("robot") or {}, _ROBOT, f"{source}: robot")
    if base:  # the defaults' own values are checked, and named, as robot.<key> (a bad
        # robot.radius read "robots[0].radius", a key the user never wrote); a radius stands
        # in where each robot gives its own (what depends on it is then each robot's)
        _parse_robot({"radius": 1.0, **base, "start": (0.0, 0.0), "goal": (1.0, 0.0)},
                     f"{source}: robot")
    items = d["robots"]
    if not isinstance(items, list) or not items:
        raise ScenarioError(f"{source}: robots: expected a non-empty list")
    return [_parse_robot(_merge(base, _keys(item, _ROBOT_ITEM, f"{source}: robots[{i}]")),
                         f"{source}: robots[{i}]") for i, item in enumerate(items)]


def _merge(base: dict, item: dict) -> dict:
    """A robot's keys over the ``robot:`` defaults; a ``kinematics`` mapping given in both
    is merged key by key (a robot that sets one limit keeps the fleet's model)."""
    out = {**base, **item}
    kb, ki = base.get("kinematics"), item.get("kinematics")
    if ki is not None and kb is not None:
        kb = {"model": kb} if isinstance(kb, str) else kb
        ki = {"model": ki} if isinstance(ki, str) else ki
        if isinstance(kb, dict) and isinstance(ki, dict):
            out["kinematics"] = {**kb, **ki}
    return out


def _parse_sim(d: dict, source: str, robots: list[RobotSpec]) -> dict:
    sim = _keys(d.get("sim") or {}, _SIM, f"{source}: sim")
    dt = _num(sim.get("dt", DT), f"{source}: sim.dt", positive=True)
    rmax = max(r.radius for r in robots)
    straight = max(math.dist(r.start, r.goal) for r in robots)
    vmin = min(r.max_speed for r in robots)
    limit = TIME_LIMIT_FACTOR * straight / vmin + TIME_LIMIT_EXTRA * dt
    return {
        "dt": dt,
        "time_limit": _num(sim.get("time_limit", limit), f"{source}: sim.time_limit",
                           positive=True),
        "goal_tolerance": _num(sim.get("goal_tolerance", GOAL_TOL_R * rmax),
                               f"{source}: sim.goal_tolerance", positive=True),
        "stuck_steps": _num(sim.get("stuck_steps", STUCK_STEPS), f"{source}: sim.stuck_steps",
                            positive=True, integer=True),
        "substeps": _num(sim.get("substeps", SUBSTEPS), f"{source}: sim.substeps",
                         positive=True, integer=True),
    }


def _parse_planner(d: dict, source: str) -> dict:
    """The planner's name and its parameters as given (``planner:`` then ``fahp:``); the
    planner's config checks them."""
    pl = d.get("planner") or {}
    if not isinstance(pl, dict):
        raise ScenarioError(f"{source}: planner: expected a mapping, got {type(pl).__name__}")
    name = pl.get("name", "fahp-cgt")
    if not isinstance(name, str):
        raise ScenarioError(f"{source}: planner.name: expected a planner name, got {name!r}")
    params = {str(k): v for k, v in pl.items() if k != "name"}
    fz = dict(_keys(d.get("fahp") or {}, _FAHP, f"{source}: fahp"))
    for k in fz:
        if k in params:
            raise ScenarioError(f"{source}: {k} is given under both planner: and fahp:")
    return {"planner": name, "planner_params": params, "fahp_params": fz}


def from_dict(d: dict, source: str = "scenario") -> Scenario:
    """Validate a scenario mapping into a ``Scenario``; errors name ``source`` and the key.

    The planner's name and parameters are not checked here (the registry is a higher
    layer): ``fahpnav.io.parse_scenario`` does both."""
    _keys(d, _TOP, source)
    for req in ("world", "robots"):
        if req not in d:
            raise ScenarioError(f"{source}: missing required key {req!r}")
    world = _parse_world(d, source)
    robots = _parse_robots(d, source)
    _check_placement(world, robots, source)
    sim = _parse_sim(d, source, robots)
    _check_goals(robots, sim["goal_tolerance"], source)
    noise = _keys(d.get("noise") or {}, _NOISE, f"{source}: noise")
    sigma = check_noise(noise.get("sigma", 0.0), f"{source}: noise.sigma")
    return Scenario(name=str(d.get("name", "scenario")), world=world, robots=tuple(robots),
                    description=str(d.get("description", "")), **sim,
                    **_parse_planner(d, source), noise=sigma)


def _obstacle_dict(o) -> dict:
    if isinstance(o, Circle):
        return {"circle": {"center": list(o.center), "radius": o.radius}}
    if isinstance(o, Rect):
        return {"rect": {"min": list(o.min), "max": list(o.max)}}
    return {"polygon": [list(p) for p in o.vertices]}


def _plain(v):
    """Tuples as lists, recursively (YAML and JSON both read them back as lists)."""
    if isinstance(v, list | tuple):
        return [_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    return v


def to_dict(s: Scenario) -> dict:
    """The resolved scenario: loadable again by ``from_dict`` to the same ``Scenario``. The
    planner's parameters are as given (its own config resolves them: a run's result.json
    echoes that)."""
    return {
        "name": s.name,
        "description": s.description,
        "world": {"bounds": list(s.world.bounds),
                  "obstacles": [_obstacle_dict(o) for o in s.world.obstacles]},
        "robots": [
            {"start": list(r.start), "goal": list(r.goal), "radius": r.radius,
             "max_speed": r.max_speed, "heading": r.heading, "lidar": asdict(r.lidar),
             "kinematics": kinematics_dict(r.kinematics)}
            for r in s.robots
        ],
        "sim": {"dt": s.dt, "time_limit": s.time_limit, "goal_tolerance": s.goal_tolerance,
                "stuck_steps": s.stuck_steps, "substeps": s.substeps},
        **({"fahp": _plain(s.fahp_params)} if s.fahp_params else {}),
        "planner": {"name": s.planner, **_plain(s.planner_params)},
        "noise": {"sigma": s.noise},
    }
