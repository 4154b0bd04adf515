"""The compiled world queries (fahpnav.core.kernels, through World) against the vectorised
numpy formulas over every pair (benchmarks/numpy_world.py: what World computed before the
kernels), bit for bit (a zero's sign aside: numpy's vectorised minimum picks either); and
World's k-d tree queries (world_near: the same loops over the pairs it selects) against
the all-pairs ones."""

from __future__ import annotations

import numpy as np
import pytest
from benchmark_module import load

from fahpnav.sim.world import Circle, Polygon, Rect, World

# the numpy formulas over every pair (what World computed before the kernels); the kernel
# benchmark times the same functions
REF = load("numpy_world")
_ref_clearance, _ref_segment_clearance, _ref_raycast = (REF.clearance, REF.segment_clearance,
                                                        REF.raycast)


def _worlds():
    rng = np.random.default_rng(7)
    star = [(50 + r * np.cos(a), 50 + r * np.sin(a))
            for a, r in zip(np.linspace(0, 2 * np.pi, 10, endpoint=False),
                            [20, 8] * 5, strict=True)]  # non-convex
    yield World((0, 0, 100, 100), (Circle((20, 20), 5), Rect((60, 10), (90, 25)),
                                   Polygon(tuple(star))))
    yield World((-np.inf, -np.inf, np.inf, np.inf), (Circle((0, 0), 3.0), Rect((5, 5), (8, 9))))
    yield World((0, 0, 50, 30))  # walls only
    obs = []
    for _ in range(12):
        x, y = rng.uniform(5, 95, 2)
        obs.append(Circle((x, y), rng.uniform(1, 4)) if rng.random() < 0.5
                   else Rect((x, y), (x + rng.uniform(1, 8), y + rng.uniform(1, 8))))
    yield World((0, 0, 110, 110), tuple(obs))
    yield _mixed_sizes_world(rng)


def _mixed_sizes_world(rng):
    """Small obstacles along a corridor, and one long wall and one big disc: obstacles in
    several size classes (``world_near.size_classes``), each kind."""
    obs = [Rect((60.0, 95.0), (940.0, 96.0)), Circle((500.0, -300.0), 320.0)]
    for x in np.linspace(10, 990, 40):
        y = rng.uniform(20, 80)
        obs.append(Circle((x, y), rng.uniform(1, 3)) if rng.random() < 0.5
                   else Rect((x, y), (x + rng.uniform(1, 4), y + rng.uniform(1, 4))))
    return World((0, 0, 1000, 100), tuple(obs))


def _queries(world, rng, n=40):
    b = np.array(world.bounds)
    b = np.where(np.isfinite(b), b, np.array([-20.0, -20.0, 20.0, 20.0]))
    p = rng.uniform(b[:2] - 2, b[2:] + 2, size=(n, 2))
    q = p + rng.normal(0, 6, size=(n, 2))
    if len(world.segments):  # exactly on vertices and edges: where signs of zero arise
        e = world.segments[rng.integers(0, len(world.segments), size=10)]
        p[:10], q[10:20] = e[:, 0], (e[:, 0] + e[:, 1]) / 2
    q[30:] = p[30:]  # zero-length segments
    return p, q, rng.uniform(-np.pi, np.pi, size=(n, 13))


def _same_bits(x, y):
    """Bit for bit, but 0.0 == -0.0 (and NaN == NaN)."""
    x, y = np.asarray(x, float) + 0.0, np.asarray(y, float) + 0.0  # -0.0 + 0.0 is 0.0
    assert x.shape == y.shape
    diff = x.view(np.int64) != y.view(np.int64)
    assert not diff.any(), f"{diff.sum()} differ, e.g. {x[diff][:3]} vs {y[diff][:3]}"


@pytest.mark.parametrize("k", range(5))
def test_kernels_match_the_numpy_formulas_bit_for_bit(k):
    world = list(_worlds())[k]
    rng = np.random.default_rng(k)
    for _ in range(3):
        p, q, ang = _queries(world, rng)
        _same_bits(world.clearance(p), _ref_clearance(world, p))
        _same_bits(world.segment_clearance(p, q), _ref_segment_clearance(world, p, q))
        for reach in (np.inf, 7.0):
            _same_bits(world.raycast(p, ang, reach), _ref_raycast(world, p, ang, reach))


@pytest.mark.parametrize("k", range(5))
def test_kernels_match_the_k_d_tree_queries(k):
    """Below the cap the k-d tree path (the loops over the pairs within reach) is exact: it
    must give the all-pairs numbers; this checks the pairs it selects."""
    world = list(_worlds())[k]
    p, q, ang = _queries(world, np.random.default_rng(10 + k))
    cap = 15.0
    near = world._near_clearance(p, cap)
    full = world.clearance(p)
    below = full < cap
    np.testing.assert_array_equal(near[below], full[below])
    assert (near[~below] >= cap).all()
    seg_near = world._near_segment_clearance(p, q, cap)
    seg = world.segment_clearance(p, q)
    np.testing.assert_array_equal(seg_near[seg < cap], seg[seg < cap])
    dirs = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    np.testing.assert_array_equal(world._near_raycast(p, dirs, cap), world.raycast(p, ang, cap))


def test_size_classes_partition_the_obstacles_and_keep_far_ones_out():
    """One class of all in order for obstacles of like size (the pairs, and their order, as
    with one tree); a long wall and a big disc in classes of their own, so that a query
    among the small obstacles meets only those near it (with one tree each query met
    nearly every obstacle: the wall's 440 radius padded every reach)."""
    from fahpnav.sim.world_near import size_classes

    assert [c.tolist() for c in size_classes([1.0, 2.0, 3.5, 0.5])] == [[0, 1, 2, 3]]
    assert size_classes([]) == []
    world = _mixed_sizes_world(np.random.default_rng(3))
    for radii in (world.circle_radii, world._poly_bounds[1]):
        classes = size_classes(radii)
        assert len(classes) >= 2
        assert sorted(np.concatenate(classes).tolist()) == list(range(len(radii)))
        assert classes[-1].tolist() == [int(np.argmax(radii))]
    p = np.random.default_rng(4).uniform([0, 20], [1000, 80], (200, 2))
    cap = 5.0
    i, k = world._near(1, p, cap, None)
    j, m = world._near(0, p, cap, None)
    polygons, circles = len(world._poly_bounds[1]), len(world.circle_radii)
    assert len(i) + len(j) < 0.1 * len(p) * (polygons + circles)
    # and still every obstacle within reach: the pairs' clearances give the exact ones
    full = world.clearance(p)
    near = world._near_clearance(p, cap)
    np.testing.assert_array_equal(near[full < cap], full[full < cap])


def test_known_values():
    """Hand-computed: a unit square obstacle in a 10 x 10 room."""
    w = World((0, 0, 10, 10), (Rect((4, 4), (5, 5)),))
    np.testing.assert_allclose(w.clearance(np.array([[2.0, 4.5], [4.5, 4.5], [0.5, 9.0]])),
                               [2.0, -0.5, 0.5])
    np.testing.assert_allclose(w.segment_clearance(np.array([[2.0, 4.5], [2.0, 7.0]]),
                                                   np.array([[8.0, 4.5], [4.5, 7.0]])),
                               [0.0, 2.0])
    np.testing.assert_allclose(w.raycast(np.array([[2.0, 4.5]]), np.array([[0.0, np.pi]])),
                               [[2.0, 2.0]])


def test_shared_edges_and_nan_follow_numpy():
    """Points on edges that neighbouring rects share (where numpy's vectorised minimum
    chooses a zero's sign its own way), and NaN queries: numpy's minimum propagates NaN, so
    an unknown position is never reported clear."""
    w = World((0, 0, 200, 100), tuple(Rect((10 + 5 * i, 10), (15 + 5 * i, 20))
                                      for i in range(9)))
    p = np.array([[10.0 + 5 * k, 15.0] for k in range(10)])
    _same_bits(w.clearance(p), _ref_clearance(w, p))
    nan = np.array([[np.nan, 5.0], [1.0, 1.0]])
    assert np.isnan(w.clearance(nan)[0]) and np.isnan(_ref_clearance(w, nan)[0])
    assert not w.swept_free(np.array([[1.0, 1.0]]), np.array([[np.nan, 5.0]]), 0.5)[0]
    assert np.isnan(w.raycast(np.array([[1.0, 1.0]]), np.array([[np.nan]])))[0, 0]


def test_one_start_clearance_is_broadcast_and_a_wrong_length_refused():
    """``p0_clearance`` of many segments from one start may be one number (the loops do
    not check bounds: a short array must be refused, not read past its end)."""
    w = World((0, 0, 10, 10), (Rect((4, 4), (5, 5)),))
    a = np.full((6, 2), 2.0)
    b = np.array([[2, 3], [4.5, 3], [6, 8], [8, 2], [1, 9], [2, 2.0]])
    c = float(w.clearance(a[:1])[0])
    np.testing.assert_array_equal(w.segment_clearance(a, b, p0_clearance=c),
                                  w.segment_clearance(a, b))
    with pytest.raises(ValueError):
        w.segment_clearance(a, b, p0_clearance=np.ones(3))


@pytest.mark.parametrize("seed", range(3))
def test_ray_casts_on_robots_disks_match_the_numpy_formula_bit_for_bit(seed):
    # origins inside disks (0), on their rims, rays grazing them; every exclusion form; and
    # both paths of raycast_disks (every pair below NEAR_MIN_PAIRS, k-d tree pairs above)
    from fahpnav.core.geometry import _directions, raycast_disks

    rng = np.random.default_rng(seed)
    for n, m in ((3, 4), (70, 80)):
        c = rng.uniform(0, 30, (m, 2))
        r = rng.uniform(0.3, 2.0, m)
        o = rng.uniform(0, 30, (n, 2))
        o[0] = c[0]                                    # inside
        o[1] = c[1] + [r[1], 0.0]                      # on the rim
        ang = rng.uniform(-np.pi, np.pi, (n, 13))
        ang[2, 0] = np.arctan2(c[2, 1] + r[2] - o[2, 1], c[2, 0] - o[2, 0])  # near tangent
        d = _directions(ang, n)
        own = rng.integers(-1, m, n)
        skip = rng.random((n, m)) < 0.2
        for reach in (np.inf, 6.0):
            _same_bits(raycast_disks(o, ang, c, r, max_range=reach),
                       REF.raycast_disks(o, d, c, r, np.zeros((n, m), bool), reach))
            _same_bits(raycast_disks(o, ang, c, r, skip, max_range=reach),
                       REF.raycast_disks(o, d, c, r, skip, reach))
            _same_bits(raycast_disks(o, ang, c, r, own, max_range=reach),
                       REF.raycast_disks(o, d, c, r, own[:, None] == np.arange(m), reach))


def _bounding_circle_queries(world, rng, n=60):
    """Queries on and about each polygon's bounding circle: points on it and a hair either
    side, at the farthest vertices, segments along its tangents, rays that graze it."""
    center, radius, _ = world._poly_bounds
    q = rng.integers(0, len(radius), n)
    a = rng.uniform(-np.pi, np.pi, n)
    u = np.stack([np.cos(a), np.sin(a)], axis=1)
    scale = 1.0 + rng.choice([-1e-12, 0.0, 1e-12, 1e-6, 0.05], n)
    p = center[q] + (radius[q] * scale)[:, None] * u
    edges = world.segments[: world.n_obstacle_segments]
    far = np.argmax(np.hypot(*(edges[:, 0] - center[np.searchsorted(
        world._poly_starts, np.arange(len(edges)), side="right") - 1]).T))
    p[:4] = edges[far, 0]  # a farthest vertex: on its circle
    tangent = np.stack([-u[:, 1], u[:, 0]], axis=1) * rng.uniform(0.5, 20.0, n)[:, None]
    b = p + tangent
    back = p - 30.0 * tangent / np.hypot(*tangent.T)[:, None]  # rays grazing the circle
    ang = np.repeat(np.arctan2(tangent[:, 1], tangent[:, 0])[:, None], 13, axis=1)
    ang[:, 1:] += rng.normal(0.0, 0.05, (n, 12))
    return p, b, back, ang


@pytest.mark.parametrize("k", [0, 1, 3, 4])
def test_bounding_circles_tangents_and_grazing_rays_match_numpy(k):
    """Near-degenerate queries (a polygon's bounding circle, its tangents, rays grazing it):
    the kernels give numpy's numbers bit for bit, every-pair and k-d-tree paths alike (a
    skip of far polygons by these circles, 44dd812, was reverted: near-parallel ray hits and
    near-collinear segments round past any bound; the independent review found both)."""
    world = list(_worlds())[k]
    rng = np.random.default_rng(20 + k)
    for _ in range(3):
        p, b, back, ang = _bounding_circle_queries(world, rng)
        _same_bits(world.clearance(p), _ref_clearance(world, p))
        _same_bits(world.segment_clearance(p, b), _ref_segment_clearance(world, p, b))
        _same_bits(world.segment_clearance(back, b), _ref_segment_clearance(world, back, b))
        for reach in (np.inf, 40.0):
            _same_bits(world.raycast(back, ang, reach), _ref_raycast(world, back, ang, reach))
        cap = 15.0
        full, near = world.clearance(back), world._near_clearance(back, cap)
        np.testing.assert_array_equal(near[full < cap], full[full < cap])
        seg, seg_near = (world.segment_clearance(back, b),
                         world._near_segment_clearance(back, b, cap))
        np.testing.assert_array_equal(seg_near[seg < cap], seg[seg < cap])
        dirs = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
        np.testing.assert_array_equal(world._near_raycast(back, dirs, cap),
                                      world.raycast(back, ang, cap))


def _crowded_polygons(rng, count=40):
    """Overlapping rectangles and non-convex polygons of many sizes, some nested, in a
    world where most of a query's polygons are far and some contain it: where the *_all
    loops skip polygons by their bounding circles, and where they must not."""
    obs = []
    for _ in range(count):
        x, y = rng.uniform(0, 100, 2)
        size = float(rng.choice([0.5, 3.0, 15.0]))
        if rng.random() < 0.5:
            obs.append(Rect((x, y), (x + size * rng.uniform(0.2, 1), y + size)))
        else:
            a = np.sort(rng.uniform(0, 2 * np.pi, 7))
            while np.diff(np.append(a, a[0] + 2 * np.pi)).max() >= np.pi:
                # a gap of pi or more can make the ring cross itself, which Polygon refuses
                a = np.sort(rng.uniform(0, 2 * np.pi, 7))
            r = size * rng.uniform(0.3, 1.0, 7)
            obs.append(Polygon(tuple((x + ri * np.cos(ai), y + ri * np.sin(ai))
                                     for ai, ri in zip(a, r, strict=True))))
    return World((-5, -5, 110, 110), tuple(obs))


@pytest.mark.parametrize("seed", range(4))
def test_polygons_skipped_by_their_bounds_change_no_bit(seed):
    """The all-obstacle loops skip a polygon whose bounding circle shows it cannot lower
    the minimum so far: on crowded, overlapping, nested polygons, with queries inside
    them, on their vertices and edges, segments through them and rays from inside (with
    and without a range: 12 queries keep a finite range on the all-obstacle loops), the
    values are still numpy's over every pair bit for bit. Most (query, polygon) pairs are
    ones the bound skips (read off the reference values), so the skip is exercised."""
    rng = np.random.default_rng(100 + seed)
    world = _crowded_polygons(rng)
    pc, pr, _ = world._poly_bounds
    for _ in range(3):
        p, q, ang = _queries(world, rng, n=60)
        c = world.clearance(p)
        assert (c < 0).any() and (c > 0).any()  # inside some, outside others
        ref = _ref_clearance(world, p)
        _same_bits(c, ref)
        low = np.hypot(*(p[:, None] - pc[None]).transpose(2, 0, 1)) - pr[None]
        assert (low > ref[:, None]).mean() > 0.5
        _same_bits(world.segment_clearance(p, q), _ref_segment_clearance(world, p, q))
        for m, reach in ((60, np.inf), (12, np.inf), (12, 9.0)):
            assert not world._go_near(m, reach)
            _same_bits(world.raycast(p[:m], ang[:m], reach),
                       _ref_raycast(world, p[:m], ang[:m], reach))


def test_a_ray_near_parallel_to_an_edge_keeps_its_hit():
    """A ray within 1e-12..1e-10 rad of an edge's direction gets its hit with a relative
    error up to ~1e-4 (the ray-edge formula divides by the sine of the angle): a bound too
    tight skipped the polygon and reported the disk behind it (an independent review's
    case, and random ones like it). The skip leaves every one of them as numpy's."""
    inf = np.inf
    tri = Polygon(((-403.3970016893374, 230.7736395139302),
                   (-406.91685827230924, 232.78726408430506),
                   (-407.3403168145655, 232.04704996519808)))
    w = World((-inf, -inf, inf, inf), (Circle((-403.3849228582688, 230.76672950767062),
                                              0.001), tri))
    o, ang = np.zeros((1, 2)), np.array([[2.621958807461964]])
    _same_bits(w.raycast(o, ang), _ref_raycast(w, o, ang, inf))
    rng = np.random.default_rng(1)
    gaps = 0
    for _ in range(3000):
        phi = rng.uniform(-np.pi, np.pi)
        delta = 10 ** rng.uniform(-12, -10) * rng.choice([-1, 1])
        dist, length = rng.uniform(10, 1000), rng.uniform(1, 50)
        d = np.array([np.cos(phi), np.sin(phi)])
        normal = np.array([-d[1], d[0]])
        a = dist * d - rng.uniform(-1e-2, 1e-2) * length * np.sin(delta) * normal
        b = a + length * np.array([np.cos(phi + delta), np.sin(phi + delta)])
        c = b + rng.uniform(1e-3, 1) * normal * rng.choice([-1, 1])
        poly = Polygon((tuple(a), tuple(b), tuple(c)))
        alone = World((-inf, -inf, inf, inf), (poly,))
        t = alone.raycast(o, np.array([[phi]]))[0, 0]
        cen, r = alone._poly_bounds[0][0], alone._poly_bounds[1][0]
        near = np.hypot(*cen) - r
        if not t < near:  # the formula's hit is no nearer than the polygon can be
            continue
        gaps += 1  # a disk between the two: the polygon's hit must still win
        disk = Circle(tuple(((t + near) / 2 + 1e-3) * d), 1e-3)
        w = World((-inf, -inf, inf, inf), (disk, poly))
        ray = np.array([[phi]])
        _same_bits(w.raycast(o, ray), _ref_raycast(w, o, ray, inf))
    assert gaps > 20  # 43 of the 3,000 (the review found 76 in 10,000)
