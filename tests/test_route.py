"""The route layer (fahpnav.planners.route): geodesic lengths against independent
computations, reachable waypoints, routes round shelves and pockets."""

import math

import networkx as nx
import numpy as np
import pytest
import shapely
from benchmark_module import load
from shapely.geometry import LineString, Point
from shapely.geometry import Polygon as SPoly

import fahpnav.planners.route as route
import fahpnav.planners.route_geometry as route_geometry
from fahpnav.sim import generate
from fahpnav.sim.scenario import from_dict
from fahpnav.sim.world import Circle, Rect, World

REF = load("numpy_route")  # the numpy code the compiled loops replaced

R = 1.0


def follow(routes, world, p, goal, step=0.5, cycles=2000, check=None):
    """Drive a point robot straight at its waypoint each cycle; returns the path."""
    p = np.array(p, float)[None]
    path = [p[0].copy()]
    for _ in range(cycles):
        w, rem = routes.waypoints(p)
        if check is not None:
            check(p, w, rem)
        d = w[0] - p[0]
        n = math.hypot(*d)
        if n < 1e-12:
            break
        p = p + d * min(1.0, step / n)
        path.append(p[0].copy())
        if math.hypot(*(p[0] - goal)) < 1e-9:
            break
    return np.array(path)


def reachable(world, need):
    def check(p, w, rem):
        c = world.segment_clearance(p, w)
        assert (c >= need * (1 - 1e-6)).all(), (p, w, c)
    return check


def length(path):
    return float(np.hypot(*np.diff(path, axis=0).T).sum())


# ------------------------------------------------------------------ open space

def test_open_space_is_straight_line():
    world = World((0, 0, 50, 50), (Circle((45, 45), 2.0),))
    rng = np.random.default_rng(0)
    starts, goals = rng.uniform(3, 35, (200, 2)), rng.uniform(3, 35, (200, 2))
    rm = route.Roadmap.build(world, R, 0.5)
    rt = route.Routes(rm, goals, starts)
    w, rem = rt.waypoints(starts)
    assert np.array_equal(w, goals) and np.array_equal(rem, np.zeros(200))
    # robots pushed anywhere in the open part still steer straight at the goal
    for _ in range(20):
        p = starts + rng.normal(0, 3, starts.shape)
        w, rem = rt.waypoints(np.clip(p, 2, 38))
        assert np.array_equal(w, goals) and not rem.any()


def test_no_obstacles_at_all():
    world = World((0, 0, 20, 20))
    rm = route.Roadmap.build(world, R, 0.5)
    rt = route.Routes(rm, [[15, 15]], [[2, 2]])
    w, rem = rt.waypoints(np.array([[2.0, 2.0]]))
    assert np.array_equal(w, [[15, 15]]) and rem[0] == 0


# ------------------------------------------------------------------ hand geometry

def around_disk(D, a):
    """Shortest path between two points at distance D from a disk's centre, on opposite
    sides (collinear with it), around the disk of radius a: two tangents and an arc."""
    return 2 * math.sqrt(D * D - a * a) + a * (math.pi - 2 * math.acos(a / D))


@pytest.mark.parametrize("margin", [0.0, 0.5])
def test_disk_detour_matches_hand_geometry(margin):
    r_obs, D = 4.0, 15.0
    world = World((-30, -30, 30, 30), (Circle((0, 0), r_obs),))
    rm = route.Roadmap.build(world, R, margin)
    s, g = np.array([[-D, 0.0]]), np.array([[D, 0.0]])
    rt = route.Routes(rm, g, s)
    w, rem = rt.waypoints(s)
    geo = math.hypot(*(w[0] - s[0])) + rem[0]
    a = r_obs + R * (1 + margin)
    # the route bends around the circumscribed polygon P (vertices at a / cos(pi / k)): P
    # contains the disk of radius a and lies inside the disk of radius a / cos(pi / k), and
    # around convex sets a larger set never gives a shorter way round: both bounds are exact
    k = math.ceil(2 * math.pi / route_geometry.MAX_ARC - 1e-9)
    assert around_disk(D, a) - 1e-9 <= geo <= around_disk(D, a / math.cos(math.pi / k)) + 1e-9
    assert geo > 2 * D + 1.0  # it does go round


# ------------------------------------------------------------------ brute force reference

def reference_length(obstacles, rho, s, g, quad=64):
    """Independent shortest path: shapely buffers of the obstacles by rho (arcs by chords
    whose vertices lie on the arc, so each buffered obstacle lies *inside* the true
    inflated one and the result is a lower bound), a brute-force visibility graph of all
    their vertices (every pair tested against every buffered obstacle), networkx Dijkstra."""
    polys = []
    for o in obstacles:
        if isinstance(o, Circle):
            base = Point(o.center).buffer(o.radius, quad_segs=quad)
        else:
            (x0, y0), (x1, y1) = o.min, o.max
            base = SPoly([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
        polys.append(base.buffer(rho, quad_segs=quad))
    union = shapely.union_all(polys)
    pts = [tuple(s), tuple(g)]
    for p in getattr(union, "geoms", [union]):
        pts += list(p.exterior.coords)[:-1]
    G = nx.Graph()
    shrunk = union.buffer(-1e-7)
    for i in range(len(pts)):
        for j in range(i + 1, len(pts)):
            if not LineString([pts[i], pts[j]]).intersects(shrunk):
                G.add_edge(i, j, weight=math.dist(pts[i], pts[j]))
    return nx.dijkstra_path_length(G, 0, 1)


def u_pocket():
    """A U open to the west: the robot inside at the bottom, the goal behind its back."""
    obs = (Rect((10, 0), (11, 12)),    # back wall (east)
           Rect((0, 11), (11, 12)),    # north arm
           Rect((0, 0), (11, 1)))      # south arm
    return World((-20, -15, 30, 25), obs), np.array([[8.0, 6.0]]), np.array([[16.0, 6.0]])


@pytest.mark.parametrize("margin", [0.1, 0.5])
def test_u_pocket_goes_round_and_matches_brute_force(margin):
    world, s, g = u_pocket()
    rm = route.Roadmap.build(world, R, margin)
    rt = route.Routes(rm, g, s)
    w, rem = rt.waypoints(s)
    geo = math.hypot(*(w[0] - s[0])) + rem[0]
    rho = R * (1 + margin)
    ref = reference_length(world.obstacles, rho, s[0], g[0])
    seq = rt.P[rt.beg[0]:rt.end[0]]
    # lower bound: ours bends round circumscribed polygons (outside the true inflated
    # obstacles), the reference round inscribed ones (inside), so ours >= ref; upper: each
    # 90-degree corner costs at most rho (4 tan(pi / 8) - pi / 2) = 0.086 rho more than its
    # arc, and ref is below the true length by < 1e-3 rho (64 chords a quarter circle)
    corners = len(seq) - 1
    per = rho * (4 * math.tan(math.pi / 8) - math.pi / 2)
    assert ref - 1e-6 <= geo <= ref + corners * per + 1e-2 * rho
    assert geo > 2 * math.dist(s[0], g[0])  # out of the pocket and round the outside
    assert w[0][0] < s[0][0]  # first it heads west, away from the goal


# ------------------------------------------------------------------ reachability

def test_waypoints_reachable_while_following_and_pushed():
    world, s, g = u_pocket()
    rm = route.Roadmap.build(world, R, 0.5)
    rt = route.Routes(rm, g, s)
    need = rt.need
    check = reachable(world, need)
    path = follow(rt, world, s[0], g[0], check=check)
    assert math.dist(path[-1], g[0]) < 1e-9
    seg = world.segment_clearance(path[:-1], path[1:])
    assert seg.min() >= need * (1 - 1e-6)
    # pushed: random kicks away from the route every cycle; waypoints stay reachable
    rng = np.random.default_rng(3)
    p = s.copy()
    for _ in range(400):
        w, rem = rt.waypoints(p)
        check(p, w, rem)
        d = w - p
        n = np.hypot(*d.T)[:, None]
        q = p + np.where(n > 0, d / np.maximum(n, 1e-12), 0) * np.minimum(n, 0.5)
        q = q + rng.normal(0, 0.6, q.shape)
        if world.segment_clearance(p, q)[0] >= need:  # only moves a robot could make
            p = q
    assert rt.stats["rechecks"] > 0


def _drive(rt, s, cycles=120, seed=0):
    """(position, waypoint, remaining) per cycle of ``rt``'s robots over ``cycles`` noisy
    steps toward their waypoints (a step that would touch the world is not taken)."""
    rng, p, rad, out = np.random.default_rng(seed), s.starts().copy(), s.radii()[0], []
    for _ in range(cycles):
        w, rem = rt.waypoints(p)
        out.append((p.copy(), w.copy(), rem.copy()))
        d = w - p
        n = np.hypot(*d.T)[:, None]
        q = p + d / np.maximum(n, 1e-12) * np.minimum(n, rad / 2) + rng.normal(0, rad / 4,
                                                                              p.shape)
        ok = s.world.segment_clearance(p, q) >= rt.need
        p[ok] = q[ok]
    return out


def test_many_robots_reachable_random_swap():
    s = from_dict(generate.random_swap(60, obstacles=30, seed=4))
    rad = float(s.radii()[0])
    rm = route.Roadmap.build(s.world, rad, 0.5)
    rt = route.Routes(rm, s.goals(), s.starts())
    p = s.starts()
    eu = np.hypot(*(s.goals() - p).T)
    w, rem = route.Routes(rm, s.goals(), s.starts()).waypoints(p)
    assert (np.hypot(*(w - p).T) + rem >= eu - 1e-9).all()  # geodesic >= straight line
    for p, w, _ in _drive(rt, s, 150):
        c = s.world.segment_clearance(p, w)
        assert (c >= rt.need * (1 - 1e-6)).all()


# ------------------------------------------------------------------ warehouse

def test_robot_behind_a_shelf_goes_round():
    s = from_dict(generate.warehouse(20, seed=0))
    rad = float(s.radii()[0])
    shelf = s.world.obstacles[5]
    (x0, y0), (x1, y1) = shelf.min, shelf.max
    start = np.array([[(x0 + x1) / 2, y0 - 1.5 * rad]])   # south pick slot
    goal = np.array([[(x0 + x1) / 2, y1 + 1.5 * rad]])    # north slot, straight behind
    rm = route.Roadmap.build(s.world, rad, 0.5)
    rt = route.Routes(rm, goal, start)
    w, rem = rt.waypoints(start)
    assert not np.array_equal(w, goal)
    assert w[0, 0] < x0 or w[0, 0] > x1  # beside the shelf, not through it
    geo = math.hypot(*(w[0] - start[0])) + rem[0]
    # by hand: down the shelf to a corner, across its depth, back: at least
    # 2 x (half length) + depth + 2 x 1.5 R (the slots' offsets)
    assert geo >= (x1 - x0) + (y1 - y0) + 3 * rad - 1e-9
    path = follow(rt, s.world, start[0], goal[0], step=rad / 2,
                  check=reachable(s.world, rt.need))
    assert math.dist(path[-1], goal[0]) < 1e-9
    # driven: never longer than the route (string pulling only cuts it), never shorter than
    # the way round at all
    assert (x1 - x0) + (y1 - y0) + 3 * rad - 1e-9 <= length(path) <= geo + 1e-9


def test_warehouse_geodesic_bounds():
    s = from_dict(generate.warehouse(80, seed=2))
    rad = float(s.radii()[0])
    rm = route.Roadmap.build(s.world, rad, 0.1)
    rt = route.Routes(rm, s.goals(), s.starts())
    st = s.starts()
    w, rem = rt.waypoints(st)
    geo = np.hypot(*(w - st).T) + rem
    eu = np.hypot(*(s.goals() - st).T)
    assert (geo >= eu - 1e-9).all()
    # a shelf-to-shelf trip in an 8 R grid never needs more than the Manhattan distance
    # plus going round one shelf's depth and length (loose, but fails for a broken graph)
    man = np.abs(s.goals() - st).sum(1)
    assert (geo <= man + 12 * rad * (1 + 0.1)).all()
    assert rt.stats["unreachable"] == 0


# ------------------------------------------------------------------ edge cases

def test_unreachable_goal_falls_back_to_straight_line():
    box = (Rect((10, 10), (20, 11)), Rect((10, 19), (20, 20)), Rect((10, 10), (11, 20)),
           Rect((19, 10), (20, 20)))
    world = World((0, 0, 30, 30), box)
    rm = route.Roadmap.build(world, R, 0.1)
    rt = route.Routes(rm, [[15, 15]], [[3, 3]])
    w, rem = rt.waypoints(np.array([[3.0, 3.0]]))
    assert np.array_equal(w, [[15, 15]]) and rem[0] == 0
    assert rt.stats["unreachable"] == 1


def test_teleported_robot_is_replanned():
    world, s, g = u_pocket()
    rm = route.Roadmap.build(world, R, 0.5)
    rt = route.Routes(rm, g, s)
    rt.waypoints(s)
    far = np.array([[-15.0, 20.0]])
    w, rem = rt.waypoints(far)
    assert world.segment_clearance(far, w)[0] >= rt.need
    assert rt.stats["replans"] + rt.stats["rechecks"] >= 1
    assert math.hypot(*(w[0] - far[0])) + rem[0] >= math.dist(far[0], g[0])


def test_unbounded_world():
    world = World((-np.inf, -np.inf, np.inf, np.inf), (Rect((-1, -5), (1, 5)),))
    rm = route.Roadmap.build(world, R, 0.5)
    s, g = np.array([[-6.0, 0.0]]), np.array([[6.0, 0.0]])
    rt = route.Routes(rm, g, s)
    path = follow(rt, world, s[0], g[0], check=reachable(world, rt.need))
    assert math.dist(path[-1], g[0]) < 1e-9 and length(path) > 12 + 1
    far = np.array([[100.0, 100.0]])  # outside the raster: must still be answered right
    w, rem = rt.waypoints(far)
    assert np.array_equal(w, g) or world.segment_clearance(far, w)[0] >= rt.need


# ------------------------------------------------------------------ parked robots

def _gap_world():
    """A wall at x in [-1, 1] with a gap |y| < 3 (6 R): a disk of 1.1 R passes it straight."""
    return World((-30, -30, 30, 30), (Rect((-1, -20), (1, -3)), Rect((-1, 3), (1, 20))))


@pytest.mark.parametrize("aware", [True, False])
def test_a_parked_robot_closing_a_gap_is_routed_round(aware):
    world = _gap_world()
    rm = route.Roadmap.build(world, R, 0.5)
    s, g = np.array([-15.0, 0.0]), np.array([15.0, 0.0])
    rt = route.Routes(rm, g[None], s[None])
    blocker, r_b = np.array([0.0, 0.0]), R
    # the gap is closed: beside the blocker a disk of need needs |y| >= need + r_b = 2.1,
    # beside the wall |y| <= 3 - need = 1.9 (hand geometry)
    rt.set_blockers(blocker[None], [r_b], [aware])
    seen = []
    path = follow(rt, world, s, g, check=lambda p, w, rem: seen.append((p[0], w[0])))
    assert np.allclose(path[-1], g)
    # the route was planned before the robot parked: it is checked again within PERIOD cycles
    gap = [Point(*blocker).distance(LineString([p, w]))
           for p, w in seen[route.PERIOD:] if not np.allclose(p, w)]
    if aware:
        # round a wall end (|y| >= 20 + rho): at least the two tangents to its corner
        assert length(path) >= 2 * math.hypot(15, 20 + rm.rho) - 1e-6
        assert min(gap) >= rt.need + r_b - 1e-9  # no waypoint through the closed gap
        assert rt.stats["blocked"] > 0
    else:  # the same layer blind to parked robots drives through it
        assert length(path) == pytest.approx(30.0)
        assert min(gap) < 1e-9


def test_a_robot_beside_a_parked_one_may_move_away():
    world = World((-30, -30, 30, 30))
    rm = route.Roadmap.build(world, R, 0.5)
    rt = route.Routes(rm, [[20.0, 0.0]], [[0.0, 0.0]])
    rt.set_blockers([[-2.05, 0.0]], [R], [True])   # closer than need + r_b already
    w, rem = rt.waypoints(np.array([[0.0, 0.0]]))
    assert np.array_equal(w, [[20.0, 0.0]]) and rem[0] == 0  # moving away is not blocked


@pytest.mark.parametrize("gap", [2.6, 2.05, 2.0])
def test_a_goal_beside_a_parked_robot_keeps_its_route(gap):
    """Goals need only be R_i + R_j apart: a parked neighbour 2.0-2.1 R from our goal must not
    close the goal's links (found in review: the robot went blind, straight into the wall)."""
    world = World((-30, -30, 30, 30), (Rect((-1, -15), (1, 15)),))
    rm = route.Roadmap.build(world, R, 0.5)
    s, g = np.array([-10.0, 0.0]), np.array([10.0, 0.0])
    rt = route.Routes(rm, g[None])  # planned at the first query, the blocker known
    rt.set_blockers([[10.0, gap]], [R], [True])
    path = follow(rt, world, s, g, check=reachable(world, rt.need))
    assert not rt.blind[0] and np.allclose(path[-1], g)
    assert length(path) >= 2 * math.hypot(10, 15 + rm.rho) - 1e-6  # round the wall's end


def test_shared_roadmaps_are_kept_per_equal_world_and_read_only():
    """``Roadmap.shared``: every planner reset built a roadmap; an equal world (here parsed
    twice from the same file) gets the one already built, which nothing can change."""
    from fahpnav.io.scenarios import load_scenario

    a, b = load_scenario("sim3-1").world, load_scenario("sim3-1").world
    assert a is not b and a == b
    rm = route.Roadmap.shared(a, 1.1, 0.5)
    assert route.Roadmap.shared(b, 1.1, 0.5) is rm
    assert route.Roadmap.shared(a, 1.1, 0.25) is not rm  # another margin, another roadmap
    fresh = route.Roadmap.build(b, 1.1, 0.5)
    assert np.array_equal(fresh.points, rm.points)
    assert (fresh.graph != rm.graph).nnz == 0
    for arr in (rm.points, rm.dirs, rm.graph.data, rm.raster.lb, rm.raster.ub):
        with pytest.raises(ValueError):
            arr[...] = 0


def test_a_planner_reset_uses_the_shared_roadmap_and_drives_the_same():
    """A second run in the same process takes the roadmap the first built (no rebuild),
    and drives exactly as the first, whose roadmap was built fresh."""
    from fahpnav.io.scenarios import load_scenario
    from fahpnav.planners.registry import planner_for
    from fahpnav.sim.engine import Simulation

    s = load_scenario("sim3-1")
    route.Roadmap.shared.cache_clear()
    first = Simulation(s, planner_for(s))
    a = first.run(0)
    misses = route.Roadmap.shared.cache_info().misses
    second = Simulation(s, planner_for(s))
    b = second.run(0)
    assert route.Roadmap.shared.cache_info().misses == misses  # nothing built again
    assert second.planner.routes.rm is first.planner.routes.rm
    assert np.array_equal(a.trajectories, b.trajectories)


def _advance_numpy(p, idx, cur, end, P, A, tube, rounds):
    """The numpy loop ``route_kernels.query`` replaced (``Routes.waypoints`` before it),
    the reference: rounds over all robots at once."""
    cur = cur.copy()
    seg_dist = route_geometry.seg_dist
    for _ in range(rounds):
        i = idx[cur[idx] + 1 < end[idx]]
        c = cur[i]
        ok = seg_dist(p[i], P[c], P[c + 1]) <= tube[c + 1]
        cur[i[ok]] += 1
        if not ok.any():
            break
    c = cur[idx]
    return cur, seg_dist(p[idx], A[c], P[c]) > tube[c]


@pytest.mark.parametrize("seed", range(6))
def test_compiled_query_matches_the_numpy_loop_bit_for_bit(seed):
    """Random routes (repeated vertices: zero-length edges; robots on their last entry;
    tubes of zero; a NaN position) and robots near them, some inactive, some blind: the
    compiled query moves every robot to the same entry, finds the same robots off their
    tube as numpy's rounds, and the same due their check and able to pull ahead as the
    numpy lines it replaced (``Routes.waypoints`` at 5ec3387); ``pending`` the same robots
    to plan."""
    from fahpnav.planners.route_kernels import pending, query

    rng = np.random.default_rng(seed)
    n, m = 40, 200
    P = np.cumsum(rng.normal(0, 1, (m, 2)), axis=0)  # routes: walks of short edges
    rep = rng.integers(1, m, 20)
    P[rep] = P[rep - 1]  # some zero-length edges
    A = P + rng.normal(0, 1, (m, 2))
    A[rng.random(m) < 0.2] = P[rng.random(m) < 0.2][:1]
    tube = rng.choice([0.0, 0.5, 2.0, 8.0], m, p=[0.1, 0.2, 0.2, 0.5])
    beg = np.sort(rng.choice(m, n, replace=False))
    end = np.minimum(beg + rng.integers(1, 16, n), m)
    cur = np.minimum(beg + rng.integers(0, 3, n), end - 1).astype(np.intp)
    p = P[np.minimum(cur + rng.integers(0, 3, n), end - 1)] + rng.normal(0, 1.5, (n, 2))
    p[rng.integers(n)] = np.nan
    active, blind = rng.random(n) < 0.8, rng.random(n) < 0.1
    cycle = int(rng.integers(1000))
    idx = np.flatnonzero(active)
    fresh = cur.copy()
    fresh[rng.random(n) < 0.1] = -1
    want_new = idx[(fresh[idx] < 0) | (blind[idx] & ((idx + cycle) % route.RETRY == 0))]
    np.testing.assert_array_equal(pending(active, fresh, blind, cycle, route.RETRY),
                                  want_new)
    idx = idx[~blind[idx]]
    want_cur, want_off = _advance_numpy(p, idx, cur, end, P, A, tube, route.ADVANCE)
    got_cur = cur.copy()
    got_idx, got_off, due, ahead = query(p, active, blind, got_cur, end, P, A, tube,
                                         route.ADVANCE, cycle, route.PERIOD)
    # exercised: robots that pass one vertex, several, and the most a cycle; on and off
    assert {1, 2, route.ADVANCE} <= set((got_cur - cur).tolist())
    assert want_off.any() and not want_off.all()
    np.testing.assert_array_equal(got_idx, idx)
    np.testing.assert_array_equal(got_cur, want_cur)
    np.testing.assert_array_equal(got_off, want_off)
    want_due = ((idx + cycle) % route.PERIOD == 0) & ~want_off
    assert want_due.any()  # some checks due
    np.testing.assert_array_equal(due, want_due)
    np.testing.assert_array_equal(ahead, want_due & (want_cur[idx] + 1 < end[idx]))


@pytest.mark.parametrize("seed", range(4))
def test_compiled_slack_matches_the_numpy_code_bit_for_bit(seed):
    """Segments on a warehouse's raster: long and short, of zero length, reaching past
    the raster's edge, near shelves (samples that cannot vouch, resampled) and in the
    open; tubes of zero to a few cells, the tube's segment near or far. The compiled
    margins are the numpy code's, -inf where it shows none."""
    s = from_dict(generate.warehouse(20, seed=seed))
    rm = route.Roadmap.build(s.world, float(s.radii().max()), 0.5)
    raster = rm.raster
    rng = np.random.default_rng(seed)
    m = 300
    lo, hi = np.array(s.world.bounds[:2]), np.array(s.world.bounds[2:])
    p = rng.uniform(lo - 2 * rm.radius, hi + 2 * rm.radius, (m, 2))
    w = p + rng.normal(0, 1, (m, 1)) * rng.normal(0, 4 * rm.radius, (m, 2))
    w[:10] = p[:10]  # zero length
    a = p + rng.normal(0, rm.radius, (m, 2))
    b = np.where(rng.random((m, 1)) < 0.5, w, w + rng.normal(0, 2 * rm.radius, (m, 2)))
    tube = rng.choice([0.0, 0.3, 1.0, 3.0], m) * raster.h
    need = float(rm.radius * 1.1)
    want = REF.numpy_slack(raster, p, w, need, a, b, tube)
    got = route._slack(raster, p, w, need, a, b, tube)
    assert np.isfinite(want).any() and np.isneginf(want).any()  # both outcomes exercised
    np.testing.assert_array_equal(got, want)


def test_the_certificate_far_off_the_raster_and_of_an_unknown_position():
    # a segment 1e300 off the map (numpy's cell index: beyond int64, read as the first
    # cell) gives numpy's margin; an unknown (NaN) position, whose sample count numpy could
    # not form (it raised), no certificate (-inf) rather than an error or +inf (review)
    s = from_dict(generate.warehouse(6, seed=0))
    rm = route.Roadmap.build(s.world, float(s.radii().max()), 0.5)
    far = np.array([[1e300, 1e300], [-1e300, 5.0], [5.0, 1e300]])
    w, sl = far + 1.0, np.full(3, 2.0)
    with np.errstate(invalid="ignore"):  # numpy's cast of 1e300 / h to an index
        want = REF.numpy_slack(rm.raster, far, w, 1.2, far, w, sl)
    np.testing.assert_array_equal(route._slack(rm.raster, far, w, 1.2, far, w, sl), want)
    p = np.array([[np.nan, 1.0], [10.0, 10.0]])
    got = route._slack(rm.raster, p, p + 1.0, 1.2, p, p + 1.0, np.full(2, 2.0))
    assert got[0] == -np.inf and not np.isnan(got[1])


def test_a_first_plan_kept_on_the_roadmap_is_the_plan_made_anew():
    """The second ``Routes`` of the same robots on a roadmap starts from the first plan it
    kept (``Roadmap.first``): the same state as a plan made on a new roadmap, the same
    waypoints cycle after cycle, and a run that moved its robots on (and replanned) leaves
    the kept plan as it was."""
    s = from_dict(generate.random_swap(60, obstacles=30, seed=4))
    rad = float(s.radii()[0])
    kept = route.Roadmap.build(s.world, rad, 0.5)
    first = route.Routes(kept, s.goals(), s.starts())
    assert len(kept.first) == 1
    ref = _drive(first, s)  # moves the first one's robots on: must not reach the kept plan
    assert first.stats["plans"] > len(first.goals) or first.stats["pulls"] > 0
    for _ in range(2):
        again = route.Routes(kept, s.goals(), s.starts())
        anew = route.Routes(route.Roadmap.build(s.world, rad, 0.5), s.goals(), s.starts())
        for k in route.FIRST_STATE:
            a, b = getattr(again, k), getattr(anew, k)
            if k == "glinks":
                assert all(np.array_equal(x, y) for p, q in zip(a, b, strict=True)
                           for x, y in zip(p, q, strict=True))
            elif isinstance(a, dict):
                assert a == b, k
            else:
                assert np.array_equal(a, b), k
        got = _drive(again, s)
        assert all(all(map(np.array_equal, a, b)) for a, b in zip(got, ref, strict=True))
    # the kept plan is what a later Routes starts from (marked, the mark comes back), and
    # its links to the goals cannot be written through any of them
    (key,) = kept.first
    kept.first[key]["stats"]["plans"] = -1
    assert route.Routes(kept, s.goals(), s.starts()).stats["plans"] == -1
    with pytest.raises(ValueError, match="read-only"):
        again.glinks[0][0][:] = 0
    # other robots, another plan; FIRST_PLANS kept, the oldest dropped
    for k in range(route.FIRST_PLANS + 3):
        route.Routes(kept, s.goals()[:1], s.starts()[k:k + 1])
    assert len(kept.first) == route.FIRST_PLANS and key not in kept.first
    assert route.Routes(kept, s.goals(), s.starts()).stats["plans"] >= len(s.goals())


def _blocked_by_definition(a, b, c, lim, now, goal):
    """``Blockers.blocked`` brute force: every blocker against every segment, closer than
    its limit (need + its radius), relaxed at the ends (numpy's ``seg_dist``)."""
    from fahpnav.planners.route_geometry import seg_dist

    ref = np.zeros(len(a), bool)
    for k in range(len(a)):
        d = seg_dist(c, np.repeat(a[k:k + 1], len(c), 0), np.repeat(b[k:k + 1], len(c), 0))
        lk = lim.copy()
        for end, relax in ((a[k], now[k]), (b[k], goal[k])):
            if relax:
                lk = np.minimum(lk, np.hypot(*(end - c).T) * (1 - 1e-6))
        ref[k] = (d < lk).any()
    return ref


@pytest.mark.parametrize("case", ["plain", "far", "mixed"])
def test_blocked_segments_are_those_a_blocker_comes_near_however_many_asked(case):
    """``Blockers.blocked`` by its definition, brute force, whether the segments are asked
    about together or in small batches: short and long segments, blockers on the segments,
    at their ends and just beyond the limit, segments beyond the blockers' grid; ``far``: a
    blocker 10^6 away, so the grid's cells are made coarser than the limit (``GRID_CELLS``);
    ``mixed``: radii from 0.2 to 12, so the grid's reach must be the largest limit."""
    from fahpnav.planners.route_blockers import Blockers

    rng = np.random.default_rng(3)
    n, far = 1500, case == "far"
    a = rng.uniform(-50, 450, (n, 2))
    b = a + rng.normal(0, 1, (n, 2)) * rng.choice([0.5, 5, 40, 150], n)[:, None]
    c = rng.uniform(0, 400, (300, 2))
    radii = rng.choice([0.2, 3.0, 12.0], 300) if case == "mixed" else rng.uniform(2, 4, 300)
    c[:20] = (a[:20] + b[:20]) / 2  # on a segment
    c[20:40] = b[20:40]  # at an end
    out = b[40:60] - a[40:60]  # beyond an end, just past the limit
    c[40:60] = b[40:60] + out / np.hypot(*out.T)[:, None] * (1.5 + radii[40:60, None] + 1e-9)
    side = b[60:80] - a[60:80]  # beside a segment's middle, just within and just past it
    normal = np.c_[-side[:, 1], side[:, 0]] / np.hypot(*side.T)[:, None]
    c[60:80] = (a[60:80] + b[60:80]) / 2 + normal * (1.5 + radii[60:80, None]
                                                     + np.tile([-1e-9, 1e-9], 10)[:, None])
    # beside a relaxed end, within the limit, the segment leaving nearly tangentially: it
    # comes closer than the end by a relative 5e-9, which the relaxed limit (the end's own
    # distance times 1 - 1e-6) allows
    g = radii[100:180, None] * np.array([[0.0, 1.0]])
    tang = np.array([[10.0, 1e-3]])
    c[100:140], b[100:140] = a[100:140] + g[:40], a[100:140] + tang
    c[140:180], a[140:180] = b[140:180] + g[40:], b[140:180] + tang
    if far:
        c[80] = (1e6, -1e6)
    bl = Blockers(1.5, n, {})
    bl.set(c, radii, np.ones(n, bool))
    now, goal = rng.random(n) < 0.3, rng.random(n) < 0.3
    now[100:140] = goal[140:180] = True
    ref = _blocked_by_definition(a, b, c, 1.5 + radii, now, goal)
    assert 0.05 < ref.mean() < 0.95  # not vacuous
    together = bl.blocked(a, b, np.arange(n), now=now, goal=goal)
    apart = np.concatenate([bl.blocked(a[s:s + 100], b[s:s + 100], np.arange(s, min(s + 100, n)),
                                       now=now[s:s + 100], goal=goal[s:s + 100])
                            for s in range(0, n, 100)])
    assert np.array_equal(together, ref) and np.array_equal(apart, ref)
    # one robot's segments (a search's edges), aware or not; half of them not aware
    one = bl.blocked(a, b, 7, now=now, goal=goal)
    bl.aware[7] = False
    assert np.array_equal(one, ref) and not bl.blocked(a, b, 7, now=now, goal=goal).any()
    bl.aware[::2] = False
    half = bl.blocked(a, b, np.arange(n), now=now, goal=goal)
    assert np.array_equal(half, ref & bl.aware)
    lim, lo, h, nx, ny = bl.grid[:5]
    assert (h > 1e3) == far and nx * ny <= 3 * (4 * len(c) + 4096) + 1
    assert bl.stats["blocked"] == 3 * ref.sum() + (ref & bl.aware).sum()
    with pytest.raises(ValueError, match="finite"):
        bl.blocked(np.full((n, 2), np.nan), b, np.arange(n))


def test_blocked_segments_far_off_long_or_with_bad_radii():
    """Segments far beyond the blockers' grid (a box edge 10^19 away) and segments 10^7
    limits long (whose distances round by more than a relative 1e-9 of the limit) are
    still tested against every blocker that counts (the review's counter-examples of the
    first grid); radii and need must be finite (an infinite radius emptied the scan)."""
    from fahpnav.planners.route_blockers import Blockers

    cases = [  # (need, radius, blocker, a, b)
        (1.5, 2.0, (0.0, 0.0), (0.0, 1.0), (4e19, 1.0)),
        (1e-13, 0.0, (0.0, 0.0), (-1e7, 1e-14), (1e7, 1e-14)),
        (1.5, 2.4140537532301907, (28763113.19993427, 0.0), (-35496584.997401126, 0.0),
         (28763109.28588051, 0.0)),
    ]
    for need, r, c, a, b in cases:
        bl = Blockers(need, 1, {})
        bl.set(np.array([c]), np.array([r]), np.ones(1, bool))
        a2, b2 = np.array([a]), np.array([b])
        ref = _blocked_by_definition(a2, b2, np.array([c]), np.array([need + r]),
                                     [False], [False])
        assert ref[0]  # each of them is blocked by the definition
        assert np.array_equal(bl.blocked(a2, b2, 0, now=False), ref)
    bl = Blockers(1.5, 1, {})
    with pytest.raises(ValueError, match="finite"):
        bl.set(np.zeros((1, 2)), np.array([np.inf]), np.ones(1, bool))
    with pytest.raises(ValueError, match="finite"):
        bl.set(np.array([[np.nan, 0.0]]), np.ones(1), np.ones(1, bool))
    assert bl.tree is None and not len(bl.centers)  # nothing of a refused set is kept
    with pytest.raises(ValueError, match="finite"):
        Blockers(np.nan, 1, {})
