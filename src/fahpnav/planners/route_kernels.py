"""Compiled loops (numba) for the route layer: the per-cycle query
(``route.Routes.waypoints``: which robots to plan, then each robot passes the vertices of
its route whose edge tube it is already in, is checked against the tube of the edge it is
on, and is due its periodic check), the string-pulling certificate (``route._slack``), and
the test of segments against parked robots (``route_blockers.Blockers.blocked``).

The one implementation of each. They evaluate ``route_geometry.seg_dist``'s expressions in
the same order (``core.kernels._point_segment``, as the world queries do), with no
fast-math, so the results are numpy's bit for bit (tests/test_route.py checks the
waypoints and the certificate against the numpy code they replaced, kept as the reference
in benchmarks/numpy_route.py, and the blocked segments against a brute-force numpy
definition). For one
robot numpy's per-call overhead was a quarter of a decision: two ``seg_dist`` calls and a
dozen index operations per round of up to ``ADVANCE``, thirty array calls a certificate;
the blocked-segment test built lists of candidate pairs (docs/benchmarks.md).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.kernels import _mn, _point_segment, entry, jit

__all__ = ["pending", "query", "slack", "segments_blocked"]


@entry
def pending(active, cur, blind, cycle, retry):  # pragma: no cover - compiled
    """(M,) the robots of ``active`` (N,) bool to plan this cycle, in order: those with
    no route yet (``cur`` -1), and those without one found (``blind``) whose retry is due
    (``(i + cycle) % retry == 0``)."""
    out = np.empty(len(active), dtype=np.intp)
    m = 0
    for i in range(len(active)):
        if active[i] and (cur[i] < 0 or (blind[i] and (i + cycle) % retry == 0)):
            out[m] = i
            m += 1
    return out[:m]


@entry
def query(p, active, blind, cur, end, P, A, tube, rounds, cycle,
          period):  # pragma: no cover - compiled
    """One cycle's query of the robots ``idx`` of ``active`` with a route (not ``blind``),
    robot ``i`` at ``p[i]``: while its next route entry exists and it lies within
    ``tube`` of the edge to it (``P[c] -> P[c + 1]``, up to ``rounds`` times), move
    ``cur`` on to it, in place. Returns ``idx`` and, for each, ``off``: True where it is
    off the tube of the edge it is on (``A[c] -> P[c]``); ``due``: on it, and its
    periodic check due (``(i + cycle) % period == 0``); ``ahead``: due, with an entry
    after its current one (string pulling may take it). A robot that fails a round fails
    every later one (nothing it is measured by changes), so one robot's rounds are
    numpy's rounds over all robots."""
    n = 0
    idx = np.empty(len(active), dtype=np.intp)
    for i in range(len(active)):
        if active[i] and not blind[i]:
            idx[n] = i
            n += 1
    idx = idx[:n]
    off = np.empty(n, dtype=np.bool_)
    due = np.empty(n, dtype=np.bool_)
    ahead = np.empty(n, dtype=np.bool_)
    for k in range(n):
        i = idx[k]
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
        off[k] = _point_segment(p[i, 0] - A[c, 0], p[i, 1] - A[c, 1], P[c, 0] - A[c, 0],
                                P[c, 1] - A[c, 1]) > tube[c]
        due[k] = (i + cycle) % period == 0 and not off[k]
        ahead[k] = due[k] and c + 1 < end[i]
    return idx, off, due, ahead


@jit
def _cell(u, origin, h, n):  # pragma: no cover - compiled
    """``Raster.bound``'s cell index on one axis, as numpy has it:
    ``clip(floor((u - origin) / h).astype(intp), 0, n - 1)``, where a quotient beyond
    int64 (or NaN) casts to int64's least, which clips to 0."""
    q = (u - origin) / h
    # tested as a float: numba's floor of a float is already an integer, and one beyond
    # int64 (or NaN) has none (the same trap as ``_cells``'s)
    if not (-9223372036854775808.0 <= q < 9223372036854775808.0):
        return 0
    return min(max(int(math.floor(q)), 0), n - 1)


@jit
def _vouch(lb, ox, oy, h, nx, ny, px, py, dx, dy, t, need32, sl, ax, ay, bx, by,
           s):  # pragma: no cover - compiled
    """The margin of the sample at ``t`` of p -> p + d, samples ``s`` apart: the raster's
    lower bound less need (in float32, as numpy subtracts a float from the float32
    raster) or the tube's (``sl`` less the distance to a -> b), the larger (numpy's
    ``maximum``: NaN if either is), less s / 2."""
    x, y = px + t * dx, py + t * dy
    lo = np.float64(lb[_cell(x, ox, h, nx), _cell(y, oy, h, ny)] - need32)
    tube = sl - _point_segment(x - ax, y - ay, bx - ax, by - ay)
    return (lo if (lo >= tube or lo != lo) else tube) - s / 2


@entry
def slack(lb, origin, h, p, w, need, a, b, sl, coarse):  # pragma: no cover - compiled
    """``route._slack`` segment by segment (its docstring): for each p[i] -> w[i], the
    least margin over samples ``coarse`` apart (``coarse``: COARSE x the raster's cell
    ``h``), each sample that cannot vouch for its stretch replaced by the stretch
    resampled min(h, slack) apart; -inf where it is negative. The samples, their
    spacings and their margins are the numpy code's (benchmarks/numpy_route.py keeps
    it as the reference), and a minimum does not depend on the order it is taken in."""
    nx, ny = lb.shape[0], lb.shape[1]
    ox, oy = origin[0], origin[1]
    need32 = np.float32(need)
    out = np.empty(len(p))
    for i in range(len(p)):
        px, py = p[i, 0], p[i, 1]
        dx, dy = w[i, 0] - px, w[i, 1] - py
        ln = math.hypot(dx, dy)
        if not math.isfinite(ln):  # numpy's sample count had none (it raised): no certificate
            out[i] = -np.inf
            continue
        n = int(math.ceil(ln / coarse)) + 1
        big = ln / max(n - 1, 1)
        fine = min(max(sl[i], h / 4), h)
        least = np.inf
        for k in range(n):
            t = k / max(n - 1, 1)
            got = _vouch(lb, ox, oy, h, nx, ny, px, py, dx, dy, t, need32, sl[i], a[i, 0],
                         a[i, 1], b[i, 0], b[i, 1], big)
            if not got < 0:
                least = _mn(least, got)
                continue
            m = int(math.ceil(big / fine)) + 1
            s2 = big / max(m - 1, 1)
            half = big / max(ln, 1e-300)
            for q in range(m):
                t2 = min(max(t + (q / max(m - 1, 1) - 0.5) * half, 0.0), 1.0)
                least = _mn(least, _vouch(lb, ox, oy, h, nx, ny, px, py, dx, dy, t2,
                                          need32, sl[i], a[i, 0], a[i, 1], b[i, 0],
                                          b[i, 1], s2))
        out[i] = least if least >= 0 else -np.inf
    return out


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
