"""The safety record: every step, on the true state and continuously over the step, every
robot against every obstacle and wall (swept disk) and every pair of robots (closest
approach of two linearly moving disks). Any overlap is recorded with its depth; nothing is
rounded away."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .pair_kernels import ALL_PAIRS, pairs_all, pairs_given
from .result import safety_score
from .scenario import Scenario

__all__ = ["SafetyMonitor", "COLLISION_TOL", "TTC_HORIZON"]

#: Overlap depths below this fraction of R are float rounding of a touching contact, not a
#: collision (2R apart exactly is allowed: the disks touch, they do not overlap).
COLLISION_TOL = 1e-9


#: Times to collision beyond this (s) are not looked for: the metric reports the least one
#: below it (CrowdNav and SocNavBench report it for imminent encounters only).
TTC_HORIZON = 5.0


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
        self.min_ttc = np.inf
        # pairs within this can come into contact within TTC_HORIZON at full speed
        vmax = max(r.max_speed for r in s.robots)
        self.reach_ttc = 2 * self.radii.max() + 2 * vmax * TTC_HORIZON
        self.all_pairs = ALL_PAIRS  # fleets up to this size: the compiled all-pairs loop
        # pairs looked at: within either reach at the start of a cycle (the tree's query);
        # the squares as the pair test compares them (``pair_kernels.pairs_all``)
        self.reach_pairs = max(self.reach, self.reach_ttc)
        self.reach_pairs2, self.reach2 = self.reach_pairs * self.reach_pairs, self.reach ** 2
        self.overlap = -COLLISION_TOL * self.radii  # an edge clearance below: an overlap

    def check(self, k: int, pos: np.ndarray, new: np.ndarray, active: np.ndarray) -> None:
        """Check the move of cycle ``k`` (``pos`` -> ``new``, true positions)."""
        self.check_path(k, np.stack([pos, new]), active)

    def check_path(self, k: int, path: np.ndarray, active: np.ndarray) -> None:
        """Check the move of cycle ``k`` along ``path`` (m + 1, N, 2): true positions at
        m + 1 equally spaced instants of the cycle, each robot moving linearly between
        them (a unicycle's chords). A pair that overlaps on several chords of one cycle is
        one event, at its deepest."""
        s, radii = self.s, self.radii
        m, pos = len(path) - 1, path[0]
        chords = [s.world.segment_clearance(path[q], path[q + 1], self.reach_obstacles)
                  for q in range(m)]
        edge = (chords[0] if m == 1 else np.min(chords, axis=0)) - radii
        self.min_clear = np.minimum(self.min_clear, edge)
        hit = edge < self.overlap
        if hit.any():
            for i in np.flatnonzero(hit):
                self.obstacle_collisions.append({"t": (k + 1) * s.dt, "robot": int(i),
                                                 "depth": float(-edge[i])})
        sc = safety_score(np.maximum(edge, 0.0), radii)
        if active.all():  # the same sums, without the masked copies
            self.safety_sum += sc
            self.safety_cnt += 1
        else:
            self.safety_sum[active] += sc[active]
            self.safety_cnt[active] += 1
        if s.n < 2:
            return
        if s.n <= self.all_pairs:  # compiled, every pair: the same record (tested)
            ttc, events = pairs_all(path, radii, active, self.reach_pairs2, self.reach2,
                                    s.dt / m, self.min_sep, COLLISION_TOL)
            self._record(k, m, ttc, events)
            return
        # the reach covers the whole cycle's motion (two steps): one query for all chords
        pairs = cKDTree(pos).query_pairs(self.reach_pairs, output_type="ndarray")
        if not len(pairs):
            return
        # in (i, j) order, as the compiled loop: the events of a cycle in a fixed order
        pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
        self._record(k, m, *pairs_given(path, radii, active, self.reach2, s.dt / m,
                                        self.min_sep, COLLISION_TOL, pairs[:, 0].copy(),
                                        pairs[:, 1].copy()))

    def _record(self, k, m, ttc, events) -> None:
        """Cycle k's least time to collision and overlaps (i, j, chord time, depth)."""
        self.min_ttc = min(self.min_ttc, ttc)
        for a, b, t, d in events:
            self.collisions.append({"t": (k + t / m) * self.s.dt, "robots": [int(a), int(b)],
                                    "depth": float(d)})

    def safety(self) -> np.ndarray:
        """Each robot's mean safety score over its driving cycles (100 if it never drove)."""
        return np.where(self.safety_cnt > 0,
                        self.safety_sum / np.maximum(self.safety_cnt, 1), 100.0)
