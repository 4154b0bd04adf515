"""The World's queries limited to what is in reach: a k-d tree (``fahpnav.core.spatial``)
finds the (query, circle) and (query, polygon) pairs within reach of each other, and the
compiled loops of ``fahpnav.core.kernels`` evaluate the same per-pair formulas as over every
obstacle: the minimum over those pairs is the minimum over all obstacles wherever it is
within reach, bit for bit. A mixin of ``World``: it reads the World's packed arrays and
nothing else."""

from __future__ import annotations

import math
from functools import cache, cached_property

import numpy as np
from scipy.spatial import cKDTree

from ..core import geometry
from ..core.spatial import near_pairs, query_tree

#: The ray-edge test's tolerances, handed to the kernels (``geometry`` documents them).
RAY_EPS = np.array([geometry.PARALLEL_EPS, geometry.EDGE_PARAM_EPS])
RAY_EPS.flags.writeable = False


#: Obstacles are indexed by size: with the largest more than this many times the median
#: size (bounding radius), each factor of it above the median is a class of its own, with
#: a k-d tree of its own, queried with its own largest radius as the reach's padding. With
#: one tree, one long wall (a bounding radius of thousands of R) padded every query's
#: reach for all the small obstacles too: a query then met them all and the cost grew as
#: queries x obstacles (a map of five walled 1,000-robot tiles, ``benchmarks/tiled.py``).
#: The pairs found are a superset of those within reach either way, and the clearances
#: the same (tested); only the cost depends on it, so it is not planner configuration.
SIZE_CLASS = 4.0


def size_classes(radii) -> list[np.ndarray]:
    """The indices of the obstacles of ``radii`` (bounding radii) by size class
    (``SIZE_CLASS`` = s): one class of all, in order, unless the largest exceeds s times
    the median m; else class 0 up to s m, then class c for radii in (s^c m, s^(c+1) m].
    (A median of 0, or half the obstacles big, leaves the big ones in fewer classes: a
    cost, never a missed obstacle.)"""
    r = np.asarray(radii, float)
    if not len(r):
        return []
    med = float(np.median(r))
    if not r.max() > SIZE_CLASS * med or med <= 0:
        return [np.arange(len(r))]
    cls = np.maximum(np.ceil(np.log(np.maximum(r, med) / med) / np.log(SIZE_CLASS)) - 1, 0)
    return [np.flatnonzero(cls == c) for c in np.unique(cls)]


def _per_segment(clearance, n: int) -> np.ndarray:
    """A caller's start clearance(s) as one contiguous value per segment: a scalar (many
    segments, one start) is broadcast, a wrong length is an error (the loops do not check
    bounds)."""
    c = np.asarray(clearance, float)
    if c.shape == (n,) and c.flags.c_contiguous:  # one per segment already (most calls)
        return c
    return np.ascontiguousarray(np.broadcast_to(c, (n,)))


@cache
def _kernels():
    """``fahpnav.core.kernels``, imported on the first query: numba's import (a quarter of
    a second) is not paid by ``import fahpnav`` or ``fahpnav --help`` (cached: an import
    statement run on every query cost microseconds each)."""
    from ..core import kernels

    return kernels


class NearQueries:
    """Clearances and ray casts over the obstacles within reach (see the module docstring);
    ``World`` switches to them above ``geometry.NEAR_MIN_PAIRS`` (query x object) pairs."""

    circle_centers: np.ndarray
    circle_radii: np.ndarray
    segments: np.ndarray
    n_obstacle_segments: int
    _poly_starts: np.ndarray
    _bounds_array: np.ndarray

    @property
    def _n_parts(self) -> int:
        return self.n_obstacle_segments + len(self.circle_radii) + 1

    @property
    def _edges(self) -> np.ndarray:
        return self.segments[: self.n_obstacle_segments]

    def _go_near(self, n: int, reach: float) -> bool:
        return math.isfinite(reach) and n * (self._n_parts - 1) > geometry.NEAR_MIN_PAIRS

    @cached_property
    def _poly_bounds(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per polygon: bounding-circle centre (P, 2), radius (P,), end of its edges (P,)
        (its edges are ``_poly_starts[q]`` .. ``ends[q] - 1``)."""
        e, starts = self._edges, self._poly_starts
        counts = np.diff(np.append(starts, len(e))).astype(np.intp)
        lo = np.minimum.reduceat(e[:, 0], starts, axis=0) if len(e) else np.zeros((0, 2))
        hi = np.maximum.reduceat(e[:, 0], starts, axis=0) if len(e) else np.zeros((0, 2))
        center = (lo + hi) / 2
        dist = np.hypot(*(e[:, 0] - np.repeat(center, counts, axis=0)).T) if len(e) else e
        radius = np.maximum.reduceat(dist, starts) if len(e) else np.zeros(0)
        ends = (starts + counts).astype(np.intp)
        ends.flags.writeable = False
        return center, radius, ends

    @cached_property
    def _trees(self):
        """Per kind (circles, polygons): its size classes (``size_classes``), each as
        (obstacle indices, k-d tree of their centres, largest radius)."""
        def classes(centers, radii):
            return [(k, cKDTree(centers[k]), float(radii[k].max()))
                    for k in size_classes(radii)]
        return (classes(self.circle_centers, self.circle_radii),
                classes(self._poly_bounds[0], self._poly_bounds[1]))

    def _query_tree(self, p: np.ndarray) -> cKDTree | None:
        """The k-d tree of query points p when more than one tree is queried about them
        (one build instead of several); None: ``near_pairs`` builds its own."""
        several = len(self._trees[0]) + len(self._trees[1]) > 1 and len(p)
        return query_tree(p) if several else None

    def _near(self, kind: int, p, reach: float, ptree):
        """(query, obstacle) pairs of obstacle kind ``kind`` (0 circles, 1 polygons) with
        the obstacle's centre within ``reach`` plus its size class's largest radius of p."""
        found = [(k, *near_pairs(p, tree.data, reach + rmax, tree, ptree))
                 for k, tree, rmax in self._trees[kind]]
        if len(found) == 1:  # one class (the indices 0..M-1 in order): its pairs as they are
            return found[0][1], found[0][2]
        return (np.concatenate([i for _, i, _ in found]),
                np.concatenate([k[j] for k, _, j in found]))

    def _near_circles(self, p: np.ndarray, reach: float, ptree=None):
        """(query, circle) pairs with the circle's surface within ``reach`` of p (and
        some farther: the largest radius of the circle's size class stands for its own)
        (``ptree``: ``_query_tree(p)``, if the caller has it)."""
        if not len(self.circle_radii):
            return np.zeros(0, np.intp), np.zeros(0, np.intp)
        return self._near(0, p, reach, ptree)

    def _near_polygons(self, p: np.ndarray, reach, ptree=None):
        """(query, polygon) pairs whose bounding circle is within ``reach`` (scalar or per
        query) of p."""
        center, radius, _ = self._poly_bounds
        if not len(center):
            return np.zeros(0, np.intp), np.zeros(0, np.intp)
        reach = np.broadcast_to(np.asarray(reach, float), (len(p),))
        i, k = self._near(1, p, float(reach.max()), ptree)
        keep = np.hypot(*(p[i] - center[k]).T) <= reach[i] + radius[k]
        return i[keep], k[keep]

    def _near_clearance(self, p: np.ndarray, cap: float, ptree=None) -> np.ndarray:
        p = np.ascontiguousarray(p)
        ptree = self._query_tree(p) if ptree is None else ptree
        ci, cj = self._near_circles(p, cap, ptree)
        pi, pk = self._near_polygons(p, cap, ptree)
        return _kernels().clearance_pairs(p, self._bounds_array, self.circle_centers,
                                          self.circle_radii, ci, cj, self._edges,
                                          self._poly_starts, self._poly_bounds[2], pi, pk)

    def _near_segment_clearance(self, a, b, cap: float, a_clearance=None) -> np.ndarray:
        a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
        ca = self._near_clearance(a, cap) if a_clearance is None else _per_segment(a_clearance,
                                                                                  len(a))
        cb = self._near_clearance(b, cap)
        mid, half = (a + b) / 2, np.hypot(*(b - a).T) / 2
        ptree = self._query_tree(mid)
        ci, cj = self._near_circles(mid, cap + float(half.max(initial=0.0)), ptree)
        pi, pk = self._near_polygons(mid, cap + half, ptree)
        return _kernels().segment_clearance_pairs(
            a, b, ca, cb, self.circle_centers,
            self.circle_radii, ci, cj, self._edges, self._poly_starts, self._poly_bounds[2],
            pi, pk)

    def _near_raycast(self, o: np.ndarray, d: np.ndarray, max_range: float) -> np.ndarray:
        o = np.ascontiguousarray(o)
        ptree = self._query_tree(o)
        ci, cj = self._near_circles(o, max_range, ptree)
        pi, pk = self._near_polygons(o, max_range, ptree)
        inside = self._near_clearance(o, 0.0, ptree) < 0
        return _kernels().raycast_pairs(o, np.ascontiguousarray(d), self._bounds_array,
                                        self.circle_centers, self.circle_radii, ci, cj,
                                        self._edges, self._poly_starts, self._poly_bounds[2],
                                        pi, pk, inside, float(max_range), RAY_EPS)
