"""The static world: bounds (walls) and obstacles, packed for vectorised queries: ray
casts, clearances of points and of swept segments.

Lengths are in the scenario's units (pixels or metres); angles are absolute world-frame
radians. Each query is a compiled loop (``fahpnav.core.kernels``) over every obstacle
(small scenes) or, above ``geometry.NEAR_MIN_PAIRS`` (query x object) pairs and with a
finite reach, over only the obstacles a k-d tree finds within reach (``world_near``), with
the same result.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.geometry import (
    _as_points,
    _directions,
    _given_directions,
    _polygon_edges,
    _readonly,
)
from .obstacles import Circle, Obstacle, Polygon, Rect, _reversed
from .world_near import RAY_EPS, NearQueries, _kernels, _per_segment

__all__ = ["World", "Circle", "Rect", "Polygon", "Obstacle"]


@dataclass(frozen=True)
class World(NearQueries):
    """Bounded 2-D world: ``bounds`` (xmin, ymin, xmax, ymax) plus static obstacles.

    The bounds' boundary is a wall (robots stay inside). Bounds may be infinite
    (e.g. ``(-inf, -inf, inf, inf)``) for an unbounded world. Packed read-only arrays:
    ``circle_centers`` (C, 2), ``circle_radii`` (C,), ``segments`` (E, 2, 2) = every
    rect/polygon edge (CCW) followed by the 4 walls (walls only when bounds are finite).
    """

    bounds: tuple[float, float, float, float]
    obstacles: tuple[Obstacle, ...] = ()
    circle_centers: np.ndarray = field(init=False, repr=False, compare=False)
    circle_radii: np.ndarray = field(init=False, repr=False, compare=False)
    segments: np.ndarray = field(init=False, repr=False, compare=False)
    n_obstacle_segments: int = field(init=False, repr=False, compare=False)
    _poly_starts: np.ndarray = field(init=False, repr=False, compare=False)
    _bboxes: np.ndarray = field(init=False, repr=False, compare=False)
    _bounds_array: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        b = tuple(float(x) for x in self.bounds)
        if len(b) != 4 or any(np.isnan(b)) or not (b[2] > b[0] and b[3] > b[1]):
            raise ValueError(f"bounds must be (xmin, ymin, xmax, ymax) with max > min, got {b}")
        obs = tuple(self.obstacles)
        for o in obs:
            if not isinstance(o, Circle | Rect | Polygon):
                raise TypeError(f"obstacle must be Circle, Rect or Polygon, got {type(o)!r}")
        circles = [o for o in obs if isinstance(o, Circle)]
        edges = [_polygon_edges(np.asarray(p.vertices)) for p in self._polygons(obs)]
        starts = np.cumsum([0] + [len(e) for e in edges[:-1]]) if edges else np.zeros(0)
        x0, y0, x1, y1 = b
        walls = np.zeros((0, 2, 2))
        if all(np.isfinite(b)):
            corners = np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
            walls = _polygon_edges(corners)
        obstacle_edges = np.concatenate(edges) if edges else np.zeros((0, 2, 2))
        sets = {
            "bounds": b,
            "obstacles": obs,
            "circle_centers": _readonly(np.array([c.center for c in circles]).reshape(-1, 2)),
            "circle_radii": _readonly(np.array([c.radius for c in circles])),
            "segments": _readonly(np.concatenate([obstacle_edges, walls])),
            "n_obstacle_segments": len(obstacle_edges),
            "_poly_starts": np.asarray(starts, dtype=np.intp),
            "_bboxes": _readonly(np.array([o.bbox for o in obs]).reshape(-1, 4)),
            "_bounds_array": _readonly(np.array(b)),
        }
        for k, v in sets.items():
            object.__setattr__(self, k, v)
        self._poly_starts.flags.writeable = False

    @staticmethod
    def _polygons(obs: tuple[Obstacle, ...]) -> tuple[Polygon, ...]:
        polys = (o.as_polygon() if isinstance(o, Rect) else o for o in obs)
        return tuple(_reversed(p) for p in polys if isinstance(p, Polygon))

    @property
    def polygon_obstacles(self) -> tuple[Polygon, ...]:
        """Rects and polygons as CCW Polygons (what RVO2 accepts), in order; no circles."""
        return self._polygons(self.obstacles)


    def inside_bounds(self, points, margin: float = 0.0) -> np.ndarray:
        """(N,) bool: each point lies at least ``margin`` inside the bounds."""
        p = _as_points(points)
        lo, hi = np.array(self.bounds[:2]) + margin, np.array(self.bounds[2:]) - margin
        return np.asarray(((p >= lo) & (p <= hi)).all(axis=1))

    def clearance(self, points, cap: float = np.inf) -> np.ndarray:
        """(N,) signed distance from points (N, 2) to the nearest obstacle surface or wall.

        Positive in free space; negative (minus penetration depth into the deepest
        obstacle, or distance past the wall) inside an obstacle or outside the bounds.
        With a finite ``cap`` the value is exact wherever it is below ``cap`` and otherwise
        only known to be at least ``cap`` (then only obstacles within reach are tested).
        """
        p = _as_points(points)
        if self._go_near(len(p), cap):
            return self._near_clearance(p, float(cap))
        pc, pr, ends = self._poly_bounds
        return _kernels().clearance_all(np.ascontiguousarray(p), self._bounds_array,
                                        self.circle_centers, self.circle_radii, self._edges,
                                        self._poly_starts, ends, pc, pr)

    def segment_clearance(self, p0, p1, cap: float = np.inf, p0_clearance=None
                          ) -> np.ndarray:
        """(N,) minimum distance from each segment p0 -> p1 (both (N, 2)) to obstacles/walls.

        0 when a segment touches or crosses an obstacle, negative when an endpoint is
        inside one (or outside the bounds). p0 == p1 gives the point clearance. ``cap``
        as in ``clearance``: exact below it, at least ``cap`` otherwise. ``p0_clearance``:
        ``clearance(p0, cap)`` if the caller has it already (many segments, one start).
        """
        a, b = _as_points(p0, "p0"), _as_points(p1, "p1")
        if a.shape != b.shape:
            raise ValueError(f"p0 and p1 must have the same shape, got {a.shape}, {b.shape}")
        if self._go_near(len(a), cap):
            return self._near_segment_clearance(a, b, float(cap), p0_clearance)
        a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
        # Endpoints carry the sign; walls need nothing more, since distance to the boundary
        # of the (convex) bounds is concave along a segment and so is least at an endpoint.
        ca = self.clearance(a) if p0_clearance is None else _per_segment(p0_clearance, len(a))
        pc, pr, ends = self._poly_bounds
        return _kernels().segment_clearance_all(
            a, b, ca, self.clearance(b),
            self.circle_centers, self.circle_radii, self._edges, self._poly_starts, ends, pc,
            pr)

    def swept_free(self, p0, p1, radius: float) -> np.ndarray:
        """(N,) bool: a disk of ``radius`` translating p0 -> p1 touches nothing."""
        return self.segment_clearance(p0, p1) >= radius

    def raycast(self, origins, angles, max_range: float = np.inf, dirs=None) -> np.ndarray:
        """(N, R) distance along each ray to the first obstacle or wall hit.

        origins (N, 2), angles (N, R) absolute radians. ``np.inf`` when nothing is hit
        within ``max_range`` (only possible with infinite bounds or a finite max_range).
        Origins inside an obstacle or outside the bounds read 0 on every ray. ``dirs``:
        the angles' unit vectors (N, R, 2) (``geometry.directions``), if the caller has
        them (a decision casts the same rays at the world and at the robots).
        """
        o = _as_points(origins, "origins")
        d = _directions(angles, len(o)) if dirs is None else _given_directions(dirs, len(o))
        if self._go_near(len(o), max_range):
            return self._near_raycast(o, d, float(max_range))
        pc, pr, ends = self._poly_bounds
        return _kernels().raycast_all(np.ascontiguousarray(o), d, self._bounds_array,
                                      self.circle_centers, self.circle_radii, self._edges,
                                      self._poly_starts, ends, pc, pr,
                                      self.clearance(o) < 0, float(max_range), RAY_EPS)

    def nearby(self, center, radius: float) -> World:
        """World with the same bounds and only obstacles whose bbox is within ``radius``."""
        c = np.asarray(center, dtype=float).reshape(2)
        bb = self._bboxes
        gap = np.maximum(np.maximum(bb[:, :2] - c, c - bb[:, 2:]), 0.0)
        keep = np.flatnonzero(np.hypot(gap[:, 0], gap[:, 1]) <= radius)
        return World(self.bounds, tuple(self.obstacles[i] for i in keep))
