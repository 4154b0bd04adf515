"""Static world geometry: obstacles, boundary walls, ray casts and clearances.

Pure numpy, vectorised over query points / rays / segments. Lengths are in the
scenario's units (pixels or metres); angles are absolute world-frame radians.
Points are ``(N, 2)`` float arrays, segments ``(..., 2, 2)`` as ``[[x0, y0], [x1, y1]]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.spatial import cKDTree

from .spatial import min_by_row, near_pairs

__all__ = [
    "Circle", "Rect", "Polygon", "Obstacle", "World", "raycast_disks",
    "point_segment_distance", "segment_segment_distance", "points_in_polygon",
]

# A ray is treated as parallel to an edge (no hit) when |sin(angle between them)| is below
# this; a ray grazing along an edge is still stopped by the neighbouring edges at its ends.
PARALLEL_EPS = 1e-12
# Slack on the edge parameter s in [0, 1]: a ray through a vertex shared by two edges must
# not slip between them because of rounding in s.
EDGE_PARAM_EPS = 1e-9
# Work in row blocks so each (rows x edges [x rays]) temporary stays near this many elements:
# bounds memory for large scenes while keeping numpy's per-call overhead negligible.
CHUNK_ELEMS = 1 << 17
# Above this many (query x object) pairs, a query with a finite reach asks a k-d tree which
# objects are within reach (``fahpnav.spatial``) instead of testing every pair.
NEAR_MIN_PAIRS = 4096
# A polygon whose |area| is below this fraction of its squared bounding-box diagonal is
# degenerate (collinear vertices); relative so it works for both pixels and metres.
AREA_REL_EPS = 1e-12


def _pair(v, what: str) -> tuple[float, float]:
    a = np.asarray(v, dtype=float)
    if a.shape != (2,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be two finite numbers, got {v!r}")
    return float(a[0]), float(a[1])


@dataclass(frozen=True)
class Circle:
    """Disk obstacle: ``center`` (x, y), ``radius`` > 0."""

    center: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _pair(self.center, "Circle center"))
        r = float(self.radius)
        if not (np.isfinite(r) and r > 0):
            raise ValueError(f"Circle radius must be finite and > 0, got {self.radius!r}")
        object.__setattr__(self, "radius", r)

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        (x, y), r = self.center, self.radius
        return (x - r, y - r, x + r, y + r)


@dataclass(frozen=True)
class Rect:
    """Axis-aligned box from ``min`` (x, y) to ``max`` (x, y), ``max > min`` on both axes."""

    min: tuple[float, float]
    max: tuple[float, float]

    def __post_init__(self) -> None:
        lo, hi = _pair(self.min, "Rect min"), _pair(self.max, "Rect max")
        if not (hi[0] > lo[0] and hi[1] > lo[1]):
            raise ValueError(f"Rect max must exceed min on both axes, got min={lo} max={hi}")
        object.__setattr__(self, "min", lo)
        object.__setattr__(self, "max", hi)

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        return (*self.min, *self.max)

    def as_polygon(self) -> Polygon:
        """The same box as a counter-clockwise Polygon."""
        (x0, y0), (x1, y1) = self.min, self.max
        return Polygon(((x0, y0), (x1, y0), (x1, y1), (x0, y1)))


@dataclass(frozen=True)
class Polygon:
    """Simple polygon (not self-intersecting; not checked), vertices in either orientation."""

    vertices: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        vs = tuple(_pair(v, "Polygon vertex") for v in self.vertices)
        if len(vs) < 3:
            raise ValueError(f"Polygon needs at least 3 vertices, got {len(vs)}")
        object.__setattr__(self, "vertices", vs)
        v = np.asarray(vs)
        diag2 = float(((v.max(0) - v.min(0)) ** 2).sum())
        if abs(self.signed_area) <= AREA_REL_EPS * diag2:
            raise ValueError("Polygon has zero area (collinear or repeated vertices)")

    @property
    def signed_area(self) -> float:
        """Shoelace area: positive when the vertices run counter-clockwise."""
        v = np.asarray(self.vertices)
        return 0.5 * float(_cross(v, np.roll(v, -1, axis=0)).sum())

    def ccw(self) -> tuple[tuple[float, float], ...]:
        """Vertices in counter-clockwise order (the order RVO2 expects for obstacles)."""
        return self.vertices if self.signed_area > 0 else self.vertices[::-1]

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        v = np.asarray(self.vertices)
        return (*map(float, v.min(0)), *map(float, v.max(0)))


Obstacle = Circle | Rect | Polygon


# ----------------------------------------------------------------------------- helpers


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z-component of the 2-D cross product, broadcast over leading axes."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def point_segment_distance(p, a, b) -> np.ndarray:
    """Distance from points ``p`` to segments ``a -> b``; all ``(..., 2)``, broadcast.

    Zero-length segments (a == b) reduce to point-point distance.
    """
    p, a, b = (np.asarray(x, dtype=float) for x in (p, a, b))
    abx, aby = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    apx, apy = p[..., 0] - a[..., 0], p[..., 1] - a[..., 1]
    den = abx * abx + aby * aby
    num = apx * abx + apy * aby
    shape = np.broadcast_shapes(num.shape, den.shape)
    t = np.clip(np.divide(num, den, out=np.zeros(shape), where=den > 0), 0.0, 1.0)
    return np.hypot(apx - t * abx, apy - t * aby)


def segment_segment_distance(a0, a1, b0, b1) -> np.ndarray:
    """Minimum distance between segments ``a0 -> a1`` and ``b0 -> b1``; all ``(..., 2)``.

    0 where they cross; parallel, collinear and zero-length segments are handled by the
    four endpoint-to-segment distances (exact for non-crossing segments in 2-D).
    """
    a0, a1, b0, b1 = (np.asarray(x, dtype=float) for x in (a0, a1, b0, b1))
    ea, eb = a1 - a0, b1 - b0
    s1, s2 = np.sign(_cross(ea, b0 - a0)), np.sign(_cross(ea, b1 - a0))
    s3, s4 = np.sign(_cross(eb, a0 - b0)), np.sign(_cross(eb, a1 - b0))
    crossing = (s1 * s2 < 0) & (s3 * s4 < 0)
    d = np.minimum(
        np.minimum(point_segment_distance(a0, b0, b1), point_segment_distance(a1, b0, b1)),
        np.minimum(point_segment_distance(b0, a0, a1), point_segment_distance(b1, a0, a1)),
    )
    return np.where(crossing, 0.0, d)


def _edge_crossings(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """(N, E) bool: does the +x ray from each point cross each edge (even-odd rule)."""
    return _crossings(points[:, None], edges[None])


def _crossings(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """``_edge_crossings`` broadcast: points (..., 2) against edges (..., 2, 2)."""
    px, py = points[..., 0], points[..., 1]
    ax, ay, bx, by = (edges[..., i, j] for i in (0, 1) for j in (0, 1))
    straddle = (ay > py) != (by > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = ax + (py - ay) * (bx - ax) / (by - ay)
    return straddle & (px < x_at)


def _polygon_edges(vertices: np.ndarray) -> np.ndarray:
    return np.stack([vertices, np.roll(vertices, -1, axis=0)], axis=1)


def points_in_polygon(points, vertices) -> np.ndarray:
    """(N,) bool, even-odd point-in-polygon for ``points`` (N, 2) and ``vertices`` (V, 2).

    Points exactly on the boundary may go either way.
    """
    p = _as_points(points)
    edges = _polygon_edges(np.asarray(vertices, dtype=float))
    return np.logical_xor.reduce(_edge_crossings(p, edges), axis=1)


def _as_points(points, name: str = "points") -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"{name} must have shape (N, 2), got {p.shape}")
    return p


def _directions(angles, n: int) -> np.ndarray:
    a = np.asarray(angles, dtype=float)
    if a.ndim != 2 or a.shape[0] != n:
        raise ValueError(f"angles must have shape (N={n}, R), got {a.shape}")
    return np.stack([np.cos(a), np.sin(a)], axis=-1)


def _ray_disk_t(oc: np.ndarray, d: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Distance along unit rays d (..., R, 2) from origins at offset oc = o - c (..., 1, 2) to
    disks of radius r (..., 1): inf on a miss, 0 from inside."""
    b = (d * oc).sum(-1)  # d . (o - c)
    cc = (oc * oc).sum(-1) - r * r  # > 0 when outside the disk
    disc = b * b - cc
    hit = (disc >= 0) & (b < 0) & (cc > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        # near root -b - sqrt(disc), in the cancellation-free form cc / (-b + sqrt(disc))
        t = np.where(hit, cc / (-b + np.sqrt(np.maximum(disc, 0.0))), np.inf)
    return np.where(cc <= 0, 0.0, t)


def _ray_disks(o: np.ndarray, d: np.ndarray, c: np.ndarray, r: np.ndarray, exclude) -> np.ndarray:
    """(N, R) first-hit distance of unit rays o (N,2), d (N,R,2) against disks c (M,2), r (M,)."""
    oc = o[:, None, :] - c[None]  # (N, M, 2)
    t = _ray_disk_t(oc[:, None, :, :], d[:, :, None, :], r)  # (N, R, M)
    if exclude is not None:
        t = np.where(np.asarray(exclude, dtype=bool)[:, None, :], np.inf, t)
    return t.min(axis=-1, initial=np.inf)


def _ray_disks_near(o, d, c, r, exclude, max_range: float) -> np.ndarray:
    """``_ray_disks`` over only the disks that can be hit within ``max_range``."""
    i, j = near_pairs(o, c, max_range + float(r.max()))
    if exclude is not None:
        keep = j != exclude[i] if exclude.ndim == 1 else ~exclude[i, j]
        i, j = i[keep], j[keep]
    t = _ray_disk_t((o[i] - c[j])[:, None, :], d[i], r[j][:, None])  # (P, R)
    return min_by_row(i, t, len(o))


def _ray_segment_t(wx, wy, dx, dy, ex, ey) -> np.ndarray:
    """Distance along unit rays (dx, dy) to edges a -> a + e, with w = a - o; broadcast.

    Solves o + t d = a + s e; conditions are tested on numerators scaled by sign(denom)
    so that only the hits need a division.
    """
    denom = dx * ey - dy * ex
    sign = np.where(denom < 0, -1.0, 1.0)
    tn = (wx * ey - wy * ex) * sign
    sn = (wx * dy - wy * dx) * sign
    denom = np.abs(denom)
    hit = (denom > PARALLEL_EPS * np.hypot(ex, ey)) & (tn >= 0)
    hit &= (sn >= -EDGE_PARAM_EPS * denom) & (sn <= (1 + EDGE_PARAM_EPS) * denom)
    return np.divide(tn, denom, out=np.full(denom.shape, np.inf), where=hit)


def _ray_segments(o: np.ndarray, d: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """(N, R) first-hit distance of unit rays o (N,2), d (N,R,2) against edges (E,2,2)."""
    ax, ay = edges[:, 0, 0], edges[:, 0, 1]
    ex, ey = edges[:, 1, 0] - ax, edges[:, 1, 1] - ay  # (E,)
    wx, wy = (ax - o[:, 0, None])[:, None], (ay - o[:, 1, None])[:, None]  # (N, 1, E)
    t = _ray_segment_t(wx, wy, d[..., 0, None], d[..., 1, None], ex, ey)  # (N, R, E)
    return t.min(axis=-1, initial=np.inf)


def raycast_disks(origins, angles, centers, radii, exclude=None, max_range=np.inf) -> np.ndarray:
    """Distance along each ray to the first disk hit; ``np.inf`` if none within ``max_range``.

    origins (N, 2), angles (N, R) absolute radians, centers (M, 2), radii (M,),
    exclude (N, M) bool or None (True: origin i ignores disk j, e.g. a robot itself), or
    (N,) int: the one disk each origin ignores (-1 for none).
    A ray whose origin lies inside a (non-excluded) disk reads 0. Returns (N, R).
    With a finite ``max_range`` only the disks within reach are tested (a k-d tree query),
    so a crowd costs (robots x neighbours), not (robots x robots); same result.
    """
    o = _as_points(origins, "origins")
    d = _directions(angles, len(o))
    c = _as_points(centers, "centers")
    r = np.asarray(radii, dtype=float).reshape(len(c))
    ex = None
    if exclude is not None and np.ndim(exclude) == 1 and len(exclude) == len(o):
        ex = np.asarray(exclude, dtype=np.intp)
    elif exclude is not None:
        if np.shape(exclude) != (len(o), len(c)):
            raise ValueError(f"exclude must have shape {(len(o), len(c))} or ({len(o)},), "
                             f"got {np.shape(exclude)}")
        ex = np.asarray(exclude, dtype=bool)
    if np.isfinite(max_range) and len(c) and len(o) * len(c) > NEAR_MIN_PAIRS:
        t = _ray_disks_near(o, d, c, r, ex, float(max_range))
    else:
        if ex is not None and ex.ndim == 1:
            ex = ex[:, None] == np.arange(len(c))[None, :]
        t = _ray_disks(o, d, c, r, ex)
    return np.where(t > max_range, np.inf, t)


def _blockwise(fn, arrays: tuple[np.ndarray, ...], per_row: int):
    """fn over row blocks of ``arrays``, concatenated; None if one block would do."""
    n, step = len(arrays[0]), max(1, CHUNK_ELEMS // max(1, per_row))
    if n <= step:
        return None
    return np.concatenate([fn(*(a[i : i + step] for a in arrays)) for i in range(0, n, step)])


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.flags.writeable = False
    return a


# ------------------------------------------------------------------------------- world


@dataclass(frozen=True)
class World:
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
        }
        for k, v in sets.items():
            object.__setattr__(self, k, v)
        self._poly_starts.flags.writeable = False

    @staticmethod
    def _polygons(obs: tuple[Obstacle, ...]) -> tuple[Polygon, ...]:
        polys = (o.as_polygon() if isinstance(o, Rect) else o for o in obs)
        return tuple(Polygon(p.ccw()) for p in polys if isinstance(p, Polygon))

    @property
    def polygon_obstacles(self) -> tuple[Polygon, ...]:
        """Rects and polygons as CCW Polygons (what RVO2 accepts), in order; no circles."""
        return self._polygons(self.obstacles)

    @property
    def _n_parts(self) -> int:
        return self.n_obstacle_segments + len(self.circle_radii) + 1

    @property
    def _edges(self) -> np.ndarray:
        return self.segments[: self.n_obstacle_segments]

    def inside_bounds(self, points, margin: float = 0.0) -> np.ndarray:
        """(N,) bool: each point lies at least ``margin`` inside the bounds."""
        p = _as_points(points)
        lo, hi = np.array(self.bounds[:2]) + margin, np.array(self.bounds[2:]) - margin
        return ((p >= lo) & (p <= hi)).all(axis=1)

    def _wall_clearance(self, p: np.ndarray) -> np.ndarray:
        x0, y0, x1, y1 = self.bounds
        x, y = p[:, 0], p[:, 1]
        return np.minimum(np.minimum(x - x0, x1 - x), np.minimum(y - y0, y1 - y))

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
        if (out := _blockwise(self.clearance, (p,), self._n_parts)) is not None:
            return out
        d = self._wall_clearance(p)
        if len(self.circle_radii):
            dc = np.hypot(*(p[:, None, :] - self.circle_centers[None]).transpose(2, 0, 1))
            d = np.minimum(d, (dc - self.circle_radii).min(axis=1))
        if self.n_obstacle_segments:
            e = self._edges
            dist = point_segment_distance(p[:, None, :], e[None, :, 0], e[None, :, 1])
            per_poly = np.minimum.reduceat(dist, self._poly_starts, axis=1)  # (N, P)
            inside = np.logical_xor.reduceat(_edge_crossings(p, e), self._poly_starts, axis=1)
            d = np.minimum(d, np.where(inside, -per_poly, per_poly).min(axis=1))
        return d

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
        if (out := _blockwise(self.segment_clearance, (a, b), self._n_parts)) is not None:
            return out
        # Endpoints carry the sign; walls need nothing more, since distance to the boundary
        # of the (convex) bounds is concave along a segment and so is least at an endpoint.
        ca = self.clearance(a) if p0_clearance is None else np.asarray(p0_clearance, float)
        d = np.minimum(ca, self.clearance(b))
        if len(self.circle_radii):
            c = self.circle_centers[None]
            dc = point_segment_distance(c, a[:, None], b[:, None]) - self.circle_radii
            d = np.minimum(d, np.maximum(dc, 0.0).min(axis=1))
        if self.n_obstacle_segments:
            e = self._edges
            ds = segment_segment_distance(a[:, None], b[:, None], e[None, :, 0], e[None, :, 1])
            d = np.minimum(d, ds.min(axis=1))
        return d

    def swept_free(self, p0, p1, radius: float) -> np.ndarray:
        """(N,) bool: a disk of ``radius`` translating p0 -> p1 touches nothing."""
        return self.segment_clearance(p0, p1) >= radius

    def _wall_rays(self, o: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Slab method for a point inside an axis-aligned box (handles infinite bounds)."""
        x0, y0, x1, y1 = self.bounds
        t = np.full(d.shape[:2], np.inf)
        for k, (lo, hi) in enumerate(((x0, x1), (y0, y1))):
            dk, ok = d[..., k], o[:, None, k]
            wall = np.where(dk > 0, hi - ok, lo - ok)
            tk = np.divide(wall, dk, out=np.full(t.shape, np.inf), where=dk != 0)
            t = np.minimum(t, tk)
        return t

    def raycast(self, origins, angles, max_range: float = np.inf) -> np.ndarray:
        """(N, R) distance along each ray to the first obstacle or wall hit.

        origins (N, 2), angles (N, R) absolute radians. ``np.inf`` when nothing is hit
        within ``max_range`` (only possible with infinite bounds or a finite max_range).
        Origins inside an obstacle or outside the bounds read 0 on every ray.
        """
        o, angles = _as_points(origins, "origins"), np.asarray(angles, dtype=float)
        d = _directions(angles, len(o))
        if self._go_near(len(o), max_range):
            return self._near_raycast(o, d, float(max_range))
        per_row = d.shape[1] * self._n_parts
        out = _blockwise(lambda o_, a_: self.raycast(o_, a_, max_range), (o, angles), per_row)
        if out is not None:
            return out
        t = self._wall_rays(o, d)
        if len(self.circle_radii):
            t = np.minimum(t, _ray_disks(o, d, self.circle_centers, self.circle_radii, None))
        if self.n_obstacle_segments:
            t = np.minimum(t, _ray_segments(o, d, self._edges))
        t = np.where((self.clearance(o) < 0)[:, None], 0.0, np.maximum(t, 0.0))
        return np.where(t > max_range, np.inf, t)

    # ------------------------------------------------ queries limited to what is in reach
    # The same per-pair formulas as above, on only the (query, obstacle) pairs a k-d tree
    # finds within reach of each other (``fahpnav.spatial``): the minimum over those pairs is
    # the minimum over all obstacles wherever it is within reach, bit for bit.

    def _go_near(self, n: int, reach: float) -> bool:
        return bool(np.isfinite(reach)) and n * (self._n_parts - 1) > NEAR_MIN_PAIRS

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

    def _near_circles(self, p: np.ndarray, reach: float):
        """(query, circle) pairs with the circle's surface within ``reach`` of p."""
        r = self.circle_radii
        if not len(r):
            return np.zeros(0, np.intp), np.zeros(0, np.intp)
        return near_pairs(p, self.circle_centers, reach + float(r.max()), self._trees[0])

    def _near_edges(self, p: np.ndarray, reach):
        """(query, edge) pairs over every edge of each polygon whose bounding circle is
        within ``reach`` (scalar or per query) of p; rows sorted, grouped by polygon.
        Returns (rows, edges, group starts)."""
        center, radius, counts = self._poly_bounds
        if not len(center):
            z = np.zeros(0, np.intp)
            return z, z, z
        reach = np.broadcast_to(np.asarray(reach, float), (len(p),))
        i, k = near_pairs(p, center, float(reach.max() + radius.max()), self._trees[1])
        keep = np.hypot(*(p[i] - center[k]).T) <= reach[i] + radius[k]
        i, k = i[keep], k[keep]
        cnt = counts[k]
        first = np.cumsum(cnt) - cnt
        e = np.arange(cnt.sum()) - np.repeat(first, cnt) + np.repeat(self._poly_starts[k], cnt)
        return np.repeat(i, cnt), e, first

    def _near_clearance(self, p: np.ndarray, cap: float) -> np.ndarray:
        d = self._wall_clearance(p)
        i, j = self._near_circles(p, cap)
        if len(i):
            dc = np.hypot(*(p[i] - self.circle_centers[j]).T) - self.circle_radii[j]
            d = np.minimum(d, min_by_row(i, dc, len(p)))
        rows, e, first = self._near_edges(p, cap)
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
        i, j = self._near_circles(mid, cap + float(half.max(initial=0.0)))
        if len(i):
            dc = point_segment_distance(self.circle_centers[j], a[i], b[i]) - self.circle_radii[j]
            d = np.minimum(d, min_by_row(i, np.maximum(dc, 0.0), len(a)))
        rows, e, _ = self._near_edges(mid, cap + half)
        if len(rows):
            edges = self._edges[e]
            ds = segment_segment_distance(a[rows], b[rows], edges[:, 0], edges[:, 1])
            d = np.minimum(d, min_by_row(rows, ds, len(a)))
        return d

    def _near_raycast(self, o: np.ndarray, d: np.ndarray, max_range: float) -> np.ndarray:
        t = self._wall_rays(o, d)
        i, j = self._near_circles(o, max_range)
        if len(i):
            tc = _ray_disk_t((o[i] - self.circle_centers[j])[:, None, :], d[i],
                             self.circle_radii[j][:, None])
            t = np.minimum(t, min_by_row(i, tc, len(o)))
        rows, e, _ = self._near_edges(o, max_range)
        if len(rows):
            edges = self._edges[e]
            ax, ay = edges[:, 0, 0], edges[:, 0, 1]
            ex, ey = (edges[:, 1, 0] - ax)[:, None], (edges[:, 1, 1] - ay)[:, None]
            wx, wy = (ax - o[rows, 0])[:, None], (ay - o[rows, 1])[:, None]
            ts = _ray_segment_t(wx, wy, d[rows, :, 0], d[rows, :, 1], ex, ey)
            t = np.minimum(t, min_by_row(rows, ts, len(o)))
        t = np.where((self._near_clearance(o, 0.0) < 0)[:, None], 0.0, np.maximum(t, 0.0))
        return np.where(t > max_range, np.inf, t)

    def nearby(self, center, radius: float) -> World:
        """World with the same bounds and only obstacles whose bbox is within ``radius``."""
        c = np.asarray(center, dtype=float).reshape(2)
        bb = self._bboxes
        gap = np.maximum(np.maximum(bb[:, :2] - c, c - bb[:, 2:]), 0.0)
        keep = np.flatnonzero(np.hypot(gap[:, 0], gap[:, 1]) <= radius)
        return World(self.bounds, tuple(self.obstacles[i] for i in keep))

