"""Compiled loop (numba) for the route layer's per-cycle query (``route.Routes.waypoints``):
each robot passes the vertices of its route whose edge tube it is already in, then is
checked against the tube of the edge it is on.

The one implementation of that step. It evaluates ``route_geometry.seg_dist``'s
expressions in the same order (``core.kernels._point_segment``, as the world queries do),
with no fast-math, so the waypoints are numpy's bit for bit (tests/test_route.py checks it
against the numpy loop it replaced, kept there as the reference). For one robot numpy's
per-call overhead was a quarter of a decision: two ``seg_dist`` calls and a dozen index
operations per round of up to ``ADVANCE`` (docs/benchmarks.md).
"""

from __future__ import annotations

import numpy as np

from ..core.kernels import _point_segment, entry

__all__ = ["advance"]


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
