"""What a run produced: ``SimResult``, pure data (no timings: those are the ``Timing`` kept
beside it by ``fahpnav.sim.engine.Simulation``), with the per-robot and summary figures."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from ..core.geometry import wrap_angle
from .scenario import Scenario

__all__ = ["SimResult", "safety_score"]


def _f(x) -> float | None:
    """A float for JSON: None for nan/inf (never a silent 0)."""
    x = float(x)
    return x if math.isfinite(x) else None


def _mean(values) -> float | None:
    """The mean, or None for no values (never a silent 0)."""
    v = np.asarray(values, float)
    return float(v.mean()) if v.size else None


def safety_score(edge_clearance, radius):
    """Safety score 0-100 at an instant: 100 x min(1, edge clearance / (2 R)).

    100 while at least a robot diameter of free space separates the robot's edge from the
    nearest obstacle or wall, falling linearly to 0 on contact. The paper gives no formula;
    this one is ours. A path's score is the mean over its decision cycles.
    """
    span = 2.0 * np.asarray(radius, dtype=float)
    # np.clip's values (NaN stays NaN; a -0.0 comes out 0.0, which no sum or comparison
    # tells apart) without its dispatch, a sixth of the simulator's safety record on a
    # few robots (tests/test_sim.py)
    ratio = np.asarray(edge_clearance) / span
    return 100.0 * np.minimum(np.maximum(ratio, 0.0), 1.0)


@dataclass
class SimResult:
    """One run: true trajectories, who arrived when, path lengths and the safety record
    (every robot-robot and robot-obstacle overlap, with its depth). Lengths in the
    scenario's units, times in seconds."""

    scenario: Scenario
    planner: str
    seed: int | None
    noise: float
    trajectories: np.ndarray           # (T+1, N, 2) true positions
    arrived: np.ndarray                # (N,) bool
    arrival_time: np.ndarray           # (N,) nan if not arrived
    stuck: np.ndarray                  # (N,) bool
    path_length: np.ndarray            # (N,)
    min_clearance: np.ndarray          # (N,) edge to edge, to any obstacle or wall
    min_separation: np.ndarray         # (N,) centre distance to any other robot (inf if none)
    safety: np.ndarray                 # (N,) 0-100
    collisions: list = field(default_factory=list)            # robot-robot events
    obstacle_collisions: list = field(default_factory=list)   # robot-obstacle events
    steps: int = 0
    extras: dict = field(default_factory=dict)
    game_log: list = field(default_factory=list)       # (cycle, robots in one game)
    planner_config: dict = field(default_factory=dict)  # the planner's resolved config
    min_time_to_collision: float = math.inf  # s, least over the run (safety.TTC_HORIZON)
    headings: np.ndarray | None = None  # (T+1, N) true headings, radians (None: not kept)

    @property
    def straight_line(self) -> np.ndarray:
        return np.linalg.norm(self.scenario.goals() - self.scenario.starts(), axis=1)

    @property
    def increase_pct(self) -> np.ndarray:
        s = self.straight_line
        return np.where(s > 0, 100.0 * (self.path_length - s) / np.where(s > 0, s, 1), 0.0)

    @property
    def makespan(self) -> float:
        return float(np.nanmax(self.arrival_time)) if self.arrived.all() else math.nan

    @property
    def success(self) -> bool:
        return bool(self.arrived.all() and not self.collisions and not self.obstacle_collisions)

    def robot_dicts(self) -> list[dict]:
        s = self.scenario
        out = []
        for i, r in enumerate(s.robots):
            out.append({
                "id": i,
                "start": list(r.start),
                "goal": list(r.goal),
                "arrived": bool(self.arrived[i]),
                "arrival_time": _f(self.arrival_time[i]),
                "stuck": bool(self.stuck[i]),
                "path_length": float(self.path_length[i]),
                "straight_line": float(self.straight_line[i]),
                "increase_pct": float(self.increase_pct[i]),
                "min_clearance": _f(self.min_clearance[i]),
                "min_separation": _f(self.min_separation[i]),
                "safety_score": float(self.safety[i]),
            })
        return out

    @property
    def collided(self) -> np.ndarray:
        """(N,) bool: the robot was in at least one overlap (with a robot or an obstacle)."""
        out = np.zeros(self.scenario.n, bool)
        for c in self.collisions:
            out[c["robots"]] = True
        for c in self.obstacle_collisions:
            out[c["robot"]] = True
        return out

    def summary(self) -> dict:
        """The run's figures. Path figures (increase, length, SPL's ratio, extra time) are
        over the robots that arrived only (None when none did; ``arrived`` says how many):
        a robot that never arrives is never averaged into a path figure. Rates are per
        robot: success = arrived with no overlap; collision = in at least one overlap;
        timeout = neither arrived nor reported stuck."""
        s = self.scenario
        n = s.n
        speed = np.array([r.max_speed for r in s.robots])
        straight_time = float(np.max(self.straight_line / speed))
        deepest = max([c["depth"] for c in self.collisions + self.obstacle_collisions],
                      default=0.0)
        arr = self.arrived
        ok = arr & ~self.collided
        extra = (self.arrival_time - self.straight_line / speed)[arr]
        # SPL: straight / max(path, straight) per robot home clean; 1 for one that starts
        # on its goal (its shortest path, 0, is what it drove), not 0 / 0
        longest = np.maximum(self.path_length, self.straight_line)
        spl = np.where(ok, np.divide(self.straight_line, longest, out=np.ones(n),
                                     where=longest > 0), 0.0)
        timeout = ~arr & ~self.stuck
        return {
            "robots": n,
            "arrived": int(arr.sum()),
            "success": self.success,
            "success_rate": float(ok.mean()),
            "collision_rate": float(self.collided.mean()),
            "timeout_rate": float(timeout.mean()),
            "stuck_rate": float(self.stuck.mean()),
            "collisions": len({tuple(c["robots"]) for c in self.collisions}),
            "collision_events": len(self.collisions),
            "obstacle_collisions": len(self.obstacle_collisions),
            "deepest_overlap": deepest,
            "min_separation": _f(np.min(self.min_separation)) if n > 1 else None,
            "min_time_to_collision": _f(self.min_time_to_collision),
            "mean_increase_pct": _mean(self.increase_pct[arr]),
            "mean_path_length": _mean(self.path_length[arr]),
            "mean_safety_score": float(np.mean(self.safety)),
            "spl": float(spl.mean()),
            "extra_time_mean": _mean(extra),
            "extra_time_p90": float(np.percentile(extra, 90)) if len(extra) else None,
            "jerk": _mean(self._jerk()),
            "total_rotation": float(np.mean(self._rotation())),
            "makespan": _f(self.makespan),
            "makespan_ratio": _f(self.makespan / straight_time) if straight_time > 0 else None,
            "stuck": [int(i) for i in np.flatnonzero(self.stuck)],
            "timed_out": [int(i) for i in np.flatnonzero(timeout)],
            "steps": self.steps,
        }

    def _driving(self) -> np.ndarray:
        """(N,) the cycles each robot drove: up to its last move."""
        step = np.linalg.norm(np.diff(self.trajectories, axis=0), axis=2) > 0  # (T, N)
        last = np.where(step.any(axis=0), step.shape[0] - np.argmax(step[::-1], axis=0), 0)
        return last

    def _jerk(self) -> np.ndarray:
        """Per robot that drove 4 cycles or more: mean squared jerk (third difference of the
        true positions over dt^3) over the cycles it drove, in (units / s^3)^2."""
        p, dt = self.trajectories, self.scenario.dt
        if len(p) < 4:
            return np.zeros(0)
        j = (p[3:] - 3 * p[2:-1] + 3 * p[1:-2] - p[:-3]) / dt ** 3  # (T-2, N, 2)
        j2 = (j * j).sum(axis=2)
        last = self._driving()
        k = np.arange(len(j2))[:, None]
        use = k < (last - 2)[None, :]  # third differences within the driving cycles
        has = use.any(axis=0)
        return (np.where(use, j2, 0.0).sum(axis=0)[has] / use.sum(axis=0)[has])

    def _rotation(self) -> np.ndarray:
        """Per robot: the total turning of its direction of motion, radians (turns in place
        do not move it and are not counted)."""
        d = np.diff(self.trajectories, axis=0)  # (T, N, 2)
        out = np.zeros(self.scenario.n)
        for i in range(self.scenario.n):
            v = d[:, i][np.hypot(d[:, i, 0], d[:, i, 1]) > 0]
            if len(v) > 1:
                a = np.arctan2(v[:, 1], v[:, 0])
                out[i] = np.abs(wrap_angle(np.diff(a))).sum()
        return out

    def parameters(self) -> dict:
        """The scenario as run, the planner's section being its resolved config in full."""
        d = self.scenario.to_dict()
        if self.planner_config:  # every parameter, fahp: ones included
            d.pop("fahp", None)
            d["planner"] = {"name": self.planner, **self.planner_config}
        return d

    def kinematics(self) -> dict:
        """The robots' motion models: ``{model: {limits: count}}`` (one entry per distinct
        set of limits; holonomic robots list none)."""
        from .kinematics import kinematics_dict

        out: dict = {}
        for r in self.scenario.robots:
            k = kinematics_dict(r.kinematics)
            model = k.pop("model")
            key = json.dumps(k if model != "holonomic" else {}, sort_keys=True)
            out.setdefault(model, {})
            out[model][key] = out[model].get(key, 0) + 1
        return {m: [{"limits": json.loads(k), "robots": c} for k, c in v.items()]
                for m, v in out.items()}

    def to_dict(self) -> dict:
        """Every number of the run, JSON-ready (the run's ``result.json`` adds timings)."""
        return {
            "scenario": self.scenario.name,
            "planner": self.planner,
            "seed": self.seed,
            "noise": self.noise,
            "kinematics": self.kinematics(),
            "parameters": self.parameters(),
            "robots": self.robot_dicts(),
            "summary": self.summary(),
            "collisions": self.collisions,
            "obstacle_collisions": self.obstacle_collisions,
            "stats": dict(self.extras),
        }
