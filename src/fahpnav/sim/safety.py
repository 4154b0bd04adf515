"""The safety record: every step, on the true state and continuously over the step, every
robot against every obstacle and wall (swept disk) and every pair of robots (closest
approach of two linearly moving disks). Any overlap is recorded with its depth; nothing is
rounded away."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .result import safety_score
from .scenario import Scenario

__all__ = ["SafetyMonitor", "COLLISION_TOL", "pair_min_distance"]

#: Overlap depths below this fraction of R are float rounding of a touching contact, not a
#: collision (2R apart exactly is allowed: the disks touch, they do not overlap).
COLLISION_TOL = 1e-9


def pair_min_distance(p0, p1, i, j):
    """Closest approach (distance, time in [0, 1]) of pairs (i, j) moving linearly
    p0 -> p1 over the step."""
    d0 = p0[i] - p0[j]
    v = (p1[i] - p0[i]) - (p1[j] - p0[j])
    vv = np.einsum("ij,ij->i", v, v)
    t = np.clip(np.divide(-np.einsum("ij,ij->i", d0, v), vv, out=np.zeros_like(vv),
                          where=vv > 0), 0.0, 1.0)
    return np.linalg.norm(d0 + t[:, None] * v, axis=1), t


class SafetyMonitor:
    """Accumulates clearances, separations, safety scores and overlap events of one run."""

    def __init__(self, scenario: Scenario):
        s = scenario
        n = s.n
        self.s, self.radii = s, s.radii()
        steps = s.steps()
        # robot pairs closer than this at the start of a step can meet within it
        self.reach = 2 * self.radii.max() + 2 * steps.max()
        # obstacle clearances are exact up to this (the safety score saturates at 2 R)
        self.reach_obstacles = max(max(r.lidar.range for r in s.robots),
                                   2 * self.radii.max()) + self.radii.max()
        self.min_clear = np.full(n, np.inf)
        self.min_sep = np.full(n, np.inf)
        self.safety_sum = np.zeros(n)
        self.safety_cnt = np.zeros(n)
        self.collisions: list[dict] = []
        self.obstacle_collisions: list[dict] = []

    def check(self, k: int, pos: np.ndarray, new: np.ndarray, active: np.ndarray) -> None:
        """Check the move of cycle ``k`` (``pos`` -> ``new``, true positions)."""
        s, radii = self.s, self.radii
        seg = s.world.segment_clearance(pos, new, self.reach_obstacles)
        edge = seg - radii
        self.min_clear = np.minimum(self.min_clear, edge)
        for i in np.flatnonzero(edge < -COLLISION_TOL * radii):
            self.obstacle_collisions.append({"t": (k + 1) * s.dt, "robot": int(i),
                                             "depth": float(-edge[i])})
        sc = safety_score(np.maximum(edge, 0.0), radii)
        self.safety_sum[active] += sc[active]
        self.safety_cnt[active] += 1
        if s.n < 2:
            return
        pairs = cKDTree(pos).query_pairs(self.reach, output_type="ndarray")
        if not len(pairs):
            return
        i, j = pairs[:, 0], pairs[:, 1]
        dmin, tmin = pair_min_distance(pos, new, i, j)
        np.minimum.at(self.min_sep, i, dmin)
        np.minimum.at(self.min_sep, j, dmin)
        depth = radii[i] + radii[j] - dmin
        for a, b, dep, tt in zip(i, j, depth, tmin, strict=True):
            if dep > COLLISION_TOL * max(radii[a], radii[b]):
                self.collisions.append({"t": (k + tt) * s.dt, "robots": [int(a), int(b)],
                                        "depth": float(dep)})

    def safety(self) -> np.ndarray:
        """Each robot's mean safety score over its driving cycles (100 if it never drove)."""
        return np.where(self.safety_cnt > 0,
                        self.safety_sum / np.maximum(self.safety_cnt, 1), 100.0)
