"""The route layer's per-cycle glue as numpy code: what ``fahpnav.planners.route._slack``
(the string-pulling certificate) and ``fahpnav.planners.retreat.Retreats.aims``' bookkeeping
computed before their loops were compiled (5ec3387). The references of tests/test_route.py
and tests/test_retreat.py (bit for bit) and the baseline of bench_route_glue.py."""

import numpy as np

from fahpnav.core.geometry import norms
from fahpnav.planners.fahp import _stall_tick
from fahpnav.planners.retreat import CRUMB, TRAIL
from fahpnav.planners.route import COARSE
from fahpnav.planners.route_geometry import ramp, seg_dist


def numpy_slack(raster, p, w, need, a, b, slack):
    """``route._slack`` as numpy formulas (at 5ec3387, before ``route_kernels.slack``)."""
    if not len(p):
        return np.zeros(0)
    ln = np.hypot(*(d := w - p).T)

    def vouch(row, t, s):  # margin of the sample at t of segment row, spacing s
        x = p[row] + t[:, None] * d[row]
        return np.maximum(raster.bound(x)[0] - need,
                          slack[row] - seg_dist(x, a[row], b[row])) - s / 2
    n = np.ceil(ln / (COARSE * raster.h)).astype(np.intp) + 1
    row, first, t = ramp(n)
    big = np.repeat(ln / np.maximum(n - 1, 1), n)
    got = vouch(row, t, big)
    bad = np.flatnonzero(got < 0)
    fine = np.repeat(np.clip(slack, raster.h / 4, raster.h), n)[bad]
    m = np.ceil(big[bad] / fine).astype(np.intp) + 1
    r2, _, t2 = ramp(m)
    s2 = np.repeat(big[bad] / np.maximum(m - 1, 1), m)
    t2 = np.clip(np.repeat(t[bad], m) + (t2 - 0.5) * np.repeat(big[bad] / np.maximum(
        ln[row[bad]], 1e-300), m), 0, 1)
    got[bad] = np.inf
    out = np.minimum.reduceat(got, first)
    np.minimum.at(out, row[bad][r2], vouch(row[bad][r2], t2, s2))
    return np.where(out >= 0, out, -np.inf)


def numpy_tick(r, est, active):
    """``Retreats.aims``' bookkeeping of a cycle as numpy code (at 5ec3387, before
    ``retreat._tick``), on ``r`` (a ``Retreats``) in place: the crumbs, the stall count
    (``fahp._stall_tick``) and the countdown; returns (giving way, may start to)."""
    last = r.path[(r.k - 1) % TRAIL, np.arange(len(est))]
    lay = (r.k == 0) | ~(norms(est - last) < CRUMB * r.radii)
    r.path[r.k[lay] % TRAIL, np.flatnonzero(lay)] = est[lay]
    r.k[lay] += 1
    dist = norms(r.goals - est)
    _stall_tick(r.closest, r.since, dist, r.radii / 4)
    going = r.left > 0
    r.left[going] -= 1
    done = going & (r.left <= 0)
    r.to[done], r.since[done], r.closest[done] = np.nan, 0, dist[done]
    back = np.isfinite(r.to[:, 0])
    return back, active & ~back & r.able & (r.since >= r.after)
