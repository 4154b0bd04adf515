"""Compiled loops (numba) for the route layer: the per-cycle query
(``route.Routes.waypoints``: each robot passes the vertices of its route whose edge tube it
is already in, then is checked against the tube of the edge it is on), and the test of
segments against parked robots (``route_blockers.Blockers.blocked``).

The one implementation of each. They evaluate ``route_geometry.seg_dist``'s expressions in
the same order (``core.kernels._point_segment``, as the world queries do), with no
fast-math, so the results are numpy's bit for bit (tests/test_route.py checks the
waypoints against the numpy loop they replaced, kept there as the reference, and the
blocked segments against a brute-force numpy definition). For one robot numpy's per-call
overhead was a quarter of a decision: two ``seg_dist`` calls and a dozen index operations
per round of up to ``ADVANCE``; the blocked-segment test built lists of candidate pairs
(docs/benchmarks.md).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.kernels import _point_segment, entry, jit

__all__ = ["advance", "segments_blocked"]


@entry
def advance(p, idx, cur, end, P, A, tube, rounds):  # pragma: no cover - compiled
    """For each robot ``idx[n]`` at ``p[idx[n]]``: while its next route entry exists and it
    lies within ``tube`` of the edge to it (``P[c] -> P[c + 1]``, up to ``rounds`` times),
    move ``cur`` on to it, in place; then return (len(idx),) True where the robot is off
    the tube of the edge it is on (``A[c] -> P[c]``). A robot that fails a round fails
    every later one (nothing it is measured by changes), so one robot's rounds are
    numpy's rounds over all robots."""
    off = np.empty(len(idx), dtype=np.bool_)
    for n in range(len(idx)):
        i = idx[n]
        c = cur[i]
        for _ in range(rounds):
            if c + 1 >= end[i]:
                break
            if _point_segment(p[i, 0] - P[c, 0], p[i, 1] - P[c, 1], P[c + 1, 0] - P[c, 0],
                              P[c + 1, 1] - P[c, 1]) <= tube[c + 1]:
                c += 1
            else:
                break
        cur[i] = c
        off[n] = _point_segment(p[i, 0] - A[c, 0], p[i, 1] - A[c, 1], P[c, 0] - A[c, 0],
                                P[c, 1] - A[c, 1]) > tube[c]
    return off


@jit
def _cells(u0, u1, origin, h, n):  # pragma: no cover - compiled
    """The first and last of ``n`` cells of side ``h`` from ``origin`` that [u0, u1]
    meets (first > last: none). The quotients are clamped to the grid as floats before
    they become integers: a float beyond int64's range has no integer (numba's floor gave
    one, and an edge 2 ** 63 cells off emptied the scan)."""
    q0 = (u0 - origin) / h
    q1 = (u1 - origin) / h
    if not (q1 >= 0.0 and q0 < n):  # beyond the grid
        return 1, 0
    return int(math.floor(max(q0, 0.0))), int(math.floor(min(q1, n - 1.0)))


@entry
def segments_blocked(a, b, now, goal, centers, lim, lo, h, nx, ny, start, order, reach
                     ):  # pragma: no cover - compiled
    """(S,) True where segment a[s] -> b[s] passes some disk j (centre ``centers[j]``)
    closer than ``lim[j]``, the limit relaxed at an end flagged ``now[s]`` (at a) or
    ``goal[s]`` (at b) to that end's own distance from the centre times (1 - 1e-6):
    ``route_blockers.Blockers.blocked``'s test, in ``route_geometry.seg_dist``'s
    expressions (``_point_segment``). The disks are found in a grid of cells of side
    ``h`` from ``lo`` (``nx`` by ``ny``; cell ``cx * ny + cy`` holds ``order[start[c]:
    start[c + 1]]``): those in the cells that the segment's bounding box meets, widened
    by ``reach`` (no less than every ``lim``) and by 1e-9 of the segment's largest
    coordinate (the distance's rounding grows with the coordinates: a segment 10 ** 7 limits
    long counted a disk just beyond the limit), which holds every disk that can count."""
    out = np.zeros(len(a), dtype=np.bool_)
    for s in range(len(a)):
        ax, ay, bx, by = a[s, 0], a[s, 1], b[s, 0], b[s, 1]
        w = reach + 1e-9 * max(abs(ax), abs(ay), abs(bx), abs(by))
        x0, x1 = _cells(min(ax, bx) - w, max(ax, bx) + w, lo[0], h, nx)
        y0, y1 = _cells(min(ay, by) - w, max(ay, by) + w, lo[1], h, ny)
        out[s] = _segment_blocked(ax, ay, bx, by, now[s], goal[s], centers, lim, ny, start,
                                  order, x0, x1, y0, y1)
    return out


@jit
def _segment_blocked(ax, ay, bx, by, now, goal, centers, lim, ny, start, order, x0, x1, y0,
                     y1):  # pragma: no cover - compiled
    """``segments_blocked`` for one segment a -> b over the cells x0..x1, y0..y1: whether a
    disk in them comes closer than its (relaxed) limit."""
    for cx in range(x0, x1 + 1):
        for cy in range(y0, y1 + 1):
            c = cx * ny + cy
            for k in range(start[c], start[c + 1]):
                j = order[k]
                px, py = centers[j, 0], centers[j, 1]
                m = lim[j]
                if now:
                    m = min(m, math.hypot(ax - px, ay - py) * (1 - 1e-6))
                if goal:
                    m = min(m, math.hypot(bx - px, by - py) * (1 - 1e-6))
                if _point_segment(px - ax, py - ay, bx - ax, by - ay) < m:
                    return True
    return False
