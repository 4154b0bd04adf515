"""The safety record's robot-pair test compiled (numba): every pair of a small fleet in one
loop, instead of a k-d tree and some twenty numpy calls per cycle (``SafetyMonitor``'s
``check_path`` uses it up to ``ALL_PAIRS`` robots, the k-d tree beyond).

The same floating-point expressions in the same order as the numpy formulas of 07d24b2
(``time_to_collision``, ``pair_min_distance``, kept in ``benchmarks/numpy_safety.py``: dot
products as a sum of two products, the norm as the square root of a sum of squares, no
fast-math), so the record is the numpy path's bit for bit (tests/test_safety_kernels.py
checks it on random fleets, both paths).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.kernels import entry, jit

__all__ = ["ALL_PAIRS", "pairs_all", "pairs_given"]

#: Fleets of at most this many robots are checked pair by pair (n (n - 1) / 2 pairs);
#: larger ones through a k-d tree's pairs. At 128 robots every pair takes 0.3-0.47 the
#: k-d tree's time, at 256 up to 1.2 (``benchmarks/bench_safety.py``; docs/benchmarks.md,
#: "Figures in one draw, and the rest"), measured in a worst case (every pair within the
#: time-to-collision reach); at realistic speeds the crossover may come earlier. The
#: record does not depend on it (tested).
ALL_PAIRS = 128


@jit
def _ttc(rx, ry, vx, vy, contact):  # pragma: no cover - compiled
    """``numpy_safety.time_to_collision`` for one pair."""
    vv = vx * vx + vy * vy
    rv = rx * vx + ry * vy
    cc = (rx * rx + ry * ry) - contact * contact
    if cc <= 0:
        return 0.0
    disc = rv * rv - vv * cc
    if vv > 0 and rv < 0 and disc >= 0:
        return (-rv - math.sqrt(disc if disc > 0 else 0.0)) / vv
    return np.inf


@jit
def _closest(path, q, i, j):  # pragma: no cover - compiled
    """``numpy_safety.pair_min_distance`` for one pair on chord q: (distance, time in
    [0, 1])."""
    a0, a1, b0, b1 = path[q, i], path[q + 1, i], path[q, j], path[q + 1, j]
    dx, dy = a0[0] - b0[0], a0[1] - b0[1]
    vx = (a1[0] - a0[0]) - (b1[0] - b0[0])
    vy = (a1[1] - a0[1]) - (b1[1] - b0[1])
    vv = vx * vx + vy * vy
    t = (-(dx * vx + dy * vy)) / vv if vv > 0 else 0.0
    t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
    ex, ey = dx + t * vx, dy + t * vy
    return math.sqrt(ex * ex + ey * ey), t


@jit
def _pair(path, radii, active, i, j, big2, reach2, h, min_sep, tol):  # pragma: no cover
    """One pair's part of the record: (its time to collision, inf if not looked at; an
    overlap deeper than ``tol`` x the larger radius?, its chord time, its depth)."""
    m = path.shape[0] - 1
    ttc, hit, tmin, depth = np.inf, False, 0.0, 0.0
    rx, ry = path[0, i, 0] - path[0, j, 0], path[0, i, 1] - path[0, j, 1]
    d2 = rx * rx + ry * ry
    if not d2 <= big2:
        return ttc, hit, tmin, depth
    if active[i] or active[j]:
        vx = ((path[1, i, 0] - path[0, i, 0]) - (path[1, j, 0] - path[0, j, 0])) / h
        vy = ((path[1, i, 1] - path[0, i, 1]) - (path[1, j, 1] - path[0, j, 1])) / h
        ttc = _ttc(rx, ry, vx, vy, radii[i] + radii[j])
    if not d2 <= reach2:
        return ttc, hit, tmin, depth
    dmin, tmin = _closest(path, 0, i, j)
    for q in range(1, m):
        dq, tq = _closest(path, q, i, j)
        if dq < dmin:
            dmin, tmin = dq, q + tq
    # numpy's minimum: a NaN (an unknown position) stays, never "clear"
    if dmin < min_sep[i] or dmin != dmin:
        min_sep[i] = dmin
    if dmin < min_sep[j] or dmin != dmin:
        min_sep[j] = dmin
    depth = radii[i] + radii[j] - dmin
    hit = depth > tol * (radii[i] if radii[i] > radii[j] else radii[j])
    return ttc, hit, tmin, depth


@entry
def pairs_all(path, radii, active, big2, reach2, h, min_sep, tol):  # pragma: no cover
    """One cycle's robot pairs, every pair i < j (lexicographic order): ``path`` (m + 1, N,
    2), the chords' duration ``h`` (s). Pairs whose squared distance at the start is within
    ``big2`` (``max(reach, reach_ttc)`` squared, as the k-d tree's test) with a robot
    ``active`` give the least time to collision of the first chord's velocities; pairs
    within ``reach2`` (``reach ** 2``, as 07d24b2 squared it) their closest approach over
    the chords, which lowers ``min_sep`` (N,) in place. Returns the least time to
    collision (inf if none) and the overlaps deeper than ``tol`` x the larger radius,
    (i, j, the chord time q + t of their deepest point, depth) each."""
    n = path.shape[1]
    ev = []  # (i, j, chord time, depth)
    least = np.inf
    for i in range(n):
        for j in range(i + 1, n):
            ttc, hit, tmin, depth = _pair(path, radii, active, i, j, big2, reach2, h,
                                          min_sep, tol)
            least = ttc if ttc < least else least
            if hit:
                ev.append((i, j, tmin, depth))
    return least, ev


@entry
def pairs_given(path, radii, active, reach2, h, min_sep, tol, pi, pj):  # pragma: no cover
    """``pairs_all`` over the pairs (pi[p], pj[p]) only, in their order: a k-d tree's
    pairs within ``max(reach, reach_ttc)``, taken as found (for a large fleet)."""
    ev = []
    least = np.inf
    for p in range(len(pi)):
        i, j = pi[p], pj[p]
        ttc, hit, tmin, depth = _pair(path, radii, active, i, j, np.inf, reach2, h, min_sep,
                                      tol)
        least = ttc if ttc < least else least
        if hit:
            ev.append((i, j, tmin, depth))
    return least, ev
