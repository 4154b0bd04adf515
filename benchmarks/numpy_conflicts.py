"""The conflict tables as numpy formulas: what ``fahpnav.core.game.conflicts`` computed before
its loops were compiled (a0f1c55). The reference of tests/test_conflicts.py (bit for bit) and
the baseline of bench_conflicts.py."""

import numpy as np


def _closest_below(rx, ry, vx, vy, d2):
    vv = vx * vx + vy * vy
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(vv > 0, -(vx * rx + vy * ry) / vv, 0.0)
    np.clip(t, 0.0, 1.0, out=t)
    cx, cy = rx + t * vx, ry + t * vy
    return cx * cx + cy * cy < d2


def numpy_pair(r0, di, dj, d_min):
    """pair_conflicts as it was written in numpy (at a0f1c55)."""
    rx, ry = r0[:, 0, None, None], r0[:, 1, None, None]
    vx = di[:, :, None, 0] - dj[:, None, :, 0]
    vy = di[:, :, None, 1] - dj[:, None, :, 1]
    return _closest_below(rx, ry, vx, vy, np.asarray(d_min, float).reshape(-1, 1, 1) ** 2)


def numpy_clipped(r0, di, dj, hi, hj, d_min):
    """clipped_conflicts as it was written in numpy (at a0f1c55)."""
    hi, hj = np.asarray(hi, float)[:, :, None], np.asarray(hj, float)[:, None, :]
    m = np.minimum(hi, hj)
    rx, ry = r0[:, 0, None, None], r0[:, 1, None, None]
    dix, diy = di[:, :, None, 0], di[:, :, None, 1]
    djx, djy = dj[:, None, :, 0], dj[:, None, :, 1]
    d2 = np.asarray(d_min, float).reshape(-1, 1, 1) ** 2
    vx, vy = m * (dix - djx), m * (diy - djy)
    out = _closest_below(rx, ry, vx, vy, d2)
    wx, wy = (hi - m) * dix - (hj - m) * djx, (hi - m) * diy - (hj - m) * djy
    return out | _closest_below(rx + vx, ry + vy, wx, wy, d2)
