"""What a run produced: ``SimResult``, pure data (no timings: those are the ``Timing`` kept
beside it by ``fahpnav.sim.engine.Simulation``), with the per-robot and summary figures."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .scenario import Scenario

__all__ = ["SimResult", "safety_score"]


def _f(x) -> float | None:
    """A float for JSON: None for nan/inf (never a silent 0)."""
    x = float(x)
    return x if math.isfinite(x) else None


def safety_score(edge_clearance, radius):
    """Safety score 0-100 at an instant: 100 x min(1, edge clearance / (2 R)).

    100 while at least a robot diameter of free space separates the robot's edge from the
    nearest obstacle or wall, falling linearly to 0 on contact. The paper gives no formula;
    this one is ours. A path's score is the mean over its decision cycles.
    """
    span = 2.0 * np.asarray(radius, dtype=float)
    return 100.0 * np.clip(np.asarray(edge_clearance) / span, 0.0, 1.0)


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

    def summary(self) -> dict:
        s = self.scenario
        straight_time = float(np.max(self.straight_line / np.array(
            [r.max_speed for r in s.robots])))
        deepest = max([c["depth"] for c in self.collisions + self.obstacle_collisions],
                      default=0.0)
        return {
            "robots": s.n,
            "arrived": int(self.arrived.sum()),
            "success": self.success,
            "collisions": len({tuple(c["robots"]) for c in self.collisions}),
            "collision_events": len(self.collisions),
            "obstacle_collisions": len(self.obstacle_collisions),
            "deepest_overlap": deepest,
            "min_separation": _f(np.min(self.min_separation)) if s.n > 1 else None,
            "mean_increase_pct": float(np.mean(self.increase_pct)),
            "mean_path_length": float(np.mean(self.path_length)),
            "mean_safety_score": float(np.mean(self.safety)),
            "makespan": _f(self.makespan),
            "makespan_ratio": _f(self.makespan / straight_time) if straight_time > 0 else None,
            "stuck": [int(i) for i in np.flatnonzero(self.stuck)],
            "timed_out": [int(i) for i in np.flatnonzero(~self.arrived & ~self.stuck)],
            "steps": self.steps,
        }

    def parameters(self) -> dict:
        """The scenario as run, the planner's section being its resolved config in full."""
        d = self.scenario.to_dict()
        if self.planner_config:  # every parameter, fahp: ones included
            d.pop("fahp", None)
            d["planner"] = {"name": self.planner, **self.planner_config}
        return d

    def to_dict(self) -> dict:
        """Every number of the run, JSON-ready (the run's ``result.json`` adds timings)."""
        return {
            "scenario": self.scenario.name,
            "planner": self.planner,
            "seed": self.seed,
            "noise": self.noise,
            "parameters": self.parameters(),
            "robots": self.robot_dicts(),
            "summary": self.summary(),
            "collisions": self.collisions,
            "obstacle_collisions": self.obstacle_collisions,
            "stats": dict(self.extras),
        }
