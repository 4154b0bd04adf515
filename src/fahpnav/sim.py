"""The simulation loop: decide from one snapshot, then move all; check safety continuously.

Each decision cycle (``dt``): the simulator draws every active robot's position estimate
(noise per SPEC section 2), asks the planner for one displacement per robot from that one
snapshot, caps each at ``max_speed * dt``, and moves all robots at once in straight lines.
During the move it checks, in closed form on the *true* state, every robot against every
obstacle and wall (swept disk) and every pair of robots (closest approach of two linearly
moving disks). Any overlap is recorded with its depth; nothing is rounded away.

A robot arrives when it is within ``goal_tolerance`` of its goal and is then parked (an
obstacle for the others). Clearances to obstacles are computed exactly up to the LiDAR
range (``min_clearance`` beyond it reads "at least the range"; walls are always exact), so
a large map costs only the obstacles near each robot. A robot that has not come ``R/4``
closer to its goal in ``stuck_steps`` cycles is reported stuck and parked. The run ends
when no robot is active or at ``time_limit``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from .scenario import Scenario
from .sensing import noisy_positions

__all__ = ["State", "SimResult", "simulate", "COLLISION_TOL", "safety_score"]

#: Overlap depths below this fraction of R are float rounding of a touching contact, not a
#: collision (2R apart exactly is allowed: the disks touch, they do not overlap).
COLLISION_TOL = 1e-9


@dataclass
class State:
    """What the planner sees at one decision cycle (arrays over all N robots)."""

    t: float
    k: int
    est: np.ndarray          # (N, 2) noisy position estimates (exact without noise)
    headings: np.ndarray     # (N,)
    active: np.ndarray       # (N,) bool: still driving
    true: np.ndarray         # (N, 2) true positions: for baselines that need the true state
    sigma: float = 0.0       # sensing noise of this run (range readings x (1 + N(0, s^2)))


@dataclass
class SimResult:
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
    wall_s: float = 0.0
    plan_s: float = 0.0
    extras: dict = field(default_factory=dict)
    game_log: list = field(default_factory=list)       # (cycle, robots in one game)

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
            "wall_s": self.wall_s,
            "us_per_robot_step": 1e6 * self.plan_s / max(1, self.steps * s.n),
        }

    def to_dict(self) -> dict:
        from .scenario import to_dict as scenario_dict

        return {
            "scenario": self.scenario.name,
            "planner": self.planner,
            "seed": self.seed,
            "noise": self.noise,
            "parameters": scenario_dict(self.scenario),
            "robots": self.robot_dicts(),
            "summary": self.summary(),
            "collisions": self.collisions,
            "obstacle_collisions": self.obstacle_collisions,
            "stats": dict(self.extras),
        }

    @property
    def success(self) -> bool:
        return bool(self.arrived.all() and not self.collisions and not self.obstacle_collisions)


def safety_score(edge_clearance, radius):
    """Safety score 0-100 at an instant: 100 x min(1, edge clearance / (2 R)).

    100 while at least a robot diameter of free space separates the robot's edge from the
    nearest obstacle or wall, falling linearly to 0 on contact. The paper gives no formula;
    this one is ours. A path's score is the mean over its decision cycles.
    """
    span = 2.0 * np.asarray(radius, dtype=float)
    return 100.0 * np.clip(np.asarray(edge_clearance) / span, 0.0, 1.0)


def _f(x):
    """A float for JSON: None for nan/inf (never a silent 0)."""
    x = float(x)
    return x if math.isfinite(x) else None


def _pair_min_distance(p0, p1, i, j):
    """Closest approach of pairs (i, j) moving linearly p0 -> p1 over the step."""
    d0 = p0[i] - p0[j]
    v = (p1[i] - p0[i]) - (p1[j] - p0[j])
    vv = np.einsum("ij,ij->i", v, v)
    t = np.clip(np.divide(-np.einsum("ij,ij->i", d0, v), vv, out=np.zeros_like(vv),
                          where=vv > 0), 0.0, 1.0)
    return np.linalg.norm(d0 + t[:, None] * v, axis=1), t


def simulate(scenario: Scenario, planner, *, seed: int | None = None,
             noise: float | None = None, progress=None) -> SimResult:
    """Run ``planner`` on ``scenario``; ``noise`` overrides the scenario's sigma.

    The same seed gives the same run, bit for bit: all randomness comes from
    ``numpy.random.default_rng(seed)``.
    """
    sigma = scenario.noise if noise is None else float(noise)
    rng = np.random.default_rng(seed)
    n = scenario.n
    radii = scenario.radii()
    steps = scenario.steps()
    goals = scenario.goals()
    pos = scenario.starts().copy()
    headings = np.array([r.heading for r in scenario.robots], dtype=float)
    active = np.ones(n, dtype=bool)
    arrived = np.zeros(n, dtype=bool)
    stuck = np.zeros(n, dtype=bool)
    arrival = np.full(n, np.nan)
    length = np.zeros(n)
    min_clear = np.full(n, np.inf)
    min_sep = np.full(n, np.inf)
    safety_sum = np.zeros(n)
    safety_cnt = np.zeros(n)
    best = np.linalg.norm(goals - pos, axis=1)
    best_k = np.zeros(n, dtype=int)
    traj = [pos.copy()]
    collisions: list = []
    obstacle_collisions: list = []
    planner.reset(scenario)
    tol = scenario.goal_tolerance
    reach = 2 * radii.max() + 2 * steps.max()
    # obstacle clearances are exact up to this (the safety score saturates at 2 R)
    reach_obstacles = max(max(r.lidar.range for r in scenario.robots), 2 * radii.max()) \
        + radii.max()
    max_steps = int(math.ceil(scenario.time_limit / scenario.dt))
    t0 = time.perf_counter()
    plan_s = 0.0
    k = 0
    at_goal = np.linalg.norm(goals - pos, axis=1) <= tol
    arrived[at_goal], active[at_goal], arrival[at_goal] = True, False, 0.0
    while active.any() and k < max_steps:
        est = noisy_positions(pos, steps, sigma, rng)
        state = State(k * scenario.dt, k, est, headings.copy(), active.copy(), pos.copy(),
                      sigma)
        tp = time.perf_counter()
        out = planner.plan(state, rng)
        disp, turned = out if isinstance(out, tuple) else (out, None)
        disp = np.array(disp, dtype=float)
        plan_s += time.perf_counter() - tp
        disp[~active] = 0.0
        norm = np.linalg.norm(disp, axis=1)
        over = norm > steps
        disp[over] *= (steps[over] / norm[over])[:, None]
        new = pos + disp

        # robot vs static world: swept disk, true state
        seg = scenario.world.segment_clearance(pos, new, reach_obstacles)
        edge = seg - radii
        min_clear = np.minimum(min_clear, edge)
        for i in np.flatnonzero(edge < -COLLISION_TOL * radii):
            obstacle_collisions.append({"t": (k + 1) * scenario.dt, "robot": int(i),
                                        "depth": float(-edge[i])})
        sc = safety_score(np.maximum(edge, 0.0), radii)
        safety_sum[active] += sc[active]
        safety_cnt[active] += 1

        # robot vs robot: closest approach of every pair that can meet within the step
        if n > 1:
            pairs = cKDTree(pos).query_pairs(reach, output_type="ndarray")
            if len(pairs):
                i, j = pairs[:, 0], pairs[:, 1]
                dmin, tmin = _pair_min_distance(pos, new, i, j)
                np.minimum.at(min_sep, i, dmin)
                np.minimum.at(min_sep, j, dmin)
                depth = radii[i] + radii[j] - dmin
                for a, b, dep, tt in zip(i, j, depth, tmin, strict=True):
                    if dep > COLLISION_TOL * max(radii[a], radii[b]):
                        collisions.append({"t": (k + tt) * scenario.dt, "robots": [int(a),
                                           int(b)], "depth": float(dep)})

        if turned is not None:  # in-place rotation of robots that hold
            headings = np.where(active, np.asarray(turned, dtype=float), headings)
        moved = norm > 0
        headings[moved] = np.arctan2(disp[moved, 1], disp[moved, 0])
        length += np.linalg.norm(disp, axis=1)
        pos = new
        k += 1
        traj.append(pos.copy())
        dist = np.linalg.norm(goals - pos, axis=1)
        done = active & (dist <= tol)
        arrived[done] = True
        arrival[done] = k * scenario.dt
        active &= ~done
        better = dist < best - 0.25 * radii
        best[better] = dist[better]
        best_k[better] = k
        newly_stuck = active & (k - best_k >= scenario.stuck_steps)
        stuck |= newly_stuck
        active &= ~newly_stuck
        if progress is not None:
            progress(k, max_steps)
    safety = np.where(safety_cnt > 0, safety_sum / np.maximum(safety_cnt, 1), 100.0)
    return SimResult(
        scenario=scenario, planner=getattr(planner, "name", type(planner).__name__),
        seed=seed, noise=sigma, trajectories=np.array(traj), arrived=arrived,
        arrival_time=arrival, stuck=stuck, path_length=length, min_clearance=min_clear,
        min_separation=min_sep, safety=safety, collisions=collisions,
        obstacle_collisions=obstacle_collisions, steps=k, wall_s=time.perf_counter() - t0,
        plan_s=plan_s, extras=dict(getattr(planner, "stats", {}) or {}),
        game_log=list(getattr(planner, "game_log", [])),
    )
