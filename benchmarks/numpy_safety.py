"""The safety record's robot-pair test as numpy formulas, the way ``SafetyMonitor.check_path``
did it up to 07d24b2 (a k-d tree's pairs, ``safety.time_to_collision`` and
``safety.pair_min_distance`` over them): the reference the compiled loops of
``fahpnav.sim.pair_kernels`` are tested against (tests/test_safety_kernels.py) and timed
against (bench_safety.py)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from fahpnav.sim.safety import COLLISION_TOL, pair_min_distance, time_to_collision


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
