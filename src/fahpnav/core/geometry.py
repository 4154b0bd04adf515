"""Pure 2-D geometry, vectorised over points, rays and segments: distances between points
and segments, segment pairs, polygon containment, and ray casts against disks and edges.

Lengths are in the caller's units (pixels or metres); angles are absolute radians. Points
are ``(N, 2)`` float arrays, segments ``(..., 2, 2)`` as ``[[x0, y0], [x1, y1]]``. A ray
that hits nothing reads ``inf``.
"""

from __future__ import annotations

import numpy as np

from . import kernels
from .spatial import near_pairs

__all__ = ["wrap_angle", "unit_vectors", "raycast_disks", "point_segment_distance",
           "segment_segment_distance",
           "points_in_polygon", "PARALLEL_EPS", "EDGE_PARAM_EPS",
           "NEAR_MIN_PAIRS", "norms"]


def wrap_angle(a):
    """Angles (radians, arrays or floats) wrapped into [-pi, pi)."""
    return (a + np.pi) % (2 * np.pi) - np.pi


# A ray is treated as parallel to an edge (no hit) when |sin(angle between them)| is below
# this; a ray grazing along an edge is still stopped by the neighbouring edges at its ends.
PARALLEL_EPS = 1e-12
# Slack on the edge parameter s in [0, 1]: a ray through a vertex shared by two edges must
# not slip between them because of rounding in s.
EDGE_PARAM_EPS = 1e-9
# Above this many (query x object) pairs, a query with a finite reach asks a k-d tree which
# objects are within reach (``fahpnav.spatial``) instead of testing every pair.
NEAR_MIN_PAIRS = 4096
# A polygon whose |area| is below this fraction of its squared bounding-box diagonal is


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z-component of the 2-D cross product, broadcast over leading axes."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def point_segment_distance(p, a, b) -> np.ndarray:
    """Distance from points ``p`` to segments ``a -> b``; all ``(..., 2)``, broadcast.

    Zero-length segments (a == b) reduce to point-point distance.
    """
    p, a, b = np.asarray(p, dtype=float), np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    abx, aby = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    return _to_segment(p[..., 0] - a[..., 0], p[..., 1] - a[..., 1], abx, aby,
                       abx * abx + aby * aby)


def _to_segment(apx, apy, abx, aby, den) -> np.ndarray:
    """``point_segment_distance`` from the offsets ap = p - a, the segment ab = b - a and
    its squared length ``den``, for callers that share them."""
    num = apx * abx + apy * aby  # broadcast over p and the segments: den's shape within
    t = np.divide(num, den, out=np.zeros(num.shape), where=den > 0)
    np.clip(t, 0.0, 1.0, out=t)
    return np.hypot(apx - t * abx, apy - t * aby)


def segment_segment_distance(a0, a1, b0, b1) -> np.ndarray:
    """Minimum distance between segments ``a0 -> a1`` and ``b0 -> b1``; all ``(..., 2)``.

    0 where they cross; parallel, collinear and zero-length segments are handled by the
    four endpoint-to-segment distances (exact for non-crossing segments in 2-D).
    """
    a0, a1, b0, b1 = (np.asarray(x, dtype=float) for x in (a0, a1, b0, b1))
    ea, eb = a1 - a0, b1 - b0
    w1, w2, w3, w4 = b0 - a0, b1 - a0, a0 - b0, a1 - b0  # each end from the other's start
    s1, s2 = np.sign(_cross(ea, w1)), np.sign(_cross(ea, w2))
    s3, s4 = np.sign(_cross(eb, w3)), np.sign(_cross(eb, w4))
    crossing = (s1 * s2 < 0) & (s3 * s4 < 0)
    eax, eay, ebx, eby = ea[..., 0], ea[..., 1], eb[..., 0], eb[..., 1]
    la, lb = eax * eax + eay * eay, ebx * ebx + eby * eby
    d = np.minimum(
        np.minimum(_to_segment(w3[..., 0], w3[..., 1], ebx, eby, lb),
                   _to_segment(w4[..., 0], w4[..., 1], ebx, eby, lb)),
        np.minimum(_to_segment(w1[..., 0], w1[..., 1], eax, eay, la),
                   _to_segment(w2[..., 0], w2[..., 1], eax, eay, la)),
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


def norms(v) -> np.ndarray:
    """The lengths of 2-D vectors ``v`` (..., 2): ``np.linalg.norm(v, axis=-1)`` bit for
    bit (numpy's is ``sqrt(add.reduce(v * v, axis))``, and the sum of two is one
    addition in this order; tests/test_world.py), without its dispatch: a third of
    the cost on the few robots of the paper's scenes, where the simulator and the
    planners take several such norms a cycle (float64 out, as their arrays are)."""
    v = np.asarray(v, dtype=float)
    x, y = v[..., 0], v[..., 1]
    return np.sqrt(x * x + y * y)


def unit_vectors(v, lengths) -> np.ndarray:
    """``v / lengths`` row by row, and 0 where a length is not positive (a robot on its
    goal has no direction): ``v`` (N, 2), ``lengths`` (N,) the caller's own (``norms`` or
    ``np.hypot``, which may round differently), so each caller keeps its values bit for
    bit."""
    v = np.asarray(v, dtype=float)
    n = np.asarray(lengths, dtype=float)[:, None]
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def _directions(angles, n: int) -> np.ndarray:
    a = np.asarray(angles, dtype=float)
    if a.ndim != 2 or a.shape[0] != n:
        raise ValueError(f"angles must have shape (N={n}, R), got {a.shape}")
    return np.stack([np.cos(a), np.sin(a)], axis=-1)


def _given_directions(dirs, n: int) -> np.ndarray:
    """A caller's ``_directions`` (N, R, 2), checked (the compiled loops index without
    bounds checks) and C-contiguous."""
    d = np.ascontiguousarray(dirs, dtype=float)
    if d.ndim != 3 or d.shape[0] != n or d.shape[2] != 2:
        raise ValueError(f"dirs must have shape (N={n}, R, 2), got {d.shape}")
    return d


def _ray_disks_near(o, d, c, r, exclude, max_range: float) -> np.ndarray:
    """``raycast_disks`` over only the disks that can be hit within ``max_range``."""
    i, j = near_pairs(o, c, max_range + float(r.max()))
    if exclude is not None:
        keep = j != exclude[i] if exclude.ndim == 1 else ~exclude[i, j]
        i, j = i[keep], j[keep]
    return kernels.ray_disks_pairs(o, d, c, r, i, j)


def raycast_disks(origins, angles, centers, radii, exclude=None, max_range=np.inf,
                  dirs=None) -> np.ndarray:
    """Distance along each ray to the first disk hit; ``np.inf`` if none within ``max_range``.

    origins (N, 2), angles (N, R) absolute radians, centers (M, 2), radii (M,),
    exclude (N, M) bool or None (True: origin i ignores disk j, e.g. a robot itself), or
    (N,) int: the one disk each origin ignores (-1 for none).
    A ray whose origin lies inside a (non-excluded) disk reads 0. Returns (N, R).
    With a finite ``max_range`` only the disks within reach are tested (a k-d tree query),
    so a crowd costs (robots x neighbours), not (robots x robots); same result. ``dirs``:
    the angles' unit vectors (N, R, 2), if the caller has them.
    """
    o = _as_points(origins, "origins")
    d = _directions(angles, len(o)) if dirs is None else _given_directions(dirs, len(o))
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
        if ex is None:
            ex = np.zeros((len(o), len(c)), dtype=bool)
        elif ex.ndim == 1:
            ex = ex[:, None] == np.arange(len(c))[None, :]
        t = kernels.ray_disks_all(o, np.ascontiguousarray(d), c, r, ex)
    return np.where(t > max_range, np.inf, t)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.flags.writeable = False
    return a
