"""FAHP step policy: benefit monotonicity, swept-disk feasibility, going to the goal."""

import numpy as np
import pytest

from fahpnav.core import ahp as fahp
from fahpnav.planners import candidates as policy
from fahpnav.sim.sensing import ray_angles, scan
from fahpnav.sim.world import Rect, World

W = fahp.weights(fahp.PRESETS["dist"]).weights


def _eval(world, est, heading, goal, r=2.0, step=1.0, rng_=10.0):
    est = np.atleast_2d(np.asarray(est, float))
    h = np.array([heading], float)
    ang = ray_angles(h, 13, np.pi)
    read = scan(world, est, ang, rng_)
    return policy.evaluate(world, est, h, np.atleast_2d(goal), np.array([r]),
                           np.array([step]), ang, read, np.array([rng_]), W, 0.01)


def test_benefits_are_monotone():
    world = World((-100, -100, 100, 100))
    c = _eval(world, [0, 0], 0.0, [50, 0])
    pts = c.points[0]
    dist_goal = np.linalg.norm(pts - [50, 0], axis=1)
    order = np.argsort(dist_goal)
    # distance benefit decreases as the candidate's distance to the goal grows
    assert np.all(np.diff(c.benefits[0, order, 0]) <= 1e-12)
    # rotation benefit decreases with the turn still needed (goal far ahead on the x axis)
    turn = np.abs(np.arctan2(pts[:, 1], pts[:, 0]))
    o = np.argsort(turn)
    assert np.all(np.diff(c.benefits[0, o, 2]) <= 1e-9)
    # in open space nothing is sensed: safety is 1 everywhere
    np.testing.assert_allclose(c.benefits[0, :, 1], 1.0)


def test_safety_benefit_grows_with_clearance():
    world = World((-100, -100, 100, 100), (Rect((3.0, 4.0), (20.0, 6.0)),))  # wall on the left
    c = _eval(world, [0, 0], 0.0, [50, 0], rng_=20.0)
    pts, safety = c.points[0], c.benefits[0, :, 1]
    # candidates further from the wall (lower y) are safer
    left = pts[:, 1] > 0.5
    right = pts[:, 1] < -0.5
    assert safety[right].mean() > safety[left].mean()


def test_swept_disk_blocks_a_thin_wall_between_candidate_and_robot():
    # a thin wall crossing the straight-ahead ray: end point free but the sweep is not
    world = World((-100, -100, 100, 100), (Rect((2.5, -0.5), (2.6, 0.5)),))
    c = _eval(world, [0, 0], 0.0, [50, 0], r=0.2, step=5.0)
    ahead = 1 + 6  # ray index 6 of 13 is straight ahead (0 is goal-ward)
    assert not c.feasible[0, ahead] and not c.feasible[0, 0]
    assert c.feasible[0, 1]  # the ray 90 degrees to the right is free
    assert c.scores[0, ahead] == 0.0


def test_goes_to_goal_within_one_step():
    world = World((-100, -100, 100, 100))
    c = _eval(world, [0, 0], 1.0, [0.3, 0.4])  # goal at 0.5 < step 1, off the heading
    assert c.reaches_goal[0]
    k = policy.choose_moves(c)[0]
    np.testing.assert_allclose(c.points[0, k], [0.3, 0.4])


def test_no_feasible_move_turns_in_place():
    est = np.array([[0.0, 0.0]])
    h = policy.turn_in_place(est, np.array([0.0]), np.array([[0.0, 10.0]]), np.pi)
    assert h[0] == pytest.approx(np.pi / 2)  # toward the goal's side (left)


def test_choose_moves_is_fahp_choose_per_robot():
    """The vectorised eq. 20 agrees with fahp.choose (the per-robot reference) on random
    scores with exact ties, near ties within TIE_TOL and robots with no feasible move."""
    rng = np.random.default_rng(3)
    scores = rng.choice([0.1, 0.2, 0.3], size=(300, 14))  # many exact ties
    scores[::7, 5] += fahp.TIE_TOL / 2                     # near ties count as ties
    feasible = rng.random((300, 14)) < 0.6
    feasible[::11] = False
    got = policy.choose_moves(_Scored(scores, feasible))
    want = [fahp.choose(s, f) for s, f in zip(scores, feasible, strict=True)]
    np.testing.assert_array_equal(got, want)
    assert (got == -1).sum() >= 300 // 11 and len(set(got.tolist())) > 5


class _Scored:  # the two fields of policy.Candidates that choose_moves reads
    def __init__(self, scores, feasible):
        self.scores, self.feasible = scores, feasible


@pytest.mark.parametrize("scene", ["sim1-dist", "sim1-safety"])
def test_a_robot_alone_scores_as_if_its_own_disk_were_seen_and_excluded(scene):
    """A robot alone skips the scan of the robots' disks and the swept test against them
    (its own disk, which it ignores, is the only one): the candidates are those of the
    general path, every robot's disk given to ``scan`` and ``evaluate`` with itself
    excluded, bit for bit (noise on, so the readings are not all infinite)."""
    from dataclasses import fields

    from fahpnav.io.scenarios import load_scenario
    from fahpnav.planners import make_planner
    from fahpnav.sim import State

    s = load_scenario(scene)
    p = make_planner("fahp")
    p.reset(s)
    state = State(0.0, 0, s.starts(), np.array([r.heading for r in s.robots]),
                  np.ones(s.n, dtype=bool), s.starts(), 0.03)
    idx = np.arange(s.n)
    got = p.candidates(state, np.random.default_rng(5), idx, idx)
    angles = ray_angles(state.headings, p.rays, p.fov)
    readings = scan(s.world, state.est, angles, p.ranges, others=state.est, radii=p.radii,
                    exclude=idx, sigma=0.03, rng=np.random.default_rng(5))
    want = policy.evaluate(s.world, state.est, state.headings, p.aims, p.radii, p.reach,
                           angles, readings, p.ranges, p.w_obj, s.goal_tolerance,
                           (state.est, p.radii, idx), margin=p.config.sweep_margin)
    assert s.n == 1 and np.isfinite(readings).any()
    for f in fields(got):
        np.testing.assert_array_equal(getattr(got, f.name), getattr(want, f.name), f.name)
