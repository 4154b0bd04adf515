"""Robots parked at their goals (or as stuck) as obstacles of the route layer.

numpy/scipy, and a compiled test over a grid of the blockers (``route_kernels``). The
roadmap (``route.Roadmap``) knows only the static map; a robot parked in a gap closes it.
Without this a robot whose route runs through such a gap drives there, is re-planned
round, string-pulls back to the free-looking gap, and so on for ever (the 100-robot random
swap of seed 1, docs/crowds.md).
The roadmap has no vertices round a parked robot, so only robots that have stalled
(``aware``, chosen by the planner's ``route_parked``) get this: a parked robot in the open
is passed by the local planner, and routing every robot round them through the map's corners
cost a 100-robot random swap 4.5 -> 6.9 % of path.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.spatial import cKDTree

from . import route_kernels

#: ``Blockers``' grid of blockers has about this many cells per blocker (plus
#: ``GRID_MIN``; the cells cut at its edges aside, at most three times that): its cells
#: are no smaller than the test's reach, larger where the blockers spread far (one parked
#: robot far off must not make a huge grid). It changes no result (tested), only the cost,
#: so it is not planner configuration.
GRID_CELLS = 4
GRID_MIN = 4096


def _plain(x: np.ndarray) -> np.ndarray:
    """``x`` if C-contiguous and writeable, else a copy that is: a read-only or strided
    array is another type to numba, compiled anew (the kernel's arguments)."""
    return x if x.flags.c_contiguous and x.flags.writeable else np.array(x)


class Blockers:
    """Disks the routes of the ``aware`` robots go round: a link, roadmap edge or waypoint
    that a disk of ``need`` cannot pass beside one is not taken. ``stats["blocked"]``
    counts the segments refused."""

    def __init__(self, need: float, n: int, stats: dict):
        self.need, self.stats = float(need), stats
        if not np.isfinite(self.need):
            raise ValueError(f"route blockers: need must be finite, got {need!r}")
        self.centers, self.radii = np.zeros((0, 2)), np.zeros(0)
        self.tree: cKDTree | None = None
        self.grid: tuple | None = None
        self.aware = np.zeros(n, dtype=bool)
        stats.setdefault("blocked", 0)

    def set(self, centers, radii, aware) -> None:
        """The parked robots' centres (M, 2) and radii (M,), and which robots (N,) bool
        route round them."""
        self.aware = np.asarray(aware, bool)
        c = _plain(np.asarray(centers, float).reshape(-1, 2))
        r = _plain(np.asarray(radii, float).reshape(-1))
        if np.array_equal(c, self.centers) and np.array_equal(r, self.radii):
            return
        if not (np.isfinite(c).all() and np.isfinite(r).all()):  # before any is kept
            raise ValueError("route blockers: centres and radii must be finite")
        self.centers, self.radii = c, r
        self.tree = self.grid = None  # built by the first query that needs them (the
        # blockers move every cycle, searches round them are rare: ``near``, ``_grid``)

    @property
    def present(self) -> bool:
        """Whether there are any blockers."""
        return len(self.centers) > 0

    def any_for(self, who) -> bool:
        """Whether robot ``who`` routes round blockers and there are any."""
        return self.present and bool(self.aware[who])

    def near(self, center, radius: float) -> bool:
        """Whether a blocker lies within ``radius`` (plus ``need`` and its own radius)."""
        if not self.present:
            return False
        if self.tree is None:
            self.tree = cKDTree(self.centers)
        return bool(self.tree.query_ball_point(
            center, radius + self.need + float(self.radii.max()), return_length=True))

    def blocked(self, a, b, who, now=True, goal=False) -> np.ndarray:
        """(M,) bool: the segment a -> b of robot ``who`` (M,) that is aware passes a blocker
        closer than ``need`` + its radius. Relaxed at the ends: ``now`` (bool or (M,)): no
        closer than a is now, so a robot beside a parked one may still move away; ``goal``
        (bool or (M,)): b is the robot's goal, which it must reach however close a parked
        neighbour is (goals need only be R_i + R_j apart)."""
        a, b = np.asarray(a, float).reshape(-1, 2), np.asarray(b, float).reshape(-1, 2)
        out = np.zeros(len(a), dtype=bool)
        if not self.present or not len(a):
            return out
        if np.ndim(who) == 0:  # one robot's segments (a search's edges): no gathering
            if not self.aware[who]:
                return out
            sel: slice | np.ndarray = slice(None)
        else:
            sel = np.flatnonzero(self.aware[np.broadcast_to(who, len(a))])
            if not len(sel):
                return out
            a, b = a[sel], b[sel]
        if not (np.isfinite(a).all() and np.isfinite(b).all()):
            raise ValueError("route blockers: segments must have finite end points")
        now, goal = (np.array(np.broadcast_to(np.asarray(x, bool), len(out))[sel])
                     for x in (now, goal))
        hit = route_kernels.segments_blocked(_plain(a), _plain(b), now, goal, self.centers,
                                             *self._grid())
        out[sel] = hit
        self.stats["blocked"] += int(out.sum())
        return out

    def _grid(self) -> tuple:
        """The blockers' limits (``need`` + radius) and a grid of them for
        ``route_kernels.segments_blocked``: cells of side no less than the largest limit
        (more where the blockers spread far: ``GRID_CELLS``), each blocker in the cell of
        its centre. The segment's box is widened by that limit and a relative 1e-9, and by
        1e-9 of the segment's coordinates, so that a blocker the exact test counts is not
        left out by rounding. Before 2026-12-24 (e7baf34, its k-d trees by classes of
        reach; a ball query per segment before it) the candidate pairs were those within
        the segment's half length and the limit of its midpoint: a superset as this one,
        each pair decided by the same test, so the same segments are blocked (tested
        against brute force). Finding the pairs took 44% of the test and deciding them
        18%: a stalled robot's search round parked robots runs it on every edge of an
        ellipse that grows with the map, and one call over its edges now costs x0.16-0.24
        (recorded searches at 5,000 and 1,000 robots; docs/benchmarks.md)."""
        if self.grid is None:
            lim = self.need + self.radii
            reach = float(lim.max()) * (1 + 1e-9)
            lo = self.centers.min(axis=0)
            span = self.centers.max(axis=0) - lo
            cells = GRID_CELLS * len(lim) + GRID_MIN
            h = max(reach, float(np.sqrt(span[0] * span[1] / cells)),
                    float(span.max()) / cells) or 1.0  # 0: one point, no reach
            nx, ny = (np.floor(span / h).astype(np.intp) + 1).tolist()
            cell = np.floor((self.centers - lo) / h).astype(np.intp)
            key = np.minimum(cell[:, 0], nx - 1) * ny + np.minimum(cell[:, 1], ny - 1)
            order = np.argsort(key, kind="stable").astype(np.intp)
            start = np.r_[0, np.cumsum(np.bincount(key, minlength=nx * ny))].astype(np.intp)
            self.grid = (lim, lo, h, nx, ny, start, order, reach)
        return self.grid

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
