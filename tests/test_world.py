"""Tests for fahpnav.sim.world.

Shapely is the independent oracle for distances, containment and ray/boundary
intersections: it shares no code with fahpnav.sim.world (which is pure numpy).
Circle distances in the oracle are computed analytically (exact), and for ray casts
circles are approximated by shapely buffers (quad_segs=256) with a matching tolerance.
"""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, box
from shapely.geometry import Polygon as ShPolygon

from fahpnav.core.geometry import (
    point_segment_distance,
    points_in_polygon,
    raycast_disks,
    segment_segment_distance,
)
from fahpnav.sim.world import Circle, Polygon, Rect, World

SIZE = 100.0


def random_scene(seed: int, n_circles: int = 4, n_rects: int = 3, n_polys: int = 4) -> World:
    """Seeded scene in [0, 100]^2: circles, rects and star-shaped (often concave) polygons."""
    rng = np.random.default_rng(seed)
    obs: list = []
    for _ in range(n_circles):
        obs.append(Circle(tuple(rng.uniform(10, 90, 2)), float(rng.uniform(2, 10))))
    for _ in range(n_rects):
        lo = rng.uniform(5, 80, 2)
        obs.append(Rect(tuple(lo), tuple(lo + rng.uniform(2, 15, 2))))
    for _ in range(n_polys):
        k = int(rng.integers(4, 10))
        # angular gaps < pi, so vertices sorted by angle give a simple star-shaped polygon
        ang = 2 * np.pi * (np.arange(k) + rng.uniform(0, 0.8, k)) / k
        rad = rng.uniform(3, 12, k)
        c = rng.uniform(15, 85, 2)
        v = c + np.stack([rad * np.cos(ang), rad * np.sin(ang)], axis=1)
        if rng.random() < 0.5:
            v = v[::-1]  # clockwise
        obs.append(Polygon(tuple(map(tuple, v))))
    return World((0.0, 0.0, SIZE, SIZE), tuple(obs))


def sh_polys(world: World) -> list[ShPolygon]:
    out = [ShPolygon(p.vertices) for p in world.polygon_obstacles]
    assert all(p.is_valid for p in out)
    return out


def oracle_clearance(world: World, pts: np.ndarray) -> np.ndarray:
    """Signed clearance via shapely (valid for points inside the bounds)."""
    geoms = shapely.points(pts)
    vals = [shapely.distance(box(*world.bounds).exterior, geoms)]
    for p in sh_polys(world):
        d = shapely.distance(p.exterior, geoms)
        vals.append(np.where(shapely.contains(p, geoms), -d, d))
    for c, r in zip(world.circle_centers, world.circle_radii, strict=True):
        vals.append(np.hypot(*(pts - c).T) - r)
    return np.min(vals, axis=0)


def oracle_segment_clearance(world: World, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    lines = shapely.linestrings(np.stack([a, b], axis=1))
    vals = [shapely.distance(box(*world.bounds).exterior, lines)]
    vals += [shapely.distance(p, lines) for p in sh_polys(world)]  # 0 if touching/inside
    for c, r in zip(world.circle_centers, world.circle_radii, strict=True):
        vals.append(np.maximum(shapely.distance(Point(c), lines) - r, 0.0))
    ends = np.minimum(oracle_clearance(world, a), oracle_clearance(world, b))
    return np.minimum(np.min(vals, axis=0), ends)


# ------------------------------------------------------------------ clearance vs shapely


@pytest.mark.parametrize("seed", range(5))
def test_clearance_matches_shapely(seed):
    world = random_scene(seed)
    rng = np.random.default_rng(1000 + seed)
    pts = rng.uniform(-5, SIZE + 5, (400, 2))
    got = world.clearance(pts)
    inside = world.inside_bounds(pts)
    np.testing.assert_allclose(got[inside], oracle_clearance(world, pts[inside]), atol=1e-9)
    assert np.all(got[~inside] < 0)
    assert (got < 0).any() and (got[inside] < 0).any() and (got > 0).any()


@pytest.mark.parametrize("seed", range(5))
def test_segment_clearance_matches_shapely(seed):
    world = random_scene(seed)
    rng = np.random.default_rng(2000 + seed)
    a = rng.uniform(0.5, SIZE - 0.5, (300, 2))
    b = np.clip(a + rng.normal(0, 15, (300, 2)), 0.5, SIZE - 0.5)
    got = world.segment_clearance(a, b)
    np.testing.assert_allclose(got, oracle_segment_clearance(world, a, b), atol=1e-9)
    # the scene must exercise crossing-but-free-endpoints segments
    endpoints_free = np.minimum(world.clearance(a), world.clearance(b)) > 0
    assert (endpoints_free & (got == 0)).any()
    np.testing.assert_array_equal(world.swept_free(a, b, 1.0), got >= 1.0)


# -------------------------------------------------------------------- raycast vs shapely


@pytest.mark.parametrize("seed", range(3))
def test_raycast_matches_shapely(seed):
    world = random_scene(seed)
    rng = np.random.default_rng(3000 + seed)
    n, r = 40, 24
    o = rng.uniform(1, SIZE - 1, (n, 2))
    ang = rng.uniform(-np.pi, np.pi, (n, r))
    got = world.raycast(o, ang)
    d = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    ring_list = [box(*world.bounds).exterior] + [p.exterior for p in sh_polys(world)]
    for c, rad in zip(world.circle_centers, world.circle_radii, strict=True):
        ring_list.append(Point(c).buffer(rad, quad_segs=256).exterior)
    rings = shapely.union_all(ring_list)
    shapely.prepare(rings)
    far = o[:, None, :] + 1000.0 * d
    rays = shapely.linestrings(np.stack([np.broadcast_to(o[:, None], far.shape), far], -2))
    hits = shapely.intersection(rays, rings)
    expected = shapely.distance(shapely.points(np.broadcast_to(o[:, None], far.shape)), hits)
    expected = np.where((oracle_clearance(world, o) < 0)[:, None], 0.0, expected)
    # skip rays nearly tangent to a circle, where the buffered polygon may differ a lot
    rel = o[:, None, None, :] - world.circle_centers  # (n, 1, C, 2)
    perp = np.abs(d[:, :, None, 0] * rel[..., 1] - d[:, :, None, 1] * rel[..., 0])
    tangent = (np.abs(perp / world.circle_radii - 1) < 1e-3).any(axis=-1)
    assert tangent.mean() < 0.05
    np.testing.assert_allclose(got[~tangent], expected[~tangent], atol=2e-3)
    assert (got == 0).any() and np.isfinite(got).all()


def test_raycast_inf_and_max_range():
    inf = math.inf
    open_world = World((-inf, -inf, inf, inf), (Circle((5.0, 0.0), 1.0),))
    t = open_world.raycast(np.zeros((1, 2)), np.array([[0.0, np.pi, np.pi / 2]]))
    np.testing.assert_allclose(t, [[4.0, inf, inf]])
    empty = World((-inf, -inf, inf, inf))
    assert np.isinf(empty.raycast(np.zeros((3, 2)), np.zeros((3, 5)))).all()
    huge = World((-1e9, -1e9, 1e9, 1e9))
    np.testing.assert_allclose(huge.raycast(np.zeros((1, 2)), np.array([[0.0, np.pi]])), 1e9)
    t = open_world.raycast(np.zeros((1, 2)), np.array([[0.0]]), max_range=3.0)
    assert np.isinf(t).all()


def test_raycast_origin_inside_reads_zero():
    world = World((0, 0, 10, 10), (Rect((2, 2), (4, 4)), Circle((7, 7), 1)))
    o = np.array([[3.0, 3.0], [7.2, 7.0], [11.0, 5.0], [5.0, 5.0]])
    t = world.raycast(o, np.tile(np.linspace(0, 6, 8), (4, 1)))
    assert (t[:3] == 0).all() and (t[3] > 0).all()


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), scene=st.integers(0, 4))
def test_raycast_hit_is_first_contact(seed, scene):
    """Brute-force march: every point before the hit is free; the hit point is on a surface."""
    world = random_scene(scene)
    rng = np.random.default_rng(seed)
    o = rng.uniform(0, SIZE, (8, 2))
    ang = rng.uniform(-4, 4, (8, 6))
    t = world.raycast(o, ang)
    assert (t >= 0).all()
    d = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    frac = np.linspace(0, 1, 50)[:-1]
    march = o[:, None, None, :] + (t[..., None, None] * frac[:, None]) * d[:, :, None, :]
    cl = world.clearance(march.reshape(-1, 2)).reshape(march.shape[:3])
    free = world.clearance(o) > 0
    assert (cl[free] >= -1e-9).all()
    hit = world.clearance((o[:, None, :] + t[..., None] * d).reshape(-1, 2))
    assert np.abs(hit.reshape(t.shape)[free]).max() < 1e-7


def test_raycast_disks_exclude():
    centers = np.array([[0.0, 0.0], [5.0, 0.0]])
    radii = np.array([1.0, 1.0])
    ang = np.array([[0.0, np.pi], [np.pi, 0.0]])
    t = raycast_disks(centers, ang, centers, radii)
    assert (t == 0).all()  # each origin is inside its own disk
    t = raycast_disks(centers, ang, centers, radii, exclude=np.eye(2, dtype=bool))
    np.testing.assert_allclose(t, [[4.0, np.inf], [4.0, np.inf]])
    by_index = raycast_disks(centers, ang, centers, radii, exclude=np.array([0, 1]))
    np.testing.assert_array_equal(by_index, t)
    np.testing.assert_array_equal(raycast_disks(centers, ang, centers, radii,
                                                exclude=np.array([-1, -1])), 0.0)
    t = raycast_disks(centers, ang, centers, radii, np.eye(2, dtype=bool), max_range=3.5)
    assert np.isinf(t).all()
    with pytest.raises(ValueError):
        raycast_disks(centers, ang, centers, radii, exclude=np.ones((2, 3), dtype=bool))


# ------------------------------------------------------------------- swept disk, by hand


def test_swept_disk_beside_rect_corner():
    world = World((-50, -50, 50, 50), (Rect((0, 0), (10, 10)),))
    a, b = np.array([[16.0, 6.0]]), np.array([[6.0, 16.0]])  # passes corner (10,10) at sqrt 2
    r = math.sqrt(2)
    np.testing.assert_allclose(world.segment_clearance(a, b), r, atol=1e-12)
    assert world.swept_free(a, b, r - 1e-9).all()
    assert not world.swept_free(a, b, r + 1e-9).any()


def test_swept_disk_through_thin_polygon():
    sliver = Polygon(((0.0, -5.0), (0.02, 0.0), (0.0, 5.0)))
    world = World((-10, -10, 10, 10), (sliver,))
    a, b = np.array([[-3.0, 0.0]]), np.array([[3.0, 0.0]])
    assert (world.clearance(np.vstack([a, b])) > 2.9).all()
    assert world.segment_clearance(a, b)[0] == 0.0
    assert not world.swept_free(a, b, 0.1).any()
    # a segment wholly inside an obstacle (no edge crossing) is not free either
    block = World((-10, -10, 10, 10), (Rect((-5, -5), (5, 5)),))
    assert block.segment_clearance(np.array([[-1.0, 0]]), np.array([[1.0, 0]]))[0] < 0


def test_swept_disk_along_wall_and_zero_length():
    world = World((0, 0, 10, 10), (Circle((5, 5), 1),))
    a, b = np.array([[1.0, 0.5], [1.0, 0.0]]), np.array([[9.0, 0.5], [9.0, 0.0]])
    np.testing.assert_allclose(world.segment_clearance(a, b), [0.5, 0.0], atol=1e-12)
    assert world.swept_free(a, b, 0.5 - 1e-9)[0] and not world.swept_free(a, b, 0.5 + 1e-9)[0]
    p = np.array([[2.0, 3.0], [5.0, 5.5], [5.0, 7.0]])
    np.testing.assert_allclose(world.segment_clearance(p, p), world.clearance(p))
    np.testing.assert_allclose(world.clearance(p), [2.0, -0.5, 1.0])


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**31))
def test_segment_clearance_properties(seed):
    world = random_scene(seed % 5)
    rng = np.random.default_rng(seed)
    a, b = rng.uniform(-2, SIZE + 2, (2, 20, 2))
    sc = world.segment_clearance(a, b)
    assert (sc <= np.minimum(world.clearance(a), world.clearance(b)) + 1e-12).all()
    np.testing.assert_array_equal(world.segment_clearance(a, a), world.clearance(a))
    np.testing.assert_allclose(world.segment_clearance(b, a), sc, atol=1e-12)


# ------------------------------------------------------------------- helpers vs shapely

coord = st.integers(-4, 4).map(float)  # small integer grid: many parallel/collinear cases
point = st.tuples(coord, coord)


def _sh(a, b):
    return Point(a) if a == b else LineString([a, b])


@settings(max_examples=300, deadline=None)
@given(a0=point, a1=point, b0=point, b1=point)
def test_segment_segment_distance_matches_shapely(a0, a1, b0, b1):
    got = segment_segment_distance(a0, a1, b0, b1)
    assert got == pytest.approx(_sh(a0, a1).distance(_sh(b0, b1)), abs=1e-12)
    assert got == pytest.approx(segment_segment_distance(b1, b0, a1, a0), abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(p=point, a=point, b=point)
def test_point_segment_distance_matches_shapely(p, a, b):
    assert point_segment_distance(p, a, b) == pytest.approx(Point(p).distance(_sh(a, b)))


def test_point_in_concave_polygon():
    ell = ((0, 0), (4, 0), (4, 1), (1, 1), (1, 4), (0, 4))  # L shape
    pts = np.array([[0.5, 0.5], [2, 2], [0.5, 3], [3, 0.5], [5, 5], [3, 3], [-1, 0.5]])
    expect = [True, False, True, True, False, False, False]
    np.testing.assert_array_equal(points_in_polygon(pts, ell), expect)
    np.testing.assert_array_equal(points_in_polygon(pts, ell[::-1]), expect)
    world = World((-10, -10, 10, 10), (Polygon(ell),))
    cl = world.clearance(pts)
    np.testing.assert_array_equal(cl < 0, expect)
    np.testing.assert_allclose(cl[:2], [-0.5, 1.0])
    rng = np.random.default_rng(7)
    q = rng.uniform(-1, 5, (500, 2))
    sh = shapely.contains(ShPolygon(ell), shapely.points(q))
    np.testing.assert_array_equal(points_in_polygon(q, ell), sh)


def test_point_in_polygon_many_vertices():
    th = np.linspace(0, 2 * np.pi, 600, endpoint=False)
    ring = np.stack([np.cos(th), np.sin(th)], 1)
    assert points_in_polygon(np.array([[0.0, 0.0], [0.99, 0], [1.01, 0]]), ring).tolist() == [
        True,
        True,
        False,
    ]


def test_clearance_sign_outside_bounds_and_inside_obstacles():
    world = World((0, 0, 10, 10), (Circle((5, 5), 2), Rect((1, 1), (3, 2))))
    pts = np.array([[-1, 5], [5, 11], [-1, -1], [5, 5], [2, 1.5], [8, 8]])
    cl = world.clearance(pts)
    np.testing.assert_array_equal(cl < 0, [True, True, True, True, True, False])
    np.testing.assert_allclose(cl[[0, 1, 3, 4, 5]], [-1, -1, -2, -0.5, 2])
    np.testing.assert_array_equal(world.inside_bounds(pts), [0, 0, 0, 1, 1, 1])
    np.testing.assert_array_equal(world.inside_bounds(pts, margin=2.5), [0, 0, 0, 1, 0, 0])


# --------------------------------------------------------------- dataclasses, validation


@pytest.mark.parametrize(
    "make",
    [
        lambda: Circle((0, 0), 0),
        lambda: Circle((0, 0), -1),
        lambda: Circle((0, 0), float("nan")),
        lambda: Circle((0, float("inf")), 1),
        lambda: Rect((0, 0), (1, 0)),
        lambda: Rect((2, 0), (1, 1)),
        lambda: Polygon(((0, 0), (1, 1))),
        lambda: Polygon(((0, 0), (1, 1), (2, 2))),
        lambda: Polygon(((0.1, 0.1), (0.2, 0.2), (0.3, 0.3))),
        lambda: World((0, 0, 0, 1)),
        lambda: World((0, 0, 1)),
        lambda: World((0, 0, 1, float("nan"))),
    ],
)
def test_validation_errors(make):
    with pytest.raises(ValueError):
        make()


def test_world_rejects_unknown_obstacle():
    with pytest.raises(TypeError):
        World((0, 0, 1, 1), ("rock",))


def test_orientation_arrays_and_equality():
    cw = Polygon(((0, 0), (0, 1), (1, 1), (1, 0)))
    assert cw.signed_area == -1.0 and Polygon(cw.ccw()).signed_area == 1.0
    assert cw.vertices == ((0, 0), (0, 1), (1, 1), (1, 0))  # stored as given
    assert Rect((0, 0), (2, 3)).as_polygon().signed_area == 6.0
    obs = (Circle((5, 5), 1), Rect((1, 1), (2, 2)), cw)
    world = World((0, 0, 10, 10), obs)
    assert world.circle_centers.shape == (1, 2) and world.circle_radii.shape == (1,)
    assert world.segments.shape == (4 + 4 + 4, 2, 2) and world.n_obstacle_segments == 8
    assert all(p.signed_area > 0 for p in world.polygon_obstacles)
    for arr in (world.circle_centers, world.circle_radii, world.segments):
        with pytest.raises(ValueError):
            arr[...] = 0
    assert world == World((0, 0, 10, 10), obs) and hash(world) == hash(World([0, 0, 10, 10], obs))
    assert World((0, 0, 10, 10)).segments.shape == (4, 2, 2)


def test_nearby_keeps_close_obstacles():
    world = random_scene(3, n_circles=30, n_rects=30, n_polys=30)
    center, radius = np.array([50.0, 50.0]), 20.0
    sub = world.nearby(center, radius)
    assert 0 < len(sub.obstacles) < len(world.obstacles) and sub.bounds == world.bounds
    rng = np.random.default_rng(5)
    pts = center + rng.uniform(-10, 10, (300, 2))
    full, part = world.clearance(pts), sub.clearance(pts)
    assert (part >= full - 1e-12).all()
    # a point whose nearest surface is within reach of the kept region sees it in the sub-world
    near = full <= radius - np.hypot(*(pts - center).T)
    np.testing.assert_allclose(part[near], full[near])
    assert near.sum() > 100


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_queries_within_reach_match_all_pairs(monkeypatch, seed):
    """The k-d tree path (queries limited to obstacles within reach) gives the all-pairs
    answer bit for bit wherever that answer is within reach, and never less elsewhere."""
    import fahpnav.core.geometry as world_module

    world = random_scene(seed, n_circles=25, n_rects=25, n_polys=25)
    rng = np.random.default_rng(seed)
    a = rng.uniform(-5, SIZE + 5, (400, 2))  # some inside obstacles, some outside bounds
    b = a + rng.uniform(-3, 3, (400, 2))
    ang = rng.uniform(-4, 4, (400, 13))
    cap, reach = 2.0, 15.0
    centers, radii = rng.uniform(0, SIZE, (300, 2)), rng.uniform(0.5, 3, 300)
    exclude = rng.random((400, 300)) < 0.1
    own = rng.integers(-1, 300, 400)  # one ignored disk per origin (-1: none)

    def queries():
        return (world.clearance(a, cap), world.segment_clearance(a, b, cap),
                world.raycast(a, ang, reach),
                raycast_disks(a, ang, centers, radii, exclude, max_range=reach),
                raycast_disks(a, ang, centers, radii, own, max_range=reach))

    monkeypatch.setattr(world_module, "NEAR_MIN_PAIRS", 10**12)  # every pair
    full = queries()
    monkeypatch.setattr(world_module, "NEAR_MIN_PAIRS", 0)  # only pairs within reach
    near = queries()
    for f, n in zip(full[:2], near[:2], strict=True):
        below = f < cap
        np.testing.assert_array_equal(n[below], f[below])
        assert (n[~below] >= cap).all() and below.sum() > 20 and (~below).sum() > 20
        assert (f < 0).any()  # inside obstacles / outside the bounds are covered
    for f, n in zip(full[2:], near[2:], strict=True):
        np.testing.assert_array_equal(n, f)
        assert np.isfinite(f).mean() > 0.2 and np.isinf(f).any()


def test_norms_are_numpys_bit_for_bit():
    """``geometry.norms`` replaces ``np.linalg.norm(v, axis=-1)`` in the simulator's and the
    planners' hot paths: the same bits (NaN's too), over magnitudes from subnormal to
    overflowing, zeros of both signs and infinities; any rank."""
    from fahpnav.core.geometry import norms

    rng = np.random.default_rng(5)
    for scale in (1e-310, 1e-8, 1.0, 1e8, 1e160):
        v = rng.normal(size=(20_000, 2)) * scale
        v[::97] = np.inf
        v[::89, 1] = np.nan
        v[::83, 0] = -0.0
        v[::79] = 0.0
        with np.errstate(over="ignore"):
            ref, got = np.linalg.norm(v, axis=1), norms(v)
        assert (ref.view(np.int64) == got.view(np.int64)).all()
    w = rng.normal(size=(4, 33, 2))
    assert (np.linalg.norm(w, axis=-1).view(np.int64) == norms(w).view(np.int64)).all()


def test_unit_vectors_are_the_division_with_zero_where_no_length():
    # the one helper the planners' "direction to the goal" now share: v / length row by
    # row, bit for bit, and 0 (not NaN) for a zero or negative length
    from fahpnav.core.geometry import norms, unit_vectors

    rng = np.random.default_rng(2)
    v = rng.normal(0, 300, (50, 2))
    v[3] = 0.0
    n = norms(v)
    u = unit_vectors(v, n)
    ok = n > 0
    assert (u[ok] == v[ok] / n[ok][:, None]).all() and (u[~ok] == 0).all()
    h = np.hypot(v[:, 0], v[:, 1])  # another caller's lengths: its own division
    assert (unit_vectors(v, h)[ok] == v[ok] / h[ok][:, None]).all()


@pytest.mark.parametrize("vertices, edges", [
    # a bow-tie (a new user's trial: accepted, then the route search read it as a wall)
    ([(300, 60), (520, 260), (450, 60), (300, 230)],
     "vertex 0 to 1 and its edge from vertex 2 to 3"),
    # a symmetric one has zero area: it was refused as "collinear or repeated vertices"
    ([(0, 0), (2, 2), (2, 0), (0, 2)], "vertex 0 to 1 and its edge from vertex 2 to 3"),
    # closed by a copy of the first vertex: the user's indices still (a review: 2 to 3
    # and 4 to 1)
    ([(300, 60), (520, 260), (450, 60), (300, 230), (300, 60)],
     "vertex 0 to 1 and its edge from vertex 2 to 3"),
    # an edge that touches another's end, the user's own indices though vertex 1 repeats
    ([(0, 0), (4, 0), (4, 0), (4, 4), (2, 0), (0, 4)],
     "vertex 0 to 1 and its edge from vertex 3 to 4"),
])
def test_self_intersecting_polygons_are_refused_naming_two_edges(vertices, edges):
    with pytest.raises(ValueError, match="self-intersecting") as err:
        Polygon(tuple(vertices))
    assert edges in str(err.value)


@pytest.mark.parametrize("vertices", [
    [(0, 0), (4, 0), (4, 4), (0, 4)],
    [(0, 0), (4, 0), (4, 4), (0, 4), (0, 0)],          # closed by repeating the first
    [(0, 0), (4, 0), (4, 4), (2, 1), (0, 4)],          # concave
    [(0, 0), (4, 0), (2, 3)],
])
def test_simple_polygons_stay_accepted(vertices):
    assert Polygon(tuple(vertices)).signed_area > 0


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 4), st.integers(0, 4)), min_size=4, max_size=7))
def test_self_intersection_agrees_with_shapely(vertices):
    """On a 5 x 5 grid (many touching and collinear edges, repeated vertices and rings
    closed by a copy of the first among them), a ring is refused as self-intersecting
    exactly when shapely's ``LinearRing.is_simple`` (the independent reference) says it
    is not simple."""
    from shapely.geometry import LinearRing

    try:
        Polygon(tuple(vertices))
        crossed = False
    except ValueError as exc:
        crossed = "self-intersecting" in str(exc)
        if not crossed:  # zero area, after the crossing test: shapely calls it simple
            return
    assert crossed == (not LinearRing(vertices).is_simple), vertices
