"""Robots parked at their goals (or as stuck) as obstacles of the route layer.

numpy/scipy (k-d trees, ``core.spatial.near_pairs``). The roadmap (``route.Roadmap``) knows
only the static map; a robot parked in a gap closes it. Without this a robot whose route
runs through such a gap drives there, is re-planned round, string-pulls back to the
free-looking gap, and so on for ever (the 100-robot random swap of seed 1, docs/crowds.md).
The roadmap has no vertices round a parked robot, so only robots that have stalled
(``aware``, chosen by the planner's ``route_parked``) get this: a parked robot in the open
is passed by the local planner, and routing every robot round them through the map's corners
cost a 100-robot random swap 4.5 -> 6.9 % of path.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.spatial import cKDTree

from ..core.spatial import near_pairs
from .route_geometry import seg_dist

#: ``Blockers._candidates`` asks about this many segments or more by k-d trees, fewer by one
#: ball query each: the blocked segments are the same either way (tested), only the cost
#: differs (the trees' set-up outweighs the lists' below a few hundred; a 1,000-robot
#: warehouse run's tests 1.57 -> 0.90 s), so it is not planner configuration.
MANY = 512


class Blockers:
    """Disks the routes of the ``aware`` robots go round: a link, roadmap edge or waypoint
    that a disk of ``need`` cannot pass beside one is not taken. ``stats["blocked"]``
    counts the segments refused."""

    def __init__(self, need: float, n: int, stats: dict):
        self.need, self.stats = float(need), stats
        self.centers, self.radii, self.tree = np.zeros((0, 2)), np.zeros(0), None
        self.aware = np.zeros(n, dtype=bool)
        stats.setdefault("blocked", 0)

    def set(self, centers, radii, aware) -> None:
        """The parked robots' centres (M, 2) and radii (M,), and which robots (N,) bool
        route round them."""
        self.aware = np.asarray(aware, bool)
        c = np.asarray(centers, float).reshape(-1, 2)
        if len(c) == len(self.centers) and np.array_equal(c, self.centers):
            return
        self.centers, self.radii = c, np.asarray(radii, float).reshape(-1)
        self.tree = cKDTree(c) if len(c) else None

    def any_for(self, who) -> bool:
        """Whether robot ``who`` routes round blockers and there are any."""
        return self.tree is not None and bool(self.aware[who])

    def near(self, center, radius: float) -> bool:
        """Whether a blocker lies within ``radius`` (plus ``need`` and its own radius)."""
        return self.tree is not None and bool(self.tree.query_ball_point(
            center, radius + self.need + float(self.radii.max()), return_length=True))

    def blocked(self, a, b, who, now=True, goal=False) -> np.ndarray:
        """(M,) bool: the segment a -> b of robot ``who`` (M,) that is aware passes a blocker
        closer than ``need`` + its radius. Relaxed at the ends: ``now`` (bool or (M,)): no
        closer than a is now, so a robot beside a parked one may still move away; ``goal``
        (bool or (M,)): b is the robot's goal, which it must reach however close a parked
        neighbour is (goals need only be R_i + R_j apart)."""
        a, b = np.asarray(a, float).reshape(-1, 2), np.asarray(b, float).reshape(-1, 2)
        out = np.zeros(len(a), dtype=bool)
        if self.tree is None or not len(a):
            return out
        sel = np.flatnonzero(self.aware[np.broadcast_to(who, len(a))])
        if not len(sel):
            return out
        a, b = a[sel], b[sel]
        now, goal = (np.broadcast_to(x, len(out))[sel] for x in (now, goal))
        reach = np.hypot(*(b - a).T) / 2 + self.need + float(self.radii.max())
        row, col = self._candidates((a + b) / 2, reach)
        if not len(row):
            return out
        c, lim = self.centers[col], self.need + self.radii[col]
        for end, relax in ((a, now), (b, goal)):
            if relax.any():
                gap = np.hypot(*(end[row] - c).T) * (1 - 1e-6)
                lim = np.where(relax[row], np.minimum(lim, gap), lim)
        out[sel[row[seg_dist(c, a[row], b[row]) < lim]]] = True
        self.stats["blocked"] += int(out.sum())
        return out

    def _candidates(self, mid, reach):
        """(segment, blocker) pairs with the blocker's centre within the segment's ``reach``
        (widened by a relative 1e-9) of its midpoint, and some farther: a blocker beyond it
        cannot come within ``need`` + its radius of the segment, and the exact test
        (``blocked``) decides each pair, so more pairs change nothing. The widening takes
        in a blocker on the segment's own line beyond an end at the limit to within
        rounding, which the exact test may count and the ball query's rounding left out
        (before 2026-12-24; the runs checked are identical). Many segments: those of like
        reach (within a factor 2) in one k-d tree query each (``near_pairs``) at their
        largest; the ball query built a Python list per segment and took 60% of the test,
        which a stalled robot's search round blockers runs on every edge of an ellipse that
        grows with the map (13% of a 5,000-robot warehouse run, 1.4% at 1,000;
        docs/benchmarks.md). Non-finite end points are refused, as the ball query did."""
        if not (np.isfinite(mid).all() and np.isfinite(reach).all()):
            raise ValueError("route blockers: segments must have finite end points")
        wide = reach * (1 + 1e-9)
        if len(mid) < MANY:  # a few: the ball query's lists cost less than the trees
            hits = self.tree.query_ball_point(mid, wide)
            n = np.fromiter(map(len, hits), np.intp, len(mid))
            if not n.sum():
                return np.zeros(0, np.intp), np.zeros(0, np.intp)
            return np.repeat(np.arange(len(mid)), n), np.concatenate(hits).astype(np.intp)
        cls = np.floor(np.log2(reach / reach.min())).astype(np.intp)
        rows, cols = [], []
        for k in np.unique(cls):
            mine = np.flatnonzero(cls == k)
            i, j = near_pairs(mid[mine], self.centers, float(wide[mine].max()), self.tree)
            rows.append(mine[i])
            cols.append(j)
        return np.concatenate(rows), np.concatenate(cols)

    def unblocked(self, sub, pts, who, goal_node: int):
        """The graph ``sub`` (CSR over the points ``pts``) without the edges a blocker
        closes for robot ``who``; edges at ``goal_node`` (the robot's goal) are relaxed
        there (``blocked``'s ``goal``)."""
        coo = sub.tocoo()
        keep = ~self.blocked(pts[coo.col], pts[coo.row], who, now=False,
                             goal=coo.row == goal_node)
        if keep.all():
            return sub
        return csr_matrix((coo.data[keep], (coo.row[keep], coo.col[keep])), shape=sub.shape)
