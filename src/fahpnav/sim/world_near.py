"""The World's queries limited to what is in reach: the same per-pair formulas as the
all-pairs queries of ``fahpnav.sim.world``, on only the (query, obstacle) pairs a k-d tree
finds within reach of each other (``fahpnav.core.spatial``): the minimum over those pairs
is the minimum over all obstacles wherever it is within reach, bit for bit. A mixin of
``World``: it reads the World's packed arrays and nothing else."""

from __future__ import annotations

from functools import cached_property

import numpy as np
from scipy.spatial import cKDTree

from ..core import geometry
from ..core.geometry import (
    _crossings,
    _ray_disk_t,
    _ray_segment_t,
    point_segment_distance,
    segment_segment_distance,
)
from ..core.spatial import min_by_row, near_pairs, query_tree


class NearQueries:
    """Clearances and ray casts over the obstacles within reach (see the module docstring);
    ``World`` switches to them above ``geometry.NEAR_MIN_PAIRS`` (query x object) pairs."""

    circle_centers: np.ndarray
    circle_radii: np.ndarray
    segments: np.ndarray
    n_obstacle_segments: int
    _poly_starts: np.ndarray

    @property
    def _n_parts(self) -> int:
        return self.n_obstacle_segments + len(self.circle_radii) + 1

    @property
    def _edges(self) -> np.ndarray:
        return self.segments[: self.n_obstacle_segments]

    def _wall_clearance(self, p: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _wall_rays(self, o: np.ndarray, d: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _go_near(self, n: int, reach: float) -> bool:
        return bool(np.isfinite(reach)) and n * (self._n_parts - 1) > geometry.NEAR_MIN_PAIRS

    @cached_property
    def _poly_bounds(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per polygon: bounding-circle centre (P, 2), radius (P,), edge count (P,)."""
        e, starts = self._edges, self._poly_starts
        counts = np.diff(np.append(starts, len(e))).astype(np.intp)
        lo = np.minimum.reduceat(e[:, 0], starts, axis=0) if len(e) else np.zeros((0, 2))
        hi = np.maximum.reduceat(e[:, 0], starts, axis=0) if len(e) else np.zeros((0, 2))
        center = (lo + hi) / 2
        dist = np.hypot(*(e[:, 0] - np.repeat(center, counts, axis=0)).T) if len(e) else e
        radius = np.maximum.reduceat(dist, starts) if len(e) else np.zeros(0)
        return center, radius, counts

    @cached_property
    def _trees(self):
        """k-d trees of the circle centres and of the polygons' bounding-circle centres."""
        def tree(c):
            return cKDTree(c) if len(c) else None
        return tree(self.circle_centers), tree(self._poly_bounds[0])

    def _query_tree(self, p: np.ndarray) -> cKDTree | None:
        """The k-d tree of query points p when both kinds of obstacle are queried about
        them (one build instead of two); None: ``near_pairs`` builds its own."""
        both = len(self.circle_radii) and len(self._poly_bounds[0]) and len(p)
        return query_tree(p) if both else None

    def _near_circles(self, p: np.ndarray, reach: float, ptree=None):
        """(query, circle) pairs with the circle's surface within ``reach`` of p
        (``ptree``: ``_query_tree(p)``, if the caller has it)."""
        r = self.circle_radii
        if not len(r):
            return np.zeros(0, np.intp), np.zeros(0, np.intp)
        return near_pairs(p, self.circle_centers, reach + float(r.max()), self._trees[0],
                          ptree)

    def _near_edges(self, p: np.ndarray, reach, ptree=None):
        """(query, edge) pairs over every edge of each polygon whose bounding circle is
        within ``reach`` (scalar or per query) of p; rows sorted, grouped by polygon.
        Returns (rows, edges, group starts)."""
        center, radius, counts = self._poly_bounds
        if not len(center):
            z = np.zeros(0, np.intp)
            return z, z, z
        reach = np.broadcast_to(np.asarray(reach, float), (len(p),))
        i, k = near_pairs(p, center, float(reach.max() + radius.max()), self._trees[1],
                          ptree)
        keep = np.hypot(*(p[i] - center[k]).T) <= reach[i] + radius[k]
        i, k = i[keep], k[keep]
        cnt = counts[k]
        first = np.cumsum(cnt) - cnt
        e = np.arange(cnt.sum()) - np.repeat(first, cnt) + np.repeat(self._poly_starts[k], cnt)
        return np.repeat(i, cnt), e, first

    def _near_clearance(self, p: np.ndarray, cap: float, ptree=None) -> np.ndarray:
        d = self._wall_clearance(p)
        ptree = self._query_tree(p) if ptree is None else ptree
        i, j = self._near_circles(p, cap, ptree)
        if len(i):
            dc = np.hypot(*(p[i] - self.circle_centers[j]).T) - self.circle_radii[j]
            d = np.minimum(d, min_by_row(i, dc, len(p)))
        rows, e, first = self._near_edges(p, cap, ptree)
        if len(rows):
            edges = self._edges[e]
            dist = point_segment_distance(p[rows], edges[:, 0], edges[:, 1])
            inside = np.logical_xor.reduceat(_crossings(p[rows], edges), first)
            per = np.minimum.reduceat(dist, first)
            d = np.minimum(d, min_by_row(rows[first], np.where(inside, -per, per), len(p)))
        return d

    def _near_segment_clearance(self, a, b, cap: float, a_clearance=None) -> np.ndarray:
        ca = self._near_clearance(a, cap) if a_clearance is None else a_clearance
        d = np.minimum(ca, self._near_clearance(b, cap))
        mid, half = (a + b) / 2, np.hypot(*(b - a).T) / 2
        ptree = self._query_tree(mid)
        i, j = self._near_circles(mid, cap + float(half.max(initial=0.0)), ptree)
        if len(i):
            dc = point_segment_distance(self.circle_centers[j], a[i], b[i]) - self.circle_radii[j]
            d = np.minimum(d, min_by_row(i, np.maximum(dc, 0.0), len(a)))
        rows, e, _ = self._near_edges(mid, cap + half, ptree)
        if len(rows):
            edges = self._edges[e]
            ds = segment_segment_distance(a[rows], b[rows], edges[:, 0], edges[:, 1])
            d = np.minimum(d, min_by_row(rows, ds, len(a)))
        return d

    def _near_raycast(self, o: np.ndarray, d: np.ndarray, max_range: float) -> np.ndarray:
        t = self._wall_rays(o, d)
        ptree = self._query_tree(o)
        i, j = self._near_circles(o, max_range, ptree)
        if len(i):
            tc = _ray_disk_t((o[i] - self.circle_centers[j])[:, None, :], d[i],
                             self.circle_radii[j][:, None])
            t = np.minimum(t, min_by_row(i, tc, len(o)))
        rows, e, _ = self._near_edges(o, max_range, ptree)
        if len(rows):
            edges = self._edges[e]
            ax, ay = edges[:, 0, 0], edges[:, 0, 1]
            ex, ey = (edges[:, 1, 0] - ax)[:, None], (edges[:, 1, 1] - ay)[:, None]
            wx, wy = (ax - o[rows, 0])[:, None], (ay - o[rows, 1])[:, None]
            ts = _ray_segment_t(wx, wy, d[rows, :, 0], d[rows, :, 1], ex, ey)
            t = np.minimum(t, min_by_row(rows, ts, len(o)))
        t = np.where((self._near_clearance(o, 0.0, ptree) < 0)[:, None], 0.0,
                     np.maximum(t, 0.0))
        return np.where(t > max_range, np.inf, t)
