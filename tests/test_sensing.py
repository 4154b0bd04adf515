"""LiDAR: ranges within range, agreement with brute-force marching, seeded noise."""

import numpy as np
import pytest

from fahpnav.sim.sensing import noisy_positions, ray_angles, scan
from fahpnav.sim.world import Circle, Rect, World


def _scene(seed):
    rng = np.random.default_rng(seed)
    obs = [Circle(tuple(rng.uniform(20, 180, 2)), float(rng.uniform(3, 15))) for _ in range(6)]
    obs += [Rect((x, y), (x + 12, y + 8)) for x, y in rng.uniform(20, 170, (3, 2))]
    return World((0, 0, 200, 200), tuple(obs)), rng


def _march(world, o, a, rmax, others, radii, step=0.01):
    """Independent reference: walk along the ray until a point is inside something."""
    d = np.arange(0, rmax + step, step)
    pts = o + d[:, None] * np.array([np.cos(a), np.sin(a)])
    inside = world.clearance(pts) <= 0
    if len(others):
        inside |= (np.linalg.norm(pts[:, None] - others[None], axis=2) <= radii).any(axis=1)
    hit = np.flatnonzero(inside)
    return d[hit[0]] if len(hit) else np.inf


def test_default_rays_are_the_papers():
    a = ray_angles(np.array([0.3]), 13, np.pi)
    np.testing.assert_allclose(np.diff(a[0]), np.pi / 12)
    assert a[0, 0] == pytest.approx(0.3 - np.pi / 2) and a[0, -1] == pytest.approx(0.3 + np.pi / 2)


@pytest.mark.parametrize("seed", range(4))
def test_scan_matches_brute_force_and_respects_range(seed):
    world, rng = _scene(seed)
    pos = rng.uniform(5, 195, (12, 2))
    pos = pos[world.clearance(pos) > 1]
    others = rng.uniform(20, 180, (3, 2))
    radii = np.full(3, 5.0)
    heads = rng.uniform(-np.pi, np.pi, len(pos))
    ang = ray_angles(heads, 13, np.pi)
    rmax = 40.0
    got = scan(world, pos, ang, rmax, others=others, radii=radii)
    assert np.all((got <= rmax) | np.isinf(got))
    for i in range(len(pos)):
        inside_other = np.linalg.norm(others - pos[i], axis=1) <= radii
        if inside_other.any():
            continue
        for k in range(13):
            ref = _march(world, pos[i], ang[i, k], rmax, others, radii)
            if np.isinf(ref):
                assert np.isinf(got[i, k])
            else:
                assert got[i, k] == pytest.approx(ref, abs=0.02)


def test_robot_does_not_see_itself():
    world = World((0, 0, 100, 100))
    p = np.array([[50.0, 50.0]])
    ang = ray_angles(np.zeros(1), 13, np.pi)
    seen = scan(world, p, ang, 30.0, others=p, radii=np.array([5.0]))
    hidden = scan(world, p, ang, 30.0, others=p, radii=np.array([5.0]),
                  exclude=np.array([[True]]))
    assert np.all(seen == 0) and np.all(np.isinf(hidden))


def test_noise_is_seeded_and_multiplicative():
    world, _ = _scene(1)
    pos = np.array([[100.0, 5.0]])
    ang = ray_angles(np.array([np.pi / 2]), 13, np.pi)
    exact = scan(world, pos, ang, 500.0)
    a = scan(world, pos, ang, 500.0, sigma=0.03, rng=np.random.default_rng(7))
    b = scan(world, pos, ang, 500.0, sigma=0.03, rng=np.random.default_rng(7))
    np.testing.assert_array_equal(a, b)
    rel = a[np.isfinite(exact)] / exact[np.isfinite(exact)] - 1
    assert 0 < np.abs(rel).max() < 0.2
    with pytest.raises(ValueError, match="Generator"):
        scan(world, pos, ang, 500.0, sigma=0.03)


def test_position_noise_scale():
    rng = np.random.default_rng(3)
    p = np.zeros((20000, 2))
    est = noisy_positions(p, np.full(20000, 10.0), 0.03, rng)
    assert est.std() == pytest.approx(0.3, rel=0.05)  # 3% of a 10-unit step per axis
    np.testing.assert_array_equal(noisy_positions(p, np.ones(20000), 0.0, None), p)


@pytest.mark.parametrize("n", [3, 400])  # 400 robots: the k-d tree paths (world and disks)
def test_scan_with_the_callers_directions_is_the_same_scan(n):
    """A decision computes its rays' directions once and hands them to the scan (world and
    robots) and to the candidates: the readings are those the scan computes itself, bit
    for bit, on the all-pairs and the near paths; a wrong shape is refused."""
    from fahpnav.core.geometry import _directions

    world, rng = _scene(n)
    pos = rng.uniform(5, 195, (n, 2))
    ang = ray_angles(rng.uniform(-np.pi, np.pi, n), 13, np.pi)
    radii = np.full(n, 2.0)
    kw = dict(others=pos, radii=radii, exclude=np.arange(n), sigma=0.03)
    own = scan(world, pos, ang, 40.0, rng=np.random.default_rng(3), **kw)
    given = scan(world, pos, ang, 40.0, rng=np.random.default_rng(3),
                 dirs=_directions(ang, n), **kw)
    np.testing.assert_array_equal(own, given)
    assert np.isfinite(own).any() and np.isinf(own).any()
    with pytest.raises(ValueError, match="dirs must have shape"):
        scan(world, pos, ang, 40.0, rng=np.random.default_rng(3),
             dirs=_directions(ang, n)[:, :, :1], **kw)


def test_a_range_per_ray_instead_of_per_robot_is_refused():
    """``max_range`` is a number or one per position: three ranges for one robot's three
    rays would broadcast against its row and read as something else (an independent
    review); refused in one line."""
    world = World((0, 0, 10, 10), (Circle((5, 5), 1),))
    with pytest.raises(ValueError, match="max_range must be a number or one per position"):
        scan(world, [[1.0, 1.0]], [[0.0, 0.5, 1.0]], np.array([3.0, 20.0, 20.0]))
    two = scan(world, [[1.0, 1.0], [9.0, 9.0]], [[0.0], [np.pi]], np.array([3.0, 20.0]))
    assert np.isinf(two[0, 0]) and two[1, 0] == pytest.approx(9.0)  # the west wall
