"""The static world in the forms navground's behaviours honour: segments, discs, and disc
chains for HRVO (which ignores line obstacles)."""

from __future__ import annotations

import math
from functools import cached_property

import numpy as np
from scipy.spatial import cKDTree

from ...core.geometry import norms
from ...sim.obstacles import Circle
from ..orca import circle_polygon

__all__ = ["Geometry", "edges", "disc_chain"]

#: ``Geometry.near_all`` measures every (point, object) pair up to this many, and the pairs
#: a k-d tree finds beyond (the same indices either way: tested); a cost, not a setting.
DENSE_PAIRS = 20_000


class Geometry:
    """The static world for the behaviours: segments (S, 2, 2) and discs (D, 2) + (D,) in
    world units, and the same divided by ``L`` (``*_l``)."""

    def __init__(self, segments, disc_centers, disc_radii, L: float):
        self.segments = np.asarray(segments, dtype=float).reshape(-1, 2, 2)
        self.disc_centers = np.asarray(disc_centers, dtype=float).reshape(-1, 2)
        self.disc_radii = np.asarray(disc_radii, dtype=float).reshape(-1)
        self.segments_l, self.centers_l = self.segments / L, self.disc_centers / L
        self.radii_l = self.disc_radii / L

    def near_all(self, points, reach):
        """Per point of ``points`` (P, 2): indices of the segments and of the discs whose
        nearest point lies within ``reach`` (a number or one per point), ascending. Up to
        ``DENSE_PAIRS`` (point, object) pairs every pair is measured; beyond, only those a
        k-d tree finds within reach (+ the largest half-length or radius) of a segment's
        midpoint or a disc's centre: the same formulas on the same pairs, so the same
        indices (tested). Every pair cost 1,000 robots x 9,000 wall discs a cycle in a
        1,000-robot warehouse."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        reach = np.broadcast_to(np.asarray(reach, dtype=float), (len(p),))
        if len(p) * (len(self.segments) + len(self.disc_radii)) <= DENSE_PAIRS:
            return self._near_dense(p, reach)
        return (self._near_tree(p, reach, self._segment_tree, self._segment_dist),
                self._near_tree(p, reach, self._disc_tree, self._disc_dist))

    def _near_dense(self, p, reach):
        """Every (point, object) pair, by the same per-pair distances as the tree path."""
        ds, dd = self._dense_distances(p)
        return ([np.flatnonzero(row) for row in ds <= reach[:, None]],
                [np.flatnonzero(row) for row in dd <= reach[:, None]])

    def _dense_distances(self, p):
        """(P, S) and (P, D): ``_segment_dist`` and ``_disc_dist`` of every pair, by the
        same formulas broadcast instead of gathered pair by pair (``_to_segments``,
        ``_to_discs``): the same floating-point operations in the same order (sums of two
        terms), so the same distances bit for bit (tested), at a third of the cost (the
        gathers were most of HRVO's glue)."""
        q = p[:, None, :]
        a, ab, den = self._segment_parts
        return (_to_segments(q, a, ab, den),
                _to_discs(q, self.disc_centers, self.disc_radii))

    @cached_property
    def _segment_parts(self):
        """Each segment's start a, its vector ab and max(|ab|^2, 1e-300)."""
        a = self.segments[:, 0]
        ab = self.segments[:, 1] - a
        return a, ab, np.maximum(np.sum(ab * ab, axis=1), 1e-300)

    def _segment_dist(self, p, j):
        """The distance from p[k] to segment j[k], per pair (k)."""
        a, ab, den = self._segment_parts
        return _to_segments(p, a[j], ab[j], den[j])

    def _disc_dist(self, p, j):
        """The distance from p[k] to disc j[k]'s rim (negative inside), per pair (k)."""
        return _to_discs(p, self.disc_centers[j], self.disc_radii[j])

    @cached_property
    def _segment_tree(self):
        """(k-d tree of the segments' midpoints, their largest half-length), or None."""
        if not len(self.segments):
            return None
        mid = self.segments.mean(axis=1)
        half = np.hypot(*(self.segments[:, 1] - self.segments[:, 0]).T) / 2
        return cKDTree(mid), float(half.max())

    @cached_property
    def _disc_tree(self):
        if not len(self.disc_radii):
            return None
        return cKDTree(self.disc_centers), float(self.disc_radii.max())

    @staticmethod
    def _near_tree(p, reach, tree, dist):
        """The objects within ``reach`` of each point, by ``dist`` over the pairs that
        ``tree`` finds within reach + its padding (widened by 1e-9 for rounding)."""
        if tree is None:
            return [np.zeros(0, np.intp) for _ in range(len(p))]
        kd, pad = tree
        found = kd.query_ball_point(p, (reach + pad) * (1 + 1e-9) + 1e-12)
        counts = np.array([len(f) for f in found], np.intp)
        i = np.repeat(np.arange(len(p)), counts)
        j = np.concatenate([np.asarray(f, np.intp) for f in found]) if counts.sum() \
            else np.zeros(0, np.intp)
        keep = dist(p[i], j) <= reach[i]
        i, j = i[keep], j[keep]
        order = np.lexsort((j, i))
        bounds = np.searchsorted(i[order], np.arange(len(p) + 1))
        js = j[order]
        return [js[bounds[k]:bounds[k + 1]] for k in range(len(p))]


def _to_segments(p, a, ab, den):
    """Distance from points p to segments a -> a + ab (``den``: max(|ab|^2, 1e-300)), on
    the last axis, broadcasting (pairs, or every point against every segment)."""
    # np.clip and np.linalg.norm's values without their dispatch (a -0.0 of t may come out
    # 0.0, which the squares of the distance cannot tell; ``geometry.norms``)
    t = np.minimum(np.maximum(np.sum((p - a) * ab, axis=-1) / den, 0.0), 1.0)
    return norms(a + t[..., None] * ab - p)


def _to_discs(p, centers, radii):
    """Signed distance from points p to discs' rims (negative inside), broadcasting."""
    return norms(centers - p) - radii


def edges(world, circles_as_polygons: bool, circle_sides: int):
    """(obstacle edges, wall edges, circles) of ``world``; obstacle edges CCW (obstacle on
    the left), walls CCW round the bounds (free space on the left)."""
    seg = np.asarray(world.segments, dtype=float).reshape(-1, 2, 2)
    obst, walls = seg[:world.n_obstacle_segments], seg[world.n_obstacle_segments:]
    circles = [o for o in world.obstacles if isinstance(o, Circle)]
    if circles_as_polygons and circles:
        polys = [np.array(circle_polygon(c.center, c.radius, circle_sides)) for c in circles]
        obst = np.concatenate([obst] + [np.stack([p, np.roll(p, -1, 0)], 1) for p in polys])
        circles = []
    return obst, walls, circles


def disc_chain(edges: np.ndarray, side: float, radius: float, spacing: float):
    """Discs of ``radius`` covering each edge (E, 2, 2): centres every <= ``spacing`` along
    it, shifted ``sqrt(radius^2 - (spacing/2)^2)`` to the ``side`` (+1 left, -1 right) so the
    union reaches exactly to the edge midway between centres and bulges ``radius - shift``
    across it at the centres. Returns centres (K, 2) and radii (K,)."""
    if not (0 < spacing < 2 * radius):
        raise ValueError("disc_chain: need 0 < spacing < 2 radius")
    shift = math.sqrt(radius ** 2 - (spacing / 2) ** 2)
    out = []
    for a, b in edges:
        length = float(np.hypot(*(b - a)))
        if length > 0:
            u = (b - a) / length
            t = np.linspace(0.0, length, max(1, math.ceil(length / spacing)) + 1)
            out.append(a + t[:, None] * u + shift * side * np.array([-u[1], u[0]]))
    c = np.concatenate(out) if out else np.zeros((0, 2))
    return c, np.full(len(c), float(radius))
