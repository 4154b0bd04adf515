"""The safety record's robot-pair test as numpy formulas, the way ``SafetyMonitor.check_path``
did it up to 07d24b2 (a k-d tree's pairs, ``time_to_collision`` and ``pair_min_distance``
over them, moved here from ``fahpnav.sim.safety``): the reference the compiled loops of
``fahpnav.sim.pair_kernels`` are tested against (tests/test_safety_kernels.py) and timed
against (bench_safety.py)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from fahpnav.sim.safety import COLLISION_TOL


def time_to_collision(r0, v, contact) -> np.ndarray:
    """(P,) seconds until two disks at offset ``r0`` (P, 2) with relative velocity ``v``
    (P, 2) first touch (centre distance ``contact``); 0 if they overlap already, inf if
    they never do at these velocities."""
    vv = np.einsum("ij,ij->i", v, v)
    rv = np.einsum("ij,ij->i", r0, v)
    cc = np.einsum("ij,ij->i", r0, r0) - contact * contact
    disc = rv * rv - vv * cc
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where((vv > 0) & (rv < 0) & (disc >= 0), (-rv - np.sqrt(np.maximum(disc, 0)))
                     / vv, np.inf)
    return np.where(cc <= 0, 0.0, t)


def pair_min_distance(p0, p1, i, j):
    """Closest approach (distance, time in [0, 1]) of pairs (i, j) moving linearly
    p0 -> p1 over the step."""
    d0 = p0[i] - p0[j]
    v = (p1[i] - p0[i]) - (p1[j] - p0[j])
    vv = np.einsum("ij,ij->i", v, v)
    t = np.clip(np.divide(-np.einsum("ij,ij->i", d0, v), vv, out=np.zeros_like(vv),
                          where=vv > 0), 0.0, 1.0)
    return np.linalg.norm(d0 + t[:, None] * v, axis=1), t


def pairs_reference(path, radii, active, reach, reach_ttc, h, min_sep, tree: bool = False):
    """(least time to collision, overlaps (i, j, chord time, depth)) of one cycle's pairs
    i < j within ``max(reach, reach_ttc)`` (found by a k-d tree, ``tree``, or among all
    pairs), ``min_sep`` lowered in place: ``pair_kernels.pairs_all``'s contract."""
    m, pos = len(path) - 1, path[0]
    if tree:
        pairs = cKDTree(pos).query_pairs(max(reach, reach_ttc), output_type="ndarray")
        pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
        i, j = pairs[:, 0], pairs[:, 1]
    else:
        i, j = np.triu_indices(pos.shape[0], 1)
        d2 = np.einsum("ij,ij->i", pos[i] - pos[j], pos[i] - pos[j])
        big = max(reach, reach_ttc)
        keep = d2 <= big * big
        i, j = i[keep], j[keep]
    moving = active[i] | active[j]
    d = path[1] - pos
    ttc = time_to_collision(pos[i[moving]] - pos[j[moving]],
                            (d[i[moving]] - d[j[moving]]) / h, radii[i[moving]] + radii[j[moving]])
    least = float(ttc.min()) if len(ttc) else np.inf
    near = np.einsum("ij,ij->i", pos[i] - pos[j], pos[i] - pos[j]) <= reach ** 2
    i, j = i[near], j[near]
    dmin, tmin = pair_min_distance(path[0], path[1], i, j)
    for q in range(1, m):
        dq, tq = pair_min_distance(path[q], path[q + 1], i, j)
        closer = dq < dmin
        dmin, tmin = np.where(closer, dq, dmin), np.where(closer, q + tq, tmin)
    np.minimum.at(min_sep, i, dmin)
    np.minimum.at(min_sep, j, dmin)
    depth = radii[i] + radii[j] - dmin
    e = depth > COLLISION_TOL * np.maximum(radii[i], radii[j])
    return least, list(zip(i[e].tolist(), j[e].tolist(), tmin[e].tolist(), depth[e].tolist(),
                           strict=True))
