"""The FAHP scoring of ``fahpnav.planners.candidates`` as numpy formulas: what
``evaluate`` and ``disks_clear`` computed before their loops were compiled
(``fahpnav.planners.scoring``; at 300fcf8). The reference of tests/test_scoring.py (bit for
bit) and the baseline of bench_scoring.py."""

import numpy as np

from fahpnav.core import ahp
from fahpnav.core.geometry import point_segment_distance, wrap_angle


def numpy_benefits(est, pts, goals, headings, readings, angles, radii, ranges, steps, feas,
                   goal_tol):
    """(b, wc, hold_w) as ``evaluate`` computed them in numpy."""
    k = pts.shape[1]
    dirs = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    hits = est[:, None, :] + np.where(np.isfinite(readings), readings, 0.0)[..., None] * dirs
    all_pts = np.concatenate([pts, est[:, None, :]], axis=1)
    dx = all_pts[:, :, None, 0] - hits[:, None, :, 0]
    dy = all_pts[:, :, None, 1] - hits[:, None, :, 1]
    gap2 = np.where(np.isfinite(readings)[:, None, :], dx * dx + dy * dy, np.inf)
    gap = np.sqrt(gap2.min(axis=2))
    span = np.maximum(ranges - radii, 1e-12)
    safety = np.clip((gap - radii[:, None]) / span[:, None], 0.0, 1.0)
    d0 = np.hypot(*(goals - est).T)
    dc = np.linalg.norm(goals[:, None, :] - all_pts, axis=-1)
    distance = np.clip((d0[:, None] - dc + steps[:, None]) / (2 * steps[:, None]), 0.0, 1.0)
    move = all_pts - est[:, None, :]
    move_heading = np.arctan2(move[..., 1], move[..., 0])
    move_heading[:, -1] = headings
    face = goals[:, None, :] - all_pts
    at_goal = np.hypot(face[..., 0], face[..., 1]) <= goal_tol
    turn = np.abs(wrap_angle(np.arctan2(face[..., 1], face[..., 0]) - move_heading))
    rotation = np.where(at_goal, 1.0, (np.pi - turn) / np.pi)
    b = np.stack([distance, safety, rotation], axis=-1)
    bm = np.where(feas[..., None], b[:, :k], 0.0)
    tot = bm.sum(axis=1, keepdims=True)
    wc = ahp.candidate_weights(bm)
    hold_w = np.where(tot[:, 0] > 0, b[:, k] / np.where(tot[:, 0] > 0, tot[:, 0], 1.0),
                      1.0 / k)
    return b, wc, hold_w


def numpy_blocked(origin, points, radii, centers, disk_radii, scale, i, j):
    """(N, K) the number of disks blocking each move, over the pairs (i, j), as
    ``disks_clear`` counted them in numpy."""
    n, k = points.shape[:2]
    d = point_segment_distance(centers[j][:, None, :], origin[i][:, None, :], points[i])
    touch = radii[i] + disk_radii[j]
    now = np.hypot(*(centers[j] - origin[i]).T)
    need = np.minimum(scale * touch, np.maximum(now * (1 - 1e-9), touch))
    blocked = d < need[:, None]
    hit = np.zeros((n, k), dtype=np.intp)
    np.add.at(hit, i, blocked)
    return hit


def numpy_candidate_points(est, goals, steps, dirs):
    """``candidates.candidate_points`` as numpy formulas (at 5ec3387, before
    ``scoring.candidate_points``): (points (N, 1 + R, 2), goal within the step (N,))."""
    from fahpnav.core.geometry import unit_vectors

    to_goal = goals - est
    dist = np.hypot(to_goal[:, 0], to_goal[:, 1])
    reach = dist <= steps
    unit = unit_vectors(to_goal, dist)
    goalward = np.where(reach[:, None], goals, est + unit * steps[:, None])
    rays = est[:, None, :] + steps[:, None, None] * dirs
    return np.concatenate([goalward[:, None, :], rays], axis=1), reach


def numpy_choose(feasible, scores):
    """``candidates.choose_moves`` as numpy formulas (at 5ec3387, before ``scoring.choose``):
    the lowest index within ``ahp.TIE_TOL`` of the best feasible score, -1 for none."""
    t = np.where(feasible, scores, -np.inf)
    if t.shape[1] == 0:
        return np.full(len(t), -1, dtype=int)
    best = t.max(axis=1)
    pick = np.argmax(t >= (best - ahp.TIE_TOL)[:, None], axis=1)
    return np.where(np.isfinite(best), pick, -1).astype(int)
