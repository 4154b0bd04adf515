"""The static world's queries as numpy computed them before the compiled kernels
(``fahpnav.core.kernels``): the vectorised formulas of ``fahpnav.core.geometry`` over every
(query, obstacle) pair, and the ray-edge formula World then used. The reference of
tests/test_kernels.py (bit for bit) and the baseline of the kernels' section of
docs/benchmarks.md (``run.py``)."""

from __future__ import annotations

import numpy as np

from fahpnav.core.geometry import (
    EDGE_PARAM_EPS,
    PARALLEL_EPS,
    _crossings,
    point_segment_distance,
    segment_segment_distance,
)

__all__ = ["clearance", "segment_clearance", "raycast", "raycast_disks"]


def _ray_disk_t(oc: np.ndarray, d: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Distance along unit rays d (..., R, 2) from origins at offset oc = o - c (..., 1, 2) to
    disks of radius r (..., 1): inf on a miss, 0 from inside (``fahpnav.core.geometry``'s
    until the ray casts on robots' disks were compiled, after 03e2d34)."""
    b = (d * oc).sum(-1)  # d . (o - c)
    cc = (oc * oc).sum(-1) - r * r  # > 0 when outside the disk
    disc = b * b - cc
    hit = (disc >= 0) & (b < 0) & (cc > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        # near root -b - sqrt(disc), in the cancellation-free form cc / (-b + sqrt(disc))
        t = np.where(hit, cc / (-b + np.sqrt(np.maximum(disc, 0.0))), np.inf)
    return np.where(cc <= 0, 0.0, t)


def raycast_disks(o, d, c, r, skip, max_range=np.inf):
    """``geometry.raycast_disks`` as numpy computed it over every pair: (N, R) first hit of
    rays o (N, 2), d (N, R, 2) on disks c (M, 2), r (M,) but where ``skip`` (N, M)."""
    oc = o[:, None, :] - c[None]
    t = _ray_disk_t(oc[:, None, :, :], d[:, :, None, :], r)  # (N, R, M)
    t = np.where(np.asarray(skip, dtype=bool)[:, None, :], np.inf, t)
    t = t.min(axis=-1, initial=np.inf)
    return np.where(t > max_range, np.inf, t)


def _ray_segment_t(wx, wy, dx, dy, ex, ey):
    """Distance along unit rays (dx, dy) to edges a -> a + e, with w = a - o; broadcast."""
    denom = dx * ey - dy * ex
    sign = np.where(denom < 0, -1.0, 1.0)
    tn = (wx * ey - wy * ex) * sign
    sn = (wx * dy - wy * dx) * sign
    denom = np.abs(denom)
    hit = (denom > PARALLEL_EPS * np.hypot(ex, ey)) & (tn >= 0)
    hit &= (sn >= -EDGE_PARAM_EPS * denom) & (sn <= (1 + EDGE_PARAM_EPS) * denom)
    return np.divide(tn, denom, out=np.full(denom.shape, np.inf), where=hit)


def clearance(w, p):
    x0, y0, x1, y1 = w.bounds
    d = np.minimum(np.minimum(p[:, 0] - x0, x1 - p[:, 0]), np.minimum(p[:, 1] - y0, y1 - p[:, 1]))
    if len(w.circle_radii):
        dc = np.hypot(*(p[:, None, :] - w.circle_centers[None]).transpose(2, 0, 1))
        d = np.minimum(d, (dc - w.circle_radii).min(axis=1))
    if w.n_obstacle_segments:
        e, starts = w.segments[: w.n_obstacle_segments], w._poly_starts
        dist = point_segment_distance(p[:, None, :], e[None, :, 0], e[None, :, 1])
        per = np.minimum.reduceat(dist, starts, axis=1)
        inside = np.logical_xor.reduceat(_crossings(p[:, None], e[None]), starts, axis=1)
        d = np.minimum(d, np.where(inside, -per, per).min(axis=1))
    return d


def segment_clearance(w, a, b):
    d = np.minimum(clearance(w, a), clearance(w, b))
    if len(w.circle_radii):
        dc = point_segment_distance(w.circle_centers[None], a[:, None], b[:, None])
        d = np.minimum(d, np.maximum(dc - w.circle_radii, 0.0).min(axis=1))
    if w.n_obstacle_segments:
        e = w.segments[: w.n_obstacle_segments]
        ds = segment_segment_distance(a[:, None], b[:, None], e[None, :, 0], e[None, :, 1])
        d = np.minimum(d, ds.min(axis=1))
    return d


def raycast(w, o, angles, max_range):
    d = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    x0, y0, x1, y1 = w.bounds
    t = np.full(d.shape[:2], np.inf)
    for k, (lo, hi) in enumerate(((x0, x1), (y0, y1))):
        dk, ok = d[..., k], o[:, None, k]
        wall = np.where(dk > 0, hi - ok, lo - ok)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.minimum(t, np.where(dk != 0, wall / np.where(dk != 0, dk, 1.0), np.inf))
    if len(w.circle_radii):
        oc = o[:, None, :] - w.circle_centers[None]
        tc = _ray_disk_t(oc[:, None], d[:, :, None], w.circle_radii)
        t = np.minimum(t, tc.min(axis=-1))
    if w.n_obstacle_segments:
        e = w.segments[: w.n_obstacle_segments]
        ax, ay = e[:, 0, 0], e[:, 0, 1]
        te = _ray_segment_t((ax - o[:, 0, None])[:, None], (ay - o[:, 1, None])[:, None],
                            d[..., 0, None], d[..., 1, None], e[:, 1, 0] - ax, e[:, 1, 1] - ay)
        t = np.minimum(t, te.min(axis=-1))
    t = np.where((clearance(w, o) < 0)[:, None], 0.0, np.maximum(t, 0.0))
    return np.where(t > max_range, np.inf, t)
