"""Compiled loops (numba) for ``fahpnav.planners.candidates``: the candidates' end points,
the FAHP benefits and candidate weights of every robot's candidates, the swept test against
other robots' disks, and the choice of eq. 20.

They are the one implementation of those steps. They evaluate the numpy expressions they
replaced in the same order, with no fast-math, and return their values bit for bit
(tests/test_scoring.py checks it against ``benchmarks/numpy_scoring.py``, the numpy
formulas kept as the reference). The angles of the moves and of the goal are computed by
the caller with numpy's ``arctan2``: numpy's vectorised arc tangent (SIMD on this machine)
need not round as the C library's does (2.5% of a million random pairs differ in the last
bit), and a candidate's rotation benefit would change with it. The matrix products with
W_obj stay with numpy too (BLAS may fuse multiply and add).

For one robot, numpy's per-call overhead was most of a decision: about 70 small array
operations per ``evaluate`` (docs/benchmarks.md, "FAHP decision cost, one robot alone").
"""

from __future__ import annotations

import math

import numpy as np

from ..core.kernels import _point_segment, entry, jit

__all__ = ["benefits", "candidate_points", "choose", "disks_blocked_all", "disks_blocked_pairs"]


@jit
def _wrap(a):  # pragma: no cover - compiled
    """``geometry.wrap_angle`` for one angle: numba's float ``%`` is Python's, which is
    numpy's (fmod, then the divisor's sign)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


@jit
def _clip01(x):  # pragma: no cover - compiled
    """``np.clip(x, 0, 1)``: NaN stays NaN."""
    if x < 0.0:
        return 0.0
    if x > 1.0:
        return 1.0
    return x


@entry
def candidate_points(est, goals, steps, dirs):  # pragma: no cover - compiled
    """``candidates.candidate_points``: the move end points (N, 1 + R, 2), the goal-ward
    step first (the goal itself when within a step), then the rays' (``dirs`` (N, R, 2)
    their unit vectors) at one step; and (N,) whether the goal is within the step. The
    numpy expressions' values: the distance by ``hypot`` (numpy's is the C library's),
    the unit vector 0 on the goal (``unit_vectors``)."""
    n, r = dirs.shape[0], dirs.shape[1]
    pts = np.empty((n, r + 1, 2))
    reach = np.empty(n, dtype=np.bool_)
    for i in range(n):
        ex, ey, s = est[i, 0], est[i, 1], steps[i]
        tx, ty = goals[i, 0] - ex, goals[i, 1] - ey
        d = math.hypot(tx, ty)
        reach[i] = d <= s
        if reach[i]:
            pts[i, 0, 0], pts[i, 0, 1] = goals[i, 0], goals[i, 1]
        else:
            ux, uy = (tx / d, ty / d) if d > 0 else (0.0, 0.0)
            pts[i, 0, 0], pts[i, 0, 1] = ex + ux * s, ey + uy * s
        for j in range(r):
            pts[i, j + 1, 0] = ex + s * dirs[i, j, 0]
            pts[i, j + 1, 1] = ey + s * dirs[i, j, 1]
    return pts, reach


@entry
def choose(feasible, scores, tol):  # pragma: no cover - compiled
    """``candidates.choose_moves``: per robot the lowest index whose feasible score is
    within ``tol`` of the best, or -1 where none is feasible or the best is not finite
    (numpy's maximum: a NaN score makes the best NaN)."""
    n, k = scores.shape[0], scores.shape[1]
    out = np.full(n, -1, dtype=np.int64)
    for i in range(n):
        best = -np.inf
        for j in range(k):
            v = scores[i, j] if feasible[i, j] else -np.inf
            if v > best or v != v:
                best = v
                if v != v:
                    break
        if not math.isfinite(best):
            continue
        for j in range(k):
            if (scores[i, j] if feasible[i, j] else -np.inf) >= best - tol:
                out[i] = j
                break
    return out


@entry
def benefits(est, pts, goals, headings, readings, dirs, radii, ranges, steps, feas,
             goal_tol, move_ang, face_ang):  # pragma: no cover - compiled
    """The three benefits of each move and of holding, ``b`` (N, K + 1, 3) (distance,
    safety, rotation; the hold last), W_candi of the moves ``wc`` (N, K, 3) (eqs. 16-19,
    zero benefits where infeasible) and the hold's weights (N, 3), as
    ``candidates.evaluate`` defines them. ``dirs`` (N, R, 2) are the rays' unit vectors,
    ``move_ang`` and ``face_ang`` (N, K + 1) the arc tangents of each point's move from
    ``est`` and of its offset to the goal."""
    n, k = pts.shape[0], pts.shape[1]
    nr = readings.shape[1]
    b = np.empty((n, k + 1, 3))
    wc = np.empty((n, k, 3))
    hold_w = np.empty((n, 3))
    for i in range(n):
        ex, ey = est[i, 0], est[i, 1]
        gx, gy = goals[i, 0], goals[i, 1]
        span = ranges[i] - radii[i]
        if not span >= 1e-12:  # np.maximum(span, 1e-12): NaN stays NaN
            span = span if span != span else 1e-12
        d0 = math.hypot(gx - ex, gy - ey)
        for c in range(k + 1):
            px, py = (pts[i, c, 0], pts[i, c, 1]) if c < k else (ex, ey)
            g2 = np.inf
            for r in range(nr):
                rd = readings[i, r]
                if np.isfinite(rd):
                    dx = px - (ex + rd * dirs[i, r, 0])
                    dy = py - (ey + rd * dirs[i, r, 1])
                    v = dx * dx + dy * dy
                    if v < g2 or v != v:
                        g2 = v
            b[i, c, 1] = _clip01((math.sqrt(g2) - radii[i]) / span)
            fx, fy = gx - px, gy - py
            dc = math.sqrt(fx * fx + fy * fy)
            b[i, c, 0] = _clip01((d0 - dc + steps[i]) / (2 * steps[i]))
            heading = move_ang[i, c] if c < k else headings[i]
            if math.hypot(fx, fy) <= goal_tol:
                b[i, c, 2] = 1.0
            else:
                b[i, c, 2] = (math.pi - abs(_wrap(face_ang[i, c] - heading))) / math.pi
        for o in range(3):
            tot = 0.0
            for c in range(k):  # numpy's sum over a middle axis: in order
                tot += b[i, c, o] if feas[i, c] else 0.0
            for c in range(k):
                bm = b[i, c, o] if feas[i, c] else 0.0
                wc[i, c, o] = bm / tot if tot > 0 else 1.0 / k
            hold_w[i, o] = b[i, k, o] / tot if tot > 0 else 1.0 / k
    return b, wc, hold_w


@jit
def _blocked(origin, points, radii, centers, disk_radii, scale, i, j, hit):  # pragma: no cover
    """Robot i's moves that come closer than allowed to disk j (``disks_clear``'s rule)
    add one to ``hit[i, k]``."""
    ox, oy = origin[i, 0], origin[i, 1]
    apx, apy = centers[j, 0] - ox, centers[j, 1] - oy
    touch = radii[i] + disk_radii[j]
    now = math.hypot(apx, apy) * (1 - 1e-9)
    low = now if (now > touch or now != now) else touch      # np.maximum
    need = scale * touch
    need = need if (need < low or need != need) else low      # np.minimum
    for c in range(points.shape[1]):
        d = _point_segment(apx, apy, points[i, c, 0] - ox, points[i, c, 1] - oy)
        if d < need:
            hit[i, c] += 1


@entry
def disks_blocked_pairs(origin, points, radii, centers, disk_radii, scale, pi, pj
                        ):  # pragma: no cover - compiled
    """(N, K) how many disks block each move, over the (robot, disk) pairs ``pi``, ``pj``."""
    hit = np.zeros((points.shape[0], points.shape[1]), np.intp)
    for p in range(pi.shape[0]):
        _blocked(origin, points, radii, centers, disk_radii, scale, pi[p], pj[p], hit)
    return hit


@entry
def disks_blocked_all(origin, points, radii, centers, disk_radii, scale, exclude
                      ):  # pragma: no cover - compiled
    """``disks_blocked_pairs`` over every (robot i, disk j != exclude[i]) pair."""
    hit = np.zeros((points.shape[0], points.shape[1]), np.intp)
    for i in range(points.shape[0]):
        for j in range(centers.shape[0]):
            if j != exclude[i]:
                _blocked(origin, points, radii, centers, disk_radii, scale, i, j, hit)
    return hit
