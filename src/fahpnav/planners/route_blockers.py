"""Robots parked at their goals (or as stuck) as obstacles of the route layer.

Pure numpy/scipy. The roadmap (``route.Roadmap``) knows only the static map; a robot parked
in a gap closes it. Without this a robot whose route runs through such a gap drives there,
is re-planned round, string-pulls back to the free-looking gap, and so on for ever (the
100-robot random swap of seed 1, docs/crowds.md). The roadmap has no vertices round a
parked robot, so only robots that have stalled (``aware``, chosen by the planner's
``route_parked``) get this: a parked robot in the open is passed by the local planner, and
routing every robot round them through the map's corners cost a 100-robot random swap
4.5 -> 6.9 % of path.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.spatial import cKDTree

from .route_geometry import seg_dist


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
        hits = self.tree.query_ball_point((a + b) / 2, reach)
        n = np.fromiter(map(len, hits), np.intp, len(a))
        if not n.sum():
            return out
        row, col = np.repeat(np.arange(len(a)), n), np.concatenate(hits).astype(np.intp)
        c, lim = self.centers[col], self.need + self.radii[col]
        for end, relax in ((a, now), (b, goal)):
            if relax.any():
                gap = np.hypot(*(end[row] - c).T) * (1 - 1e-6)
                lim = np.where(relax[row], np.minimum(lim, gap), lim)
        out[sel[row[seg_dist(c, a[row], b[row]) < lim]]] = True
        self.stats["blocked"] += int(out.sum())
        return out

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
