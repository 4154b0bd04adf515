"""The FAHP step policy (section 4.1): candidates on the sensing boundary, scored, chosen.

Vectorised over all robots at once. Candidate layout per robot (K = rays + 1 moves, plus hold):

* index 0 -- *goal-ward*: a step straight toward the goal (the goal itself when it is within one
  step, which the paper prescribes). Ours: with rays every pi/12 that turn with the heading, a
  robot whose goal lies between two rays can otherwise only zig-zag.
* index 1..rays -- the end points of the LiDAR rays at one step (the paper's candidates).
* the *hold* candidate (stay put) is scored separately: it is a strategy of the game, and a
  fallback when no move is feasible, never a choice a robot makes while it can move.

The three objectives become positive benefits in [0, 1] (larger is better):

* distance: ``(d0 - d(c) + step) / (2 step)`` with d0 the current and d(c) the candidate's
  distance to the goal: 1 for a full step toward the goal, 0 for a full step away, 0.5 to hold.
* safety: ``clip((e(c) - R) / (range - R), 0, 1)`` with e(c) the distance from the candidate to
  the nearest sensed LiDAR hit point: 1 when nothing sensed is within range of it.
* rotation: ``(pi - |turn|) / pi`` where turn is the rotation still needed, after moving to the
  candidate (heading = direction of the move), to face the goal; 1 on the goal itself.

W_candi (eqs. 16-19) is computed over the feasible moves in closed form; the score of a move
is W_candi x W_obj (eq. 20). A move is feasible when the robot's disk, inflated by a margin
that covers the localisation noise, can sweep the segment to it without touching the static
world (SPEC section 2: a swept-disk test, not a ray test). The paper's reading
(``ray_test``): a ray candidate is feasible when its LiDAR ray reaches it unobstructed
(Figure 4: green end points, red ones "non-movable due to obstacles"), the goal when the
bare line to it is clear; a robot then touches what its rays pass between.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core import ahp
from ..core.geometry import _directions, wrap_angle
from ..core.spatial import near_pairs
from ..sim.world import World
from . import scoring

__all__ = ["Candidates", "candidate_points", "evaluate", "benefits", "ray_directions",
           "choose_moves",
           "disks_clear",
           "swept_clear",
           "turn_in_place", "SWEEP_MARGIN"]

#: The default swept-disk margin (``FahpConfig.sweep_margin``), a fraction of R: it covers the
#: localisation noise (3% of a step of R/2 is 0.015 R per axis, so 0.1 R is ~6 sigma) and
#: float rounding.
SWEEP_MARGIN = 0.1

#: ``disks_clear`` tests every (robot, disk) pair up to this many pairs, and finds the near
#: ones with k-d trees beyond: the trees cost 35-70 us, the compiled test about 0.19 us a
#: pair of 14 moves, so the two break even near 200 pairs (``python
#: benchmarks/bench_scoring.py``; docs/benchmarks.md). It changes no result (tested), only
#: the cost, so it is not planner configuration.
ALL_PAIRS = 200


@dataclass(frozen=True)
class Candidates:
    """Scored candidates of N robots. Moves are (N, K, ...); hold is (N, ...)."""

    origin: np.ndarray     # (N, 2) estimated positions
    points: np.ndarray     # (N, K, 2) move end points
    feasible: np.ndarray   # (N, K) bool, static world only
    benefits: np.ndarray   # (N, K, 3)
    scores: np.ndarray     # (N, K) W_candi x W_obj; 0 where infeasible
    hold_score: np.ndarray  # (N,) the hold strategy's score on the same scale
    reaches_goal: np.ndarray  # (N,) bool: candidate 0 is the goal itself


def candidate_points(est, headings, goals, steps, angles, goal_tol, dirs=None):
    """Move end points (N, 1 + R, 2): goal-ward first, then the rays; and 'reaches goal'.
    ``dirs``: the rays' directions (N, R, 2) (``ray_directions``), if the caller has them."""
    dirs = ray_directions(angles) if dirs is None else dirs
    est, goals, steps, dirs = (np.ascontiguousarray(x, float) for x in (est, goals, steps, dirs))
    n = len(est)
    # the compiled loop indexes without bounds checks: wrong shapes must not reach it
    if est.shape != (n, 2) or goals.shape != (n, 2) or steps.shape != (n,) or \
            dirs.ndim != 3 or dirs.shape[0] != n or dirs.shape[2] != 2:
        raise ValueError(f"candidate_points: est and goals (N, 2), steps (N,), dirs "
                         f"(N, R, 2); got {est.shape}, {goals.shape}, {steps.shape}, "
                         f"{dirs.shape}")
    return scoring.candidate_points(est, goals, steps, dirs)


def disks_clear(origin, points, radii, centers, disk_radii, exclude=None,
                margin: float = SWEEP_MARGIN):
    """(N, K) True where robot i's move origin_i -> points_ik keeps at least
    ``(radii[i] + disk_radii[j]) * (1 + margin / 2)`` from every disk j (its centre
    ``centers[j]``) but ``exclude[i]`` (an index, -1 for none: the robot itself).

    A robot already closer than that (localisation noise can put it there) is held to
    "get no closer than now, and never closer than R_i + R_j", the rule of the static-world
    test and of the game: otherwise it has no feasible move at all and freezes next to a
    parked robot (docs/crowds.md: a noisy 100-robot swap, 98 -> 100 arrived).

    Up to ``ALL_PAIRS`` (robot, disk) pairs every pair is tested; beyond, only the disks
    within reach of a move (``fahpnav.core.spatial.near_pairs``), the reach widened by a
    relative 1e-9 so that no pair the exact test would count is left out by rounding (a
    disk a few ulps beyond the reach: the two ways then always agree, tested)."""
    n, k = points.shape[:2]
    ok = np.ones((n, k), dtype=bool)
    centers = np.asarray(centers, float).reshape(-1, 2)
    if not len(centers) or not n:
        return ok
    m = len(centers)
    disk_radii = np.asarray(disk_radii, float)
    radii = np.asarray(radii, float)
    skip = np.full(n, -1, np.intp) if exclude is None else np.asarray(exclude)
    # the compiled loops index without bounds checks: wrong shapes must not reach them
    if radii.shape != (n,) or disk_radii.shape != (m,) or skip.shape != (n,):
        raise ValueError(f"disks_clear: radii {radii.shape}, disk_radii {disk_radii.shape} "
                         f"and exclude {skip.shape} must be ({n},), ({m},) and ({n},)")
    if skip.dtype.kind not in "iu":
        raise ValueError(f"disks_clear: exclude must hold disk indices, got {skip.dtype}")
    if not np.isfinite(centers).all():  # as cKDTree refused them: an unknown disk
        raise ValueError("disks_clear: disk centres must be finite")
    skip = skip.astype(np.intp, copy=False)
    scale = 1.0 + margin / 2
    if n * m <= ALL_PAIRS:
        return scoring.disks_blocked_all(origin, points, radii, centers, disk_radii, scale,
                                         skip) == 0
    move = float(np.linalg.norm(points - origin[:, None, :], axis=-1).max(initial=0.0))
    reach = (move + scale * float(radii.max() + disk_radii.max())) * (1 + 1e-9)
    i, j = near_pairs(origin, centers, reach)
    keep = j != skip[i]
    return scoring.disks_blocked_pairs(origin, points, radii, centers, disk_radii, scale,
                                       i[keep], j[keep]) == 0


def swept_clear(world: World, est, pts, radii, static_disks=None,
                margin: float = SWEEP_MARGIN) -> np.ndarray:
    """(N, K) True where robot i's disk, inflated by ``margin`` R, sweeps est_i -> pts_ik
    clear of the static world and of ``static_disks`` (``evaluate``'s)."""
    n, k = pts.shape[:2]
    flat0 = np.repeat(est, k, axis=0)
    flat1 = pts.reshape(-1, 2)
    # the margin is not demanded of a robot that already stands closer than that (a start
    # or goal within R (1 + margin) of a wall): it may move as long as it gets no closer and
    # never closer than R itself.
    inflated = radii * (1.0 + margin)
    cap = float(inflated.max(initial=0.0))  # nothing beyond it decides feasibility
    here = world.clearance(est, cap)
    need = np.minimum(inflated, np.maximum(here, radii))
    seg = world.segment_clearance(flat0, flat1, cap, np.repeat(here, k)).reshape(n, k)
    feas = seg >= need[:, None]
    if static_disks is not None:
        centers, disk_radii, exclude = static_disks
        feas &= disks_clear(est, pts, radii, centers, disk_radii, exclude, margin)
    return feas


def evaluate(world: World, est, headings, goals, radii, steps, angles, readings, ranges,
             w_obj, goal_tol, static_disks=None, *, margin: float = SWEEP_MARGIN,
             goalward: bool = True, ray_test: bool = False, dirs=None) -> Candidates:
    """Candidates and FAHP scores for every robot (section 4.1, eqs. 16-20).

    ``steps`` (N,) is the candidates' distance; ``angles`` and ``readings`` (N, R) are the
    LiDAR rays and their (noisy) ranges; ``ranges`` (N,) the LiDAR range; ``static_disks``
    an optional ``(centers (M, 2), radii (M,), exclude (N,))`` of disks a move must keep
    clear of (``disks_clear``: other robots treated as static by the FAHP-only baseline,
    parked robots for the game). ``margin``: the swept-disk inflation in R; ``goalward``:
    offer the step straight at the goal (else only the goal itself, once within a step);
    ``ray_test``: the paper's feasibility (module docstring) instead of the swept disk;
    ``dirs``: the rays' unit vectors (N, R, 2) (``ray_directions``), if the caller has
    them (the scan's).
    """
    est = np.asarray(est, float)
    n = len(est)
    # once for the candidates and their benefits
    dirs = ray_directions(angles) if dirs is None else np.asarray(dirs, float)
    pts, reach = candidate_points(est, headings, goals, steps, angles, goal_tol, dirs)
    k = pts.shape[1]
    if ray_test:
        feas = np.empty((n, k), dtype=bool)
        feas[:, 1:] = ~(readings < steps[:, None])  # inf (nothing within range) passes
        feas[:, 0] = world.segment_clearance(est, pts[:, 0]) > 0
    else:
        feas = swept_clear(world, est, pts, radii, static_disks, margin)
    if not goalward:
        feas[:, 0] &= reach

    b, wc, hold_w = benefits(est, pts, goals, headings, readings, angles, radii, ranges,
                             steps, feas, goal_tol, dirs)
    scores = np.where(feas, wc @ np.asarray(w_obj, float), 0.0)
    hold = hold_w @ np.asarray(w_obj, float)
    # the paper: "when the goal is within one step it goes to the goal" -- the goal-ward
    # candidate then carries the best score, and the lowest-index tie-break picks it.
    go = reach & feas[:, 0]
    scores[go, 0] = scores[go].max(axis=1)
    return Candidates(est, pts, feas, b[:, :k], scores, hold, reach)


def ray_directions(angles) -> np.ndarray:
    """(N, R, 2) the unit vectors of ``angles`` (N, R): the ray casts' own
    (``core.geometry._directions``, numpy's cosine and sine), not a second copy."""
    return _directions(angles, np.shape(angles)[0])


def benefits(est, pts, goals, headings, readings, angles, radii, ranges, steps, feas,
             goal_tol, dirs=None):
    """``evaluate``'s benefits (N, K + 1, 3) of the moves ``pts`` and of holding (last),
    W_candi of the feasible moves (N, K, 3) and the hold's weights (N, 3): the compiled
    ``scoring.benefits``, with numpy's arc tangents (which need not round as the C
    library's) and ray directions."""
    est, goals = np.asarray(est, float), np.asarray(goals, float)
    readings, feas = np.asarray(readings, float), np.asarray(feas, bool)
    n, k = np.shape(pts)[:2]
    vectors = [np.shape(x) for x in (headings, radii, ranges, steps)]
    # the compiled loop indexes without bounds checks: wrong shapes must not reach it
    if (est.shape != (n, 2) or goals.shape != (n, 2) or np.shape(pts) != (n, k, 2)
            or feas.shape != (n, k) or readings.shape != np.shape(angles)
            or readings.shape[:1] != (n,) or any(v != (n,) for v in vectors)):
        raise ValueError("benefits: inconsistent shapes: est, goals (N, 2), pts (N, K, 2), "
                         "feas (N, K), readings and angles (N, R), the rest (N,)")
    all_pts = np.concatenate([pts, est[:, None, :]], axis=1)  # moves + hold
    move = all_pts - est[:, None, :]
    face = goals[:, None, :] - all_pts
    dirs = ray_directions(angles) if dirs is None else np.asarray(dirs, float)
    if dirs.shape != readings.shape + (2,):
        raise ValueError("benefits: dirs must be (N, R, 2), one per reading")
    return scoring.benefits(
        est, pts, goals, np.asarray(headings, float), readings, dirs,
        np.asarray(radii, float), np.asarray(ranges, float), np.asarray(steps, float), feas,
        float(goal_tol), np.arctan2(move[..., 1], move[..., 0]),
        np.arctan2(face[..., 1], face[..., 0]))


def turn_in_place(est, headings, goals, fov):
    """New headings of robots with no feasible move: rotate by half the field of view toward
    the goal's side (left when it is dead ahead), so the next scan covers new directions.
    The paper's rays span only the front half-plane; without this a robot that faces a
    pocket can never back out."""
    to_goal = np.arctan2(goals[:, 1] - est[:, 1], goals[:, 0] - est[:, 0])
    side = np.where(wrap_angle(to_goal - headings) < 0, -1.0, 1.0)
    return wrap_angle(headings + side * fov / 2)


def choose_moves(c: Candidates) -> np.ndarray:
    """Eq. 20 per robot: the index of the best feasible move, or -1 (hold) if none is
    (``ahp.choose`` for all robots at once: ties within ``ahp.TIE_TOL`` go to the lowest
    index)."""
    return scoring.choose(np.asarray(c.feasible, bool), np.asarray(c.scores, float),
                          ahp.TIE_TOL)
