"""The compiled FAHP scoring (``fahpnav.planners.scoring``) against the numpy formulas it
replaced (benchmarks/numpy_scoring.py), bit for bit: random robots, misses and unknown
readings, rows with no feasible move, goals within tolerance, degenerate ranges; and the
swept test against disks, grazing contacts included, through both of ``disks_clear``'s
paths (every pair, and the near pairs a k-d tree finds)."""

import numpy as np
import pytest
from benchmark_module import load

from fahpnav.planners import candidates, scoring

REF = load("numpy_scoring")


def _robots(rng, n, rays=13):
    est = rng.uniform(0, 20, (n, 2))
    goals = est + rng.normal(0, 3, (n, 2))
    goals[: n // 4] = est[: n // 4]                         # standing on the goal
    headings = rng.uniform(-np.pi, np.pi, n)
    steps = rng.uniform(0.1, 1.0, n)
    angles = headings[:, None] + np.linspace(-np.pi / 2, np.pi / 2, rays)
    pts, _ = candidates.candidate_points(est, headings, goals, steps, angles, 0.05)
    readings = rng.uniform(0.05, 4.0, (n, rays))
    readings[rng.random((n, rays)) < 0.3] = np.inf          # misses
    readings[rng.random((n, rays)) < 0.05] = np.nan         # unknown
    readings[n // 3: n // 2] = np.inf                       # nothing sensed at all
    radii = rng.uniform(0.2, 0.6, n)
    ranges = rng.uniform(1.0, 5.0, n)
    ranges[:3] = radii[:3]                                  # range no larger than R
    feas = rng.random(pts.shape[:2]) < 0.7
    feas[-3:] = False                                       # no feasible move
    if n > 4:  # an unknown position: NaN wherever numpy made it NaN
        est[4], pts[4] = np.nan, np.nan
    return est, pts, goals, headings, readings, angles, radii, ranges, steps, feas


@pytest.mark.parametrize("n", [1, 2, 7, 40])
def test_benefits_and_weights_are_the_numpy_values(n):
    rng = np.random.default_rng(n)
    for _ in range(20):
        args = _robots(rng, n)
        for tol in (0.05, 0.5):
            got = candidates.benefits(*args, tol)
            want = REF.numpy_benefits(*args, tol)
            for g, w in zip(got, want, strict=True):
                np.testing.assert_array_equal(g, w)


def test_a_row_with_no_feasible_move_weighs_every_candidate_equally():
    # eqs. 16-19 are undefined on an all-zero column: equal weights 1/K (ahp.candidate_weights)
    args = _robots(np.random.default_rng(3), 4)
    b, wc, hold_w = candidates.benefits(*args, 0.05)
    k = args[1].shape[1]
    np.testing.assert_array_equal(wc[-1], np.full((k, 3), 1.0 / k))
    np.testing.assert_array_equal(hold_w[-1], np.full(3, 1.0 / k))


def _disks(rng, n, m, k=14):
    origin = rng.uniform(0, 15, (n, 2))
    ang = rng.uniform(-np.pi, np.pi, (n, k))
    points = origin[:, None, :] + 0.5 * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    points[:, 0] = origin                                   # a move of length zero
    centers = rng.uniform(0, 15, (m, 2))
    radii, disk_radii = rng.uniform(0.2, 0.5, n), rng.uniform(0.2, 0.5, m)
    # grazing: disk 0 at exactly robot 0's clearance from its move's end, and the floats
    # either side of it
    scale = 1.05
    need = scale * (radii[0] + disk_radii[0])
    direction = (points[0, 1] - origin[0]) / 0.5
    centers[0] = points[0, 1] + need * direction
    # noise put disk 1 closer than robot 1's margin (within scale (R_i + R_j)): a move that
    # turns away from it by a hair gets no closer than now, and is allowed
    touch = radii[1] + disk_radii[1]
    centers[1] = origin[1] + [1.02 * touch, 0.0]
    points[1, 1] = origin[1] + [1e-6, 0.5]
    return origin, points, radii, centers, disk_radii, scale


def test_blocked_counts_are_the_numpy_counts_grazing_included():
    rng = np.random.default_rng(11)
    for _ in range(30):
        origin, points, radii, centers, disk_radii, scale = _disks(rng, 9, 12)
        for c0 in (np.nextafter(centers[0], -np.inf), centers[0],
                   np.nextafter(centers[0], np.inf)):
            centers[0] = c0
            i, j = np.divmod(np.arange(9 * 12), 12)
            want = REF.numpy_blocked(origin, points, radii, centers, disk_radii, scale, i, j)
            got = scoring.disks_blocked_pairs(origin, points, radii, centers, disk_radii,
                                              scale, i, j)
            np.testing.assert_array_equal(got, want)
            every = scoring.disks_blocked_all(origin, points, radii, centers, disk_radii,
                                              scale, np.full(9, -1))
            np.testing.assert_array_equal(every, want)


@pytest.mark.parametrize("n,m", [(5, 6), (30, 40)])  # below and above ALL_PAIRS
def test_disks_clear_is_the_all_pairs_numpy_test_on_either_path(n, m):
    # the k-d tree only leaves out pairs too far to block: the answer is the all-pairs one
    assert (n * m <= candidates.ALL_PAIRS) == (n == 5)
    rng = np.random.default_rng(n)
    origin, points, radii, centers, disk_radii, _ = _disks(rng, n, m)
    exclude = rng.integers(-1, m, n)
    i, j = np.divmod(np.arange(n * m), m)
    keep = j != exclude[i]
    margin = 0.1
    want = REF.numpy_blocked(origin, points, radii, centers, disk_radii, 1 + margin / 2,
                             i[keep], j[keep]) == 0
    got = candidates.disks_clear(origin, points, radii, centers, disk_radii, exclude, margin)
    np.testing.assert_array_equal(got, want)
    assert not got.all() and got.any()  # the scene tests something


def test_a_disk_a_few_ulps_beyond_the_reach_is_judged_alike_on_both_paths():
    # the review's case: the exact test counts this disk as blocking, and the k-d tree once
    # left it out (its centre a few ulps beyond the reach); 250 far disks force that path
    o = np.array([[-0.5722848026932663, 7.434047950370498]])
    p = np.array([[[0.31704874316254694, 7.349471035328771]]])
    c = np.array([[1.1225882331666408, 7.272863056999033]])
    r, dr = np.array([0.46668258647179384]), np.array([0.3039593712681933])
    exact = scoring.disks_blocked_all(o, p, r, c, dr, 1 + candidates.SWEEP_MARGIN / 2,
                                      np.full(1, -1)) == 0
    assert not exact.any()  # blocked by the exact test
    far = np.vstack([c, 1000.0 + np.arange(250)[:, None] * [1.0, 0.0]])
    assert len(far) > candidates.ALL_PAIRS
    np.testing.assert_array_equal(candidates.disks_clear(o, p, r, c, dr), exact)
    np.testing.assert_array_equal(
        candidates.disks_clear(o, p, r, far, np.full(len(far), dr[0])), exact)


@pytest.mark.parametrize("extra", [0, 300])  # every pair, and the k-d tree
def test_a_robot_ignores_its_own_disk_and_only_it(extra):
    # robots standing on their own disks (FahpPlanner._disks: exclude = own index): every
    # move is blocked by it unless excluded; a second robot's disk still blocks
    origin = np.array([[0.0, 0.0], [10.0, 0.0]])
    ang = np.linspace(-np.pi, np.pi, 8, endpoint=False)
    points = origin[:, None, :] + 0.5 * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    centers = np.vstack([origin, [[10.7, 0.0]], 1000.0 + np.arange(extra)[:, None] * [1.0, 0]])
    radii, disk_radii = np.full(2, 0.3), np.full(len(centers), 0.3)
    blind = candidates.disks_clear(origin, points, radii, centers, disk_radii)
    assert not blind.any()  # its own disk blocks every move
    own = candidates.disks_clear(origin, points, radii, centers, disk_radii, np.array([0, 1]))
    assert own[0].all()  # robot 0: nothing else near
    toward = np.cos(ang) > 1e-9  # robot 1: the disk at x = 10.7 blocks what nears it
    assert not own[1, toward].any() and own[1, ~toward].all()


def test_wrong_shapes_and_unknown_disks_are_refused_not_read_past():
    origin = np.zeros((2, 2))
    points = origin[:, None, :] + [[[1.0, 0.0]]]
    centers, dr = np.array([[3.0, 0.0], [0.0, 3.0]]), np.full(2, 0.5)
    with pytest.raises(ValueError, match="radii"):
        candidates.disks_clear(origin, points, np.full(1, 0.3), centers, dr)
    with pytest.raises(ValueError, match="exclude"):
        candidates.disks_clear(origin, points, np.full(2, 0.3), centers, dr, np.array([1]))
    with pytest.raises(ValueError, match="indices"):
        candidates.disks_clear(origin, points, np.full(2, 0.3), centers, dr,
                               np.array([0.5, 1.5]))
    with pytest.raises(ValueError, match="finite"):
        candidates.disks_clear(origin, points, np.full(2, 0.3), [[np.nan, 0.0], [0, 3]], dr)


def test_benefits_refuse_inconsistent_shapes():
    args = list(_robots(np.random.default_rng(0), 3))
    args[6] = args[6][:2]  # radii of two robots for three
    with pytest.raises(ValueError, match="shapes"):
        candidates.benefits(*args, 0.05)


def test_benefits_take_the_directions_given_and_refuse_a_wrong_shape():
    """``dirs`` (``evaluate`` computes them once for the candidates and the benefits): the
    same benefits as computed inside; one direction short is refused, not read past."""
    args = list(_robots(np.random.default_rng(0), 3))
    dirs = candidates.ray_directions(args[5])
    for got, want in zip(candidates.benefits(*args, 0.05, dirs),
                         candidates.benefits(*args, 0.05), strict=True):
        np.testing.assert_array_equal(got, want)
    with pytest.raises(ValueError, match="dirs"):
        candidates.benefits(*args, 0.05, dirs[:, :-1])


@pytest.mark.parametrize("n", [1, 3, 40])
def test_candidate_points_are_the_numpy_values(n):
    # goals within a step, beyond, exactly on the robot; an unknown position; rays of
    # every direction
    rng = np.random.default_rng(10 + n)
    for _ in range(20):
        est = rng.uniform(0, 20, (n, 2))
        goals = est + rng.normal(0, 2, (n, 2)) * rng.choice([0.0, 0.1, 1.0], (n, 1))
        steps = rng.uniform(0.1, 1.0, n)
        angles = rng.uniform(-np.pi, np.pi, (n, 13))
        if n > 2:
            est[2] = np.nan
            est[1], goals[1], steps[1] = (1.0, 2.0), (4.0, 6.0), 5.0  # the goal exactly a step
        dirs = candidates.ray_directions(angles)
        got = candidates.candidate_points(est, None, goals, steps, angles, 0.05, dirs)
        want = REF.numpy_candidate_points(est, goals, steps, dirs)
        for g, w in zip(got, want, strict=True):
            assert g.dtype == w.dtype
            np.testing.assert_array_equal(g, w)
        if n > 2:
            assert got[1][1] and np.array_equal(got[0][1, 0], goals[1])  # reached: the goal
    if n > 1:
        with pytest.raises(ValueError, match="candidate_points"):  # no read past est
            candidates.candidate_points(est[:1], None, goals[:1], steps[:1], angles, 0.05,
                                        dirs)


def test_the_choice_is_the_numpy_choice_ties_and_nan_included():
    # scores of few distinct values (ties, within TIE_TOL of each other), rows with none
    # feasible, a NaN among the feasible (numpy's max: NaN, no choice) and among the
    # infeasible (ignored), infinities; and no candidates at all
    from fahpnav.core import ahp

    rng = np.random.default_rng(3)
    for k in (0, 1, 5, 14):
        for _ in range(50):
            n = 30
            # 0.7 - TIE_TOL: exactly at the tie's edge (>=, not >)
            scores = rng.choice([0.1, 0.5, 0.5 + ahp.TIE_TOL / 2, 0.7, 0.7 - 1e-9,
                                 0.7 - ahp.TIE_TOL], (n, k))
            feas = rng.random((n, k)) < 0.6
            feas[:3] = False
            if k:
                scores[3, 0], feas[3, 0] = np.nan, True
                scores[4, 0], feas[4, 0] = np.nan, False
                scores[5, -1], feas[5, -1] = np.inf, True
            c = candidates.Candidates(None, None, feas, None, scores, None, None)
            got = candidates.choose_moves(c)
            want = REF.numpy_choose(feas, scores)
            np.testing.assert_array_equal(got, want)
            assert k == 0 or (got[:3] == -1).all() and got[3] == -1
