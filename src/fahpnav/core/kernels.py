"""Compiled loops (numba) for the static world's queries: point clearance, swept-segment
clearance and ray casts against circles, polygon edges and walls; and the LiDAR's ray casts
against other robots' disks (``geometry.raycast_disks``: ``ray_disks_all``, ``_pairs``).

They are the one implementation of those queries (``World.clearance``,
``segment_clearance``, ``raycast``): over every obstacle in small scenes (the ``*_all``
loops), over the (query, obstacle) pairs a k-d tree finds within reach in large ones (the
``*_pairs`` loops; ``fahpnav.sim.world_near`` finds the pairs). Both share the per-pair
functions below, which evaluate the same floating-point expressions in the same order as
the vectorised numpy formulas they replace (``fahpnav.core.geometry``'s
``point_segment_distance``, ``segment_segment_distance``, ``_crossings``, and the ray-disk
formula ``_ray_disk_t``; all of them, the ray-edge formula included, kept as the reference
in ``benchmarks/numpy_world.py``), with no fast-math, and take minima as numpy's ``minimum``
does (``_mn``: NaN propagates; of two equal values the second). The values are the numpy
ones bit for bit (tests/test_kernels.py checks it on random scenes); only the sign of a
zero may differ, where numpy's vectorised reduction picks -0.0 or 0.0 otherwise (a point
on an edge two polygons share), which no comparison tells apart. They cost a fraction of
numpy's time where its per-call overhead dominated (docs/benchmarks.md, "Compiled world
queries").

Directions (cos, sin of the ray angles) are computed by the caller with numpy: numpy's
vectorised sine and cosine need not round like the C library's.

Compiled on first use and cached on disk (``cache=True``): a fresh install pays the
compilation once (seconds), later processes load it.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit

__all__ = ["clearance_all", "segment_clearance_all", "raycast_all", "clearance_pairs",
           "segment_clearance_pairs", "raycast_pairs"]

_INF = np.inf


def jit(fn):
    """Compiled, and cached on disk where numba finds a writable place (beside this file,
    else the user's cache); with none (a read-only install and no home), compiled in
    memory by every process instead of failing."""
    try:
        return njit(cache=True, nogil=True)(fn)
    except RuntimeError:  # numba: "cannot cache function ...: no locator available"
        return njit(nogil=True)(fn)


def entry(fn):
    """``jit`` for a function called from Python, through a wrapper that raises a Ctrl-C
    that came while it ran as ``KeyboardInterrupt``: numba returns with the interrupt
    pending, which Python reports as a ``SystemError`` caused by it (the CLI then said
    "internal error" instead of "interrupted")."""
    compiled = jit(fn)

    @functools.wraps(fn)
    def call(*args):
        try:
            return compiled(*args)
        except SystemError as exc:
            if isinstance(exc.__cause__, KeyboardInterrupt):
                raise exc.__cause__ from None
            raise

    return call


# ---------------------------------------------------------------- one pair


@jit
def _mn(a, b):  # pragma: no cover - compiled
    """numpy's ``minimum(a, b)``: NaN if either is (an unknown position stays unknown,
    never "clear"), else b unless a < b (so minimum(-0.0, 0.0) is 0.0), which Python's
    ``min`` is not (it keeps a and skips a NaN b)."""
    return a if (a < b or a != a) else b


@jit
def _sign(x):  # pragma: no cover - compiled
    return 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)


@jit
def _point_segment(apx, apy, abx, aby):  # pragma: no cover - compiled
    """``geometry._to_segment`` for one pair: ap = p - a, ab = b - a."""
    den = abx * abx + aby * aby
    num = apx * abx + apy * aby
    t = num / den if den > 0 else 0.0
    if t < 0.0:
        t = 0.0
    elif t > 1.0:
        t = 1.0
    return math.hypot(apx - t * abx, apy - t * aby)


@jit
def _segment_segment(a0x, a0y, a1x, a1y, b0x, b0y, b1x, b1y):  # pragma: no cover
    """``geometry.segment_segment_distance`` for one pair of segments."""
    eax, eay, ebx, eby = a1x - a0x, a1y - a0y, b1x - b0x, b1y - b0y
    w1x, w1y, w2x, w2y = b0x - a0x, b0y - a0y, b1x - a0x, b1y - a0y
    w3x, w3y, w4x, w4y = a0x - b0x, a0y - b0y, a1x - b0x, a1y - b0y
    s1 = _sign(eax * w1y - eay * w1x)
    s2 = _sign(eax * w2y - eay * w2x)
    s3 = _sign(ebx * w3y - eby * w3x)
    s4 = _sign(ebx * w4y - eby * w4x)
    if s1 * s2 < 0 and s3 * s4 < 0:
        return 0.0
    return _mn(_mn(_point_segment(w3x, w3y, ebx, eby), _point_segment(w4x, w4y, ebx, eby)),
               _mn(_point_segment(w1x, w1y, eax, eay), _point_segment(w2x, w2y, eax, eay)))


@jit
def _wall_clear(px, py, bounds):  # pragma: no cover - compiled
    return _mn(_mn(px - bounds[0], bounds[2] - px), _mn(py - bounds[1], bounds[3] - py))


@jit
def _disk_clear(px, py, centers, radii, j):  # pragma: no cover - compiled
    return math.hypot(px - centers[j, 0], py - centers[j, 1]) - radii[j]


@jit
def _polygon_clear(px, py, edges, lo, hi):  # pragma: no cover - compiled
    """Signed distance to the polygon of edges lo..hi - 1: negative inside (even-odd)."""
    per = _INF
    inside = False
    for e in range(lo, hi):
        ax, ay, bx, by = edges[e, 0, 0], edges[e, 0, 1], edges[e, 1, 0], edges[e, 1, 1]
        per = _mn(per, _point_segment(px - ax, py - ay, bx - ax, by - ay))
        if (ay > py) != (by > py) and px < ax + (py - ay) * (bx - ax) / (by - ay):
            inside = not inside
    return -per if inside else per


@jit
def _disk_segment(ax, ay, bx, by, centers, radii, j):  # pragma: no cover - compiled
    dc = _point_segment(centers[j, 0] - ax, centers[j, 1] - ay, bx - ax, by - ay) - radii[j]
    return 0.0 if dc <= 0.0 else dc  # numpy's maximum(dc, 0.0): -0.0 becomes 0.0


@jit
def _polygon_segment(ax, ay, bx, by, edges, lo, hi):  # pragma: no cover - compiled
    d = _INF
    for e in range(lo, hi):
        d = _mn(d, _segment_segment(ax, ay, bx, by, edges[e, 0, 0], edges[e, 0, 1],
                                    edges[e, 1, 0], edges[e, 1, 1]))
    return d


@jit
def _wall_ray(ox, oy, dx, dy, bounds):  # pragma: no cover - compiled
    """The slab method from inside the bounds (infinite bounds read inf)."""
    t = _INF
    for k in range(2):
        dk = dx if k == 0 else dy
        ok = ox if k == 0 else oy
        wall = bounds[k + 2] - ok if dk > 0 else bounds[k] - ok
        t = _mn(t, wall / dk if dk != 0 else _INF)
    return t


@jit
def _disk_ray(ox, oy, dx, dy, centers, radii, j):  # pragma: no cover - compiled
    ocx, ocy = ox - centers[j, 0], oy - centers[j, 1]
    b = dx * ocx + dy * ocy
    cc = (ocx * ocx + ocy * ocy) - radii[j] * radii[j]
    if cc <= 0:
        return 0.0
    disc = b * b - cc
    return cc / (-b + math.sqrt(disc)) if disc >= 0 and b < 0 else _INF


@jit
def _polygon_ray(ox, oy, dx, dy, edges, lo, hi, eps):  # pragma: no cover - compiled
    """``eps``: (``geometry.PARALLEL_EPS``, ``geometry.EDGE_PARAM_EPS``), passed in (numba
    would freeze another module's constants into its disk cache)."""
    par, slack = eps[0], eps[1]
    t = _INF
    for e in range(lo, hi):
        ax, ay = edges[e, 0, 0], edges[e, 0, 1]
        ex, ey = edges[e, 1, 0] - ax, edges[e, 1, 1] - ay
        wx, wy = ax - ox, ay - oy
        den = dx * ey - dy * ex
        sign = -1.0 if den < 0 else 1.0
        tn = (wx * ey - wy * ex) * sign
        sn = (wx * dy - wy * dx) * sign
        den = abs(den)
        if (den > par * math.hypot(ex, ey) and tn >= 0
                and sn >= -slack * den and sn <= (1 + slack) * den):
            t = _mn(t, tn / den)
    return t


@jit
def _finish_ray(t, inside, max_range):  # pragma: no cover - compiled
    if inside or t <= 0.0:  # numpy's maximum(t, 0.0): -0.0 becomes 0.0
        t = 0.0
    return _INF if t > max_range else t


# ---------------------------------------------------------------- every obstacle
# A polygon is skipped where its bounding circle (``pc``, ``pr``: ``World._poly_bounds``)
# shows that it cannot bring the minimum found so far down: its every point is at least
# the circle's distance less its radius away, taken ``_BOUND_SLACK`` (relative) short of
# it for rounding. A skipped polygon's value is larger than the minimum, which ``_mn``
# would have kept; NaN fails every test, so it is never skipped. The same results bit for
# bit, with one exception in principle: where the per-edge test's rounding would put a
# polygon nearer than it is -- a segment end within rounding of an edge's supporting
# line, far beyond the edge, read as a crossing (0) -- the skip gives the true value
# instead. Sim III's maps: a candidate move's swept test met every edge of every shelf
# (docs/benchmarks.md, "Small scenes").
_BOUND_SLACK = 1e-7
#: A ray's hit on an edge within 1e-10 rad of parallel to it is computed with a relative
#: error up to about 2 eps / PARALLEL_EPS = 4.4e-4 of its distance (``_polygon_ray``
#: takes edges down to 1e-12 rad): the ray's bound is this much short, so that no such
#: hit is skipped (an independent review's near-parallel case, tests/test_kernels.py).
_RAY_SLACK = 1e-2


@jit
def _below(dist, r):  # pragma: no cover - compiled
    """A lower bound of the distance to a polygon within ``r`` of a point ``dist`` away."""
    return dist - r - _BOUND_SLACK * (dist + r + 1.0)


@jit
def _ray_misses(ox, oy, dx, dy, cx, cy, r, t):  # pragma: no cover - compiled
    """The ray o + s d (s >= 0, |d| = 1) cannot meet the circle (c, r) before ``t``."""
    wx, wy = cx - ox, cy - oy
    dist = math.hypot(wx, wy)
    pad = _RAY_SLACK * (dist + r + 1.0)  # ``_below``'s slack, a ray's
    if dist - r - pad > t:  # every point of it farther than t
        return True
    if wx * dx + wy * dy < -(r + pad):  # behind the origin
        return True
    # the line passes it by (a hit is taken up to 1e-9 of an edge's length past its end)
    return abs(wx * dy - wy * dx) > r + _BOUND_SLACK * (dist + r + 1.0)


@entry
def clearance_all(p, bounds, centers, radii, edges, starts, ends, pc, pr):  # pragma: no cover
    """``World.clearance`` over every obstacle: p (N, 2); bounds (4,); circles (C, 2),
    (C,); polygon q's edges (E, 2, 2) are ``starts[q]`` .. ``ends[q] - 1``, its bounding
    circle ``pc[q]``, ``pr[q]``."""
    out = np.empty(p.shape[0])
    for i in range(p.shape[0]):
        px, py = p[i, 0], p[i, 1]
        d = _wall_clear(px, py, bounds)
        for j in range(radii.shape[0]):
            d = _mn(d, _disk_clear(px, py, centers, radii, j))
        for q in range(starts.shape[0]):
            # a lower bound inside too: the polygon's rim is no farther than the circle's
            if _below(math.hypot(px - pc[q, 0], py - pc[q, 1]), pr[q]) > d:
                continue
            d = _mn(d, _polygon_clear(px, py, edges, starts[q], ends[q]))
        out[i] = d
    return out


@entry
def segment_clearance_all(a, b, ca, cb, centers, radii, edges, starts, ends, pc,
                          pr):  # pragma: no cover - compiled
    """``World.segment_clearance`` over every obstacle, given the endpoints' clearances
    ``ca``, ``cb`` (N,): segments a -> b, (N, 2) each."""
    out = np.empty(a.shape[0])
    for i in range(a.shape[0]):
        ax, ay, bx, by = a[i, 0], a[i, 1], b[i, 0], b[i, 1]
        d = _mn(ca[i], cb[i])
        for j in range(radii.shape[0]):
            d = _mn(d, _disk_segment(ax, ay, bx, by, centers, radii, j))
        for q in range(starts.shape[0]):
            gap = _point_segment(pc[q, 0] - ax, pc[q, 1] - ay, bx - ax, by - ay)
            if _below(gap, pr[q]) > d:
                continue
            d = _mn(d, _polygon_segment(ax, ay, bx, by, edges, starts[q], ends[q]))
        out[i] = d
    return out


@entry
def raycast_all(o, d, bounds, centers, radii, edges, starts, ends, pc, pr, inside,
                max_range, eps):  # pragma: no cover - compiled
    """``World.raycast`` over every obstacle: origins o (N, 2), unit directions d (N, R, 2),
    ``inside`` (N,) bool: the origin is in an obstacle or outside the bounds (reads 0)."""
    out = np.empty((d.shape[0], d.shape[1]))
    for i in range(d.shape[0]):
        ox, oy = o[i, 0], o[i, 1]
        for r in range(d.shape[1]):
            dx, dy = d[i, r, 0], d[i, r, 1]
            t = _wall_ray(ox, oy, dx, dy, bounds)
            for j in range(radii.shape[0]):
                t = _mn(t, _disk_ray(ox, oy, dx, dy, centers, radii, j))
            for q in range(starts.shape[0]):
                if _ray_misses(ox, oy, dx, dy, pc[q, 0], pc[q, 1], pr[q], t):
                    continue
                t = _mn(t, _polygon_ray(ox, oy, dx, dy, edges, starts[q], ends[q], eps))
            out[i, r] = _finish_ray(t, inside[i], max_range)
    return out


# ---------------------------------------------------------------- the pairs within reach
# (ci, cj): query ci[k] against circle cj[k]; (pi, pk): query pi[k] against polygon pk[k].


@entry
def clearance_pairs(p, bounds, centers, radii, ci, cj, edges, starts, ends, pi,
                    pk):  # pragma: no cover - compiled
    """``clearance_all`` over the given pairs only (exact where the nearest obstacle is
    among them)."""
    out = np.empty(p.shape[0])
    for i in range(p.shape[0]):
        out[i] = _wall_clear(p[i, 0], p[i, 1], bounds)
    for k in range(ci.shape[0]):
        i = ci[k]
        out[i] = _mn(out[i], _disk_clear(p[i, 0], p[i, 1], centers, radii, cj[k]))
    for k in range(pi.shape[0]):
        i, q = pi[k], pk[k]
        out[i] = _mn(out[i], _polygon_clear(p[i, 0], p[i, 1], edges, starts[q], ends[q]))
    return out


@entry
def segment_clearance_pairs(a, b, ca, cb, centers, radii, ci, cj, edges, starts, ends, pi,
                            pk):  # pragma: no cover - compiled
    """``segment_clearance_all`` over the given pairs only."""
    out = np.empty(a.shape[0])
    for i in range(a.shape[0]):
        out[i] = _mn(ca[i], cb[i])
    for k in range(ci.shape[0]):
        i = ci[k]
        out[i] = _mn(out[i], _disk_segment(a[i, 0], a[i, 1], b[i, 0], b[i, 1], centers,
                                           radii, cj[k]))
    for k in range(pi.shape[0]):
        i, q = pi[k], pk[k]
        out[i] = _mn(out[i], _polygon_segment(a[i, 0], a[i, 1], b[i, 0], b[i, 1], edges,
                                              starts[q], ends[q]))
    return out


@entry
def raycast_pairs(o, d, bounds, centers, radii, ci, cj, edges, starts, ends, pi, pk, inside,
                  max_range, eps):  # pragma: no cover - compiled
    """``raycast_all`` over the given pairs only."""
    n, nr = d.shape[0], d.shape[1]
    t = np.empty((n, nr))
    for i in range(n):
        for r in range(nr):
            t[i, r] = _wall_ray(o[i, 0], o[i, 1], d[i, r, 0], d[i, r, 1], bounds)
    for k in range(ci.shape[0]):
        i = ci[k]
        for r in range(nr):
            t[i, r] = _mn(t[i, r], _disk_ray(o[i, 0], o[i, 1], d[i, r, 0], d[i, r, 1],
                                             centers, radii, cj[k]))
    for k in range(pi.shape[0]):
        i, q = pi[k], pk[k]
        for r in range(nr):
            t[i, r] = _mn(t[i, r], _polygon_ray(o[i, 0], o[i, 1], d[i, r, 0], d[i, r, 1],
                                                edges, starts[q], ends[q], eps))
    for i in range(n):
        for r in range(nr):
            t[i, r] = _finish_ray(t[i, r], inside[i], max_range)
    return t


# ---------------------------------------------------------------- rays against robots' disks


@entry
def ray_disks_all(o, d, centers, radii, skip):  # pragma: no cover - compiled
    """``geometry.raycast_disks`` before its range cut: (N, R) first hit of rays o (N, 2),
    d (N, R, 2) on every disk j with ``skip[i, j]`` False; inf on a miss, 0 from inside."""
    n, nr = d.shape[0], d.shape[1]
    t = np.full((n, nr), _INF)
    for i in range(n):
        for j in range(radii.shape[0]):
            if not skip[i, j]:
                for r in range(nr):
                    t[i, r] = _mn(t[i, r], _disk_ray(o[i, 0], o[i, 1], d[i, r, 0], d[i, r, 1],
                                                     centers, radii, j))
    return t


@entry
def ray_disks_pairs(o, d, centers, radii, pi, pj):  # pragma: no cover - compiled
    """``ray_disks_all`` over the (origin pi[k], disk pj[k]) pairs only."""
    n, nr = d.shape[0], d.shape[1]
    t = np.full((n, nr), _INF)
    for k in range(pi.shape[0]):
        i = pi[k]
        for r in range(nr):
            t[i, r] = _mn(t[i, r], _disk_ray(o[i, 0], o[i, 1], d[i, r, 0], d[i, r, 1],
                                             centers, radii, pj[k]))
    return t
