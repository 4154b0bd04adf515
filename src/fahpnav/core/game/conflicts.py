"""Which pairs of moves may not be taken together: the closest approach of two linearly
moving disks (replacing the paper's end-point test of eq. 23), the pass-side rule, and the
range groups of the paper's section 4.2."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..kernels import entry, jit
from ..spatial import component_labels


@jit
def _below(rx, ry, vx, vy, d2):  # pragma: no cover - compiled
    """Does r + t v come within sqrt(d2) for some t in [0, 1]? The expressions of the numpy
    formula this replaced, in its order (``t = -(v.r) / v.v`` clipped to [0, 1], 0 where
    v = 0), with no fast-math: the same answers bit for bit (tests/test_conflicts.py)."""
    vv = vx * vx + vy * vy
    t = -(vx * rx + vy * ry) / vv if vv > 0 else 0.0
    if t < 0.0:
        t = 0.0
    elif t > 1.0:
        t = 1.0
    cx, cy = rx + t * vx, ry + t * vy
    return cx * cx + cy * cy < d2


@entry
def _pair_kernel(r0, di, dj, d2, out):  # pragma: no cover - compiled
    for p in range(out.shape[0]):
        rx, ry = r0[p, 0], r0[p, 1]
        for a in range(out.shape[1]):
            for b in range(out.shape[2]):
                out[p, a, b] = _below(rx, ry, di[p, a, 0] - dj[p, b, 0],
                                      di[p, a, 1] - dj[p, b, 1], d2[p])


@entry
def _clipped_kernel(r0, di, dj, hi, hj, d2, out):  # pragma: no cover - compiled
    for p in range(out.shape[0]):
        rx, ry = r0[p, 0], r0[p, 1]
        for a in range(out.shape[1]):
            dix, diy, ha = di[p, a, 0], di[p, a, 1], hi[p, a]
            for b in range(out.shape[2]):
                djx, djy, hb = dj[p, b, 0], dj[p, b, 1], hj[p, b]
                m = ha if (ha < hb or ha != ha) else hb  # np.minimum: NaN propagates
                vx, vy = m * (dix - djx), m * (diy - djy)
                if _below(rx, ry, vx, vy, d2[p]):
                    out[p, a, b] = True
                else:  # then the one that goes on longer, alone
                    out[p, a, b] = _below(rx + vx, ry + vy, (ha - m) * dix - (hb - m) * djx,
                                          (ha - m) * diy - (hb - m) * djy, d2[p])


def _prepared(r0, di, dj, d_min, hi=None, hj=None):
    """The inputs broadcast to their full shapes, (P, 2), (P, A, 2), (P, B, 2), (P,) and
    (P, A), (P, B) (numpy's rules: a shape that does not broadcast raises ``ValueError``), as
    contiguous float64 (one compiled signature), with d_min squared."""
    r0 = np.asarray(r0, float).reshape(-1, 2)
    di, dj = np.asarray(di, float), np.asarray(dj, float)
    p = np.broadcast_shapes(r0.shape[:1], di.shape[:1], dj.shape[:1])[0]
    a, b = di.shape[1], dj.shape[1]
    d2 = np.asarray(d_min, float).reshape(-1) ** 2
    out = [np.broadcast_to(x, shape) for x, shape in
           ((r0, (p, 2)), (di, (p, a, 2)), (dj, (p, b, 2)), (d2, (p,)))]
    if hi is not None:
        out += [np.broadcast_to(np.asarray(hi, float), (p, a)),
                np.broadcast_to(np.asarray(hj, float), (p, b))]
    return [np.ascontiguousarray(x) for x in out]


def pair_conflicts(r0, di, dj, d_min) -> np.ndarray:
    """Batched ``motion_conflicts``: ``(P, A, B)`` bool for P pairs at once.

    ``r0`` (P, 2) is p_i - p_j, ``di`` (P, A, 2) and ``dj`` (P, B, 2) the displacements of
    each pair's two robots, ``d_min`` a scalar or (P,). True where the two come closer than
    ``d_min`` at some t in [0, 1] of the simultaneous linear motion. Closed form in relative
    motion: ``r(t) = r0 + t v``, ``t* = clip(-r0.v / v.v, 0, 1)``. Compiled (``_below``).
    """
    r0, di, dj, d2 = _prepared(r0, di, dj, d_min)
    out = np.empty((len(r0), di.shape[1], dj.shape[1]), dtype=bool)
    _pair_kernel(r0, di, dj, d2, out)
    return out


def clipped_conflicts(r0, di, dj, hi, hj, d_min) -> np.ndarray:
    """``pair_conflicts`` for moves continued unequally: robot i goes on with ``di[a]`` for
    ``hi[a]`` cycles, robot j with ``dj[b]`` for ``hj[b]``, then each stands. ``r0`` (P, 2),
    ``di`` (P, A, 2), ``dj`` (P, B, 2), ``hi`` (P, A), ``hj`` (P, B), ``d_min`` a scalar or
    (P,). True where the disks come closer than ``d_min`` at some instant: both moving for
    m = min(hi, hj) cycles, then the one that goes on longer alone. Compiled: numpy's
    two dozen (P, A, B) temporaries were 7% of a 200-robot crowd's run."""
    r0, di, dj, d2, hi, hj = _prepared(r0, di, dj, d_min, hi, hj)
    out = np.empty((len(r0), di.shape[1], dj.shape[1]), dtype=bool)
    _clipped_kernel(r0, di, dj, hi, hj, d2, out)
    return out


def endpoint_conflicts(r0, di, dj, d_min) -> np.ndarray:
    """The paper's eq. 23, batched like ``pair_conflicts``: ``(P, A, B)`` True where the two
    end points (p_i + di[a], p_j + dj[b]) are closer than ``d_min``; the motion between is
    not looked at (two robots that swap places through each other pass)."""
    r0 = np.asarray(r0, float).reshape(-1, 2)
    di, dj = np.asarray(di, float), np.asarray(dj, float)
    cx = r0[:, 0, None, None] + di[:, :, None, 0] - dj[:, None, :, 0]
    cy = r0[:, 1, None, None] + di[:, :, None, 1] - dj[:, None, :, 1]
    d2 = np.asarray(d_min, float).reshape(-1, 1, 1) ** 2
    return cx * cx + cy * cy < d2


def motion_conflicts(p_i, ends_i, p_j, ends_j, d_min: float) -> np.ndarray:
    """``(k_i, k_j)`` bool: True where robots i, j moving ``p -> ends[a]``, ``p -> ends[b]``
    simultaneously (linear, same duration) come closer than ``d_min`` for some t in [0, 1]
    (``pair_conflicts`` for one pair)."""
    p_i, p_j = np.asarray(p_i, float), np.asarray(p_j, float)
    di = np.asarray(ends_i, float).reshape(-1, 2) - p_i
    dj = np.asarray(ends_j, float).reshape(-1, 2) - p_j
    return pair_conflicts((p_i - p_j)[None], di[None], dj[None], float(d_min))[0]


def pair_sides_ok(r0, di, dj, side) -> np.ndarray:
    """Batched ``pass_side_ok``: ``(P, A, B)`` for P pairs (``r0`` (P, 2) = p_i - p_j,
    displacements ``di`` (P, A, 2), ``dj`` (P, B, 2), ``side`` (P,))."""
    r0 = np.asarray(r0, float).reshape(-1, 2)
    di, dj = np.asarray(di, float), np.asarray(dj, float)
    rx, ry = r0[:, 0, None, None], r0[:, 1, None, None]
    vx = di[:, :, None, 0] - dj[:, None, :, 0]
    vy = di[:, :, None, 1] - dj[:, None, :, 1]
    cross = rx * vy - ry * vx
    side = np.asarray(side, float).reshape(-1, 1, 1)
    return ~(((vx * rx + vy * ry) < 0) & (side * cross < 0))


def pass_side_ok(p_i, ends_i, p_j, ends_j, side: float) -> np.ndarray:
    """``(k_i, k_j)`` bool: False where the pair approaches (``r0 . v < 0``) turning the
    wrong way, i.e. with ``side * cross(r0, v) < 0``, for relative position
    ``r0 = p_i - p_j`` and relative displacement ``v = (ends_i[a] - p_i) - (ends_j[b] - p_j)``.

    ``cross(r0, v) > 0`` (counter-clockwise relative motion) is two robots passing each other
    on the right; the sign does not depend on which of the two is ``i``. ``side = 0``
    allows every pair.
    """
    p_i, p_j = np.asarray(p_i, float), np.asarray(p_j, float)
    di = np.asarray(ends_i, float).reshape(-1, 2) - p_i
    dj = np.asarray(ends_j, float).reshape(-1, 2) - p_j
    return pair_sides_ok((p_i - p_j)[None], di[None], dj[None], float(side))[0]


def components(positions, interaction_range: float) -> list[list[int]]:
    """Connected components of "centre distance <= interaction_range" (chains join).

    Members sorted; components sorted by smallest member.
    """
    pts = np.asarray(positions, float).reshape(-1, 2)
    n = len(pts)
    if n == 0:
        return []
    pairs = cKDTree(pts).query_pairs(float(interaction_range), output_type="ndarray")
    labels = component_labels(n, pairs)
    groups: dict[int, list[int]] = {}
    for i, lab in enumerate(labels.tolist()):
        groups.setdefault(lab, []).append(i)
    return sorted(groups.values(), key=lambda g: g[0])


