"""Static obstacles: circles, axis-aligned rectangles and simple polygons (frozen,
validated on construction)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.geometry import _cross, segment_segment_distance

__all__ = ["Circle", "Rect", "Polygon", "Obstacle", "AREA_REL_EPS"]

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
    """Simple polygon, vertices in either orientation and in order around it: edges that
    cross or touch other than at their shared corner are refused (a bow-tie was accepted,
    and the route search then read it as a wall round a goal: a new user's trial)."""

    vertices: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        vs = tuple(_pair(v, "Polygon vertex") for v in self.vertices)
        if len(vs) < 3:
            raise ValueError(f"Polygon needs at least 3 vertices, got {len(vs)}")
        object.__setattr__(self, "vertices", vs)
        v = np.asarray(vs)
        _check_simple(v)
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
        (x0, y0), (x1, y1) = v.min(0), v.max(0)
        return (float(x0), float(y0), float(x1), float(y1))


#: Edge pairs tested at a time by ``_check_simple`` (its memory stays bounded).
_BLOCK = 256


def _check_simple(v: np.ndarray) -> None:
    """Raise ValueError naming two edges of the ring ``v`` that cross or touch (exactly),
    not next to each other. Repeated consecutive vertices, and a closing copy of the
    first, are merged first (they make no edge); the message names the user's vertices.
    Edge pairs are pruned by their bounding boxes, a block of edges at a time: a circle
    of 4,000 vertices is checked in a fraction of a second, not 6 s and 2 GB (a review)."""
    n0 = len(v)
    keep = np.ones(n0, bool)
    keep[1:] = np.any(v[1:] != v[:-1], axis=1)
    where = np.flatnonzero(keep)
    while len(where) > 1 and np.array_equal(v[where[-1]], v[0]):
        where = where[:-1]  # a closing copy of the first vertex
    ring = v[where]
    n = len(ring)
    if n < 4:  # a triangle's edges all meet their neighbours (zero area is refused after)
        return
    a0, a1 = ring, np.roll(ring, -1, axis=0)
    lo, hi = np.minimum(a0, a1), np.maximum(a0, a1)
    for s in range(0, n, _BLOCK):
        i = np.arange(s, min(s + _BLOCK, n))
        # boxes that meet (touching counts), of edges j > i + 1 not wrapping round to i
        meet = ((lo[None, :, 0] <= hi[i, None, 0]) & (lo[i, None, 0] <= hi[None, :, 0])
                & (lo[None, :, 1] <= hi[i, None, 1]) & (lo[i, None, 1] <= hi[None, :, 1]))
        j = np.arange(n)[None, :]
        meet &= (j > i[:, None] + 1) & ~((i[:, None] == 0) & (j == n - 1))
        pi, pj = np.nonzero(meet)
        if not len(pi):
            continue
        pi = i[pi]
        hit = np.flatnonzero(segment_segment_distance(a0[pi], a1[pi], a0[pj], a1[pj]) <= 0.0)
        if len(hit):
            k, m = int(pi[hit[0]]), int(pj[hit[0]])
            a, b, c, d = (int(where[x % n]) for x in (k, k + 1, m, m + 1))
            raise ValueError(f"Polygon is self-intersecting: its edge from vertex {a} to {b} "
                             f"and its edge from vertex {c} to {d} cross or touch; give its "
                             "vertices in order around it")


def _reversed(p: Polygon) -> Polygon:
    """``p`` with its vertices counter-clockwise (``Polygon.ccw``), not checked again:
    reversing a simple ring keeps it simple."""
    q = object.__new__(Polygon)
    object.__setattr__(q, "vertices", p.ccw())
    return q


Obstacle = Circle | Rect | Polygon
