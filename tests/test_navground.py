"""The navground baselines (hrvo, hl, social-force, navground-orca): the planner interface,
arrivals, walls, parked robots, parameters read back, the float32 pitfalls."""

import importlib.util
import sys

import numpy as np
import pytest
from planner_contract import check_planner

import fahpnav.planners.navground.planners as ngp
from fahpnav.experiments.run import run_scenario
from fahpnav.io.scenarios import load_scenario
from fahpnav.planners import PLANNERS, make_planner
from fahpnav.planners.navground import configs
from fahpnav.planners.navground.geometry import disc_chain
from fahpnav.sim import State
from fahpnav.sim.scenario import from_dict

needs_navground = pytest.mark.skipif(importlib.util.find_spec("navground") is None,
                                     reason="navground not installed (pip install "
                                            "'fahpnav[navground]')")
NAMES = ["hrvo", "hl", "social-force", "navground-orca"]


def test_registered():
    assert set(NAMES) <= set(PLANNERS)


# --------------------------------------------------------------------------- interface


@needs_navground
@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("scenario", ["sim2-4", "sim1-dist", "sim3-3"])
def test_planner_contract(name, scenario):
    check_planner(lambda: make_planner(name), load_scenario(scenario))


def test_missing_navground_is_one_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "navground.core", None)  # import -> ImportError
    for name in NAMES:
        with pytest.raises(ValueError, match=rf"the {name} planner needs navground: pip "
                                             r"install 'fahpnav\[navground\]'"):
            make_planner(name).reset(load_scenario("sim2-2"))


@pytest.mark.parametrize("cls, kw", [
    ("HrvoConfig", {"horizon": 0}), ("HrvoConfig", {"max_neighbors": 0}),
    ("HrvoConfig", {"wall_disc_spacing": 2.0, "wall_disc_radius": 1.0}),
    ("HlConfig", {"eta": 0}), ("HlConfig", {"perturb": -0.1}),
    ("SocialForceConfig", {"v_r": 0}), ("NavgroundOrcaConfig", {"time_horizon": -1}),
    ("NavgroundOrcaConfig", {"safety_margin": "big"}),
])
def test_bad_parameters_rejected(cls, kw):
    with pytest.raises(ValueError, match=f"planner.{next(iter(kw))}"):
        getattr(configs, cls).from_params(kw)


@needs_navground
def test_config_is_frozen_and_echoed():
    p = make_planner("hrvo", {"max_neighbors": 7})
    with pytest.raises(AttributeError):
        p.config.max_neighbors = 3
    res = run_scenario(load_scenario("sim2-2"), noise=0.0, planner=p)
    assert res.planner_config["max_neighbors"] == 7  # result.json echoes it
    assert p.stats["navground_properties"]["max_neighbors"] == 7


# --------------------------------------------------------------------------- parameters


@needs_navground
@pytest.mark.parametrize("name", NAMES)
def test_parameters_read_back(name):
    s = load_scenario("sim2-4")
    p = make_planner(name)
    p.reset(s)
    L = s.radii().max()
    props = p.properties()
    assert props  # every planner sets some of navground's registered properties
    for b, r in zip(p.behaviors, s.robots, strict=True):
        assert b.type == p.behavior
        for k, v in props.items():
            assert b.get(k) == pytest.approx(v, rel=1e-6), k
        assert b.radius == pytest.approx(r.radius / L)
        assert b.horizon == pytest.approx(p.config.horizon)
        assert b.safety_margin == pytest.approx((p.config.d_min - 2 * L) / L, rel=1e-5)
        assert b.max_speed == pytest.approx(r.max_speed / L)
        assert b.optimal_speed == pytest.approx(r.max_speed / L)


@needs_navground
def test_set_rejects_unknown_names_and_values_that_do_not_take():
    import navground.core as core

    b = core.Behavior.make_type("HRVO")
    b.max_neighbours = 3  # the pitfall: navground (pybind) accepts a misspelt attribute
    assert b.max_number_of_neighbors != 3
    with pytest.raises(ValueError, match="no parameter 'max_neighbours'"):
        ngp._set(b, "max_neighbours", 3)
    ngp._set(b, "max_neighbors", 3)
    assert b.max_number_of_neighbors == 3
    sf = core.Behavior.make_type("SocialForce")
    with pytest.raises(ValueError, match="reads back"):
        ngp._set(sf, "tau", -1.0)  # SocialForce clamps tau to >= 0


# --------------------------------------------------------------------------- behaviour


@needs_navground
@pytest.mark.parametrize("name", NAMES)
def test_arrives_on_sim2_2_exact(name):
    res = run_scenario(load_scenario("sim2-2"), seed=0, noise=0.0, planner=make_planner(name))
    assert res.arrived.all() and res.success
    assert res.extras["nan_commands"] == 0


@needs_navground
def test_hrvo_arrives_on_sim2_8():
    res = run_scenario(load_scenario("sim2-8"), seed=0, noise=0.0, planner=make_planner("hrvo"))
    sm = res.summary()
    assert res.success and sm["makespan_ratio"] < 1.5  # measured 1.24 (baselines.md)


def _two(robots, bounds=(0, 0, 400, 200), obstacles=()):
    return from_dict({"world": {"bounds": list(bounds), "obstacles": list(obstacles)},
                      "robot": {"radius": 10}, "robots": robots})


@needs_navground
@pytest.mark.parametrize("name", NAMES)
def test_parked_robots_stay_and_are_avoided(name):
    s = _two([{"start": [30, 100], "goal": [370, 100]},
              {"start": [200, 101], "goal": [200, 101]}])  # parked from t = 0, in the way
    res = run_scenario(s, seed=0, noise=0.0, planner=make_planner(name))
    assert res.arrived.all() and res.success
    assert np.allclose(res.trajectories[:, 1], [200, 101])


@needs_navground
@pytest.mark.parametrize("name", ["hrvo", pytest.param("hl", marks=pytest.mark.xfail(
    strict=False, reason="HL's segments: a robot inside the margin band freezes and may graze "
    "it, depending on the perturbation's draws (docs/baselines.md)")), "navground-orca"])
def test_bounds_are_walls(name):
    # Robot 0 drives 1 px above the bottom wall; robot 1 comes head-on just above it, so
    # a dodge that ignored the wall would push robot 0 through it (test_orca's case).
    s = _two([{"start": [20, 11], "goal": [280, 11]}, {"start": [280, 22], "goal": [20, 22]}],
             bounds=(0, 0, 300, 200))
    res = run_scenario(s, seed=0, noise=0.0, planner=make_planner(name))
    assert not res.obstacle_collisions and res.min_clearance.min() >= 0
    assert not res.collisions


@needs_navground
def test_hrvo_without_wall_discs_goes_through_the_wall(monkeypatch):
    s = _two([{"start": [20, 11], "goal": [280, 11]}, {"start": [280, 22], "goal": [20, 22]}],
             bounds=(0, 0, 300, 200))
    monkeypatch.setattr(ngp.HrvoPlanner, "walls_as_discs", False)  # lines: HRVO ignores
    res = run_scenario(s, seed=0, noise=0.0, planner=make_planner("hrvo"))
    assert res.obstacle_collisions  # so the check above can fail


_RECT = {"rect": {"min": [180, 60], "max": [220, 280]}}
_CIRCLE = {"circle": {"center": [200, 170], "radius": 60}}
_HL_RECT = pytest.mark.xfail(strict=True, reason="HL's segments: a robot entering the margin "
                             "band freezes, grazing the rect (baselines.md); the route layer "
                             "steers it clear")


@needs_navground
@pytest.mark.parametrize("name, obstacle, route", [
    *[(n, o, "geodesic") for n in NAMES for o in (_RECT, _CIRCLE)],
    *[(n, o, "straight") for n in NAMES for o in (_RECT, _CIRCLE) if (n, o) != ("hl", _RECT)],
    pytest.param("hl", _RECT, "straight", marks=_HL_RECT)])
def test_obstacle_between_start_and_goal(name, obstacle, route):
    s = from_dict({"world": {"bounds": [0, 0, 400, 400], "obstacles": [obstacle]},
                   "robot": {"radius": 10}, "robots": [{"start": [50, 100],
                                                        "goal": [350, 320]}]})
    res = run_scenario(s, seed=0, noise=0.0, planner=make_planner(name, {"route": route}))
    assert res.arrived[0] and not res.obstacle_collisions
    assert res.path_length[0] > res.straight_line[0] + 1  # it went round


def test_disc_chain_covers_every_edge_point():
    edges = np.array([[[0.0, 0.0], [10.0, 0.0]], [[10.0, 0.0], [10.0, 7.3]]])
    for radius, spacing in ((1.0, 1.0), (2.0, 2.0), (1.0, 1.9)):
        c, r = disc_chain(edges, +1.0, radius, spacing)
        for a, b in edges:
            pts = a + np.linspace(0, 1, 501)[:, None] * (b - a)
            d = np.linalg.norm(pts[:, None] - c[None], axis=2) - r[None]
            assert (d.min(axis=1) <= 1e-9).all()  # inside the union: no gap to slip through
        # and the bulge across the edge is radius - shift
        shift = np.sqrt(radius ** 2 - (spacing / 2) ** 2)
        first = c[: int(np.ceil(10.0 / spacing)) + 1]  # the first edge's centres
        assert np.allclose(first[:, 1], shift) and np.allclose(first[[0, -1], 0], [0, 10])


# --------------------------------------------------------------------------- float32


@needs_navground
@pytest.mark.parametrize("name", NAMES)
def test_goal_one_float32_ulp_away_gives_a_finite_command(name):
    s = load_scenario("sim2-2").with_(goal_tolerance=0.0)
    goals = s.goals()
    est = goals.copy()
    est[0, 0] = np.nextafter(np.float32(goals[0, 0]), np.float32(0))  # one float32 ulp
    est[1] = (380.0, 300.0)  # out of the way
    gap = abs(est[0, 0] - goals[0, 0])
    assert 0 < gap < 1e-4
    p = make_planner(name)
    p.reset(s)
    state = State(0.0, 0, est, np.zeros(2), np.ones(2, bool), est.copy(), 0.0)
    disp = p.plan(state, np.random.default_rng(0))
    assert np.isfinite(disp).all()
    assert np.linalg.norm(disp[0]) <= s.steps()[0]
    if name != "social-force":  # a force model drifts with the (far) wall's force
        assert np.linalg.norm(disp[0]) <= gap * 1.02 + 1e-12  # at most the way to the goal
    assert p.stats["nan_commands"] == 0


@needs_navground
@pytest.mark.parametrize("name", NAMES)
def test_on_the_goal_stops_without_asking_navground(name):
    s = load_scenario("sim2-2")
    est = s.goals().copy()
    p = make_planner(name)
    p.reset(s)
    state = State(0.0, 0, est, np.zeros(2), np.ones(2, bool), est.copy(), 0.0)
    assert (p.plan(state, np.random.default_rng(0)) == 0).all()
    assert p.stats["nan_commands"] == 0


@needs_navground
def test_hl_first_command_follows_the_target():
    # navground 0.7's HL reads its effective horizon before setting it: a fresh behaviour's
    # first command (target (1, -0.5), orientation 0, a wall 5 below) went along the
    # orientation, (1.118, 0), later ones along the target. HlPlanner warms up in reset.
    import navground.core as core

    p = make_planner("hl")
    p.reset(load_scenario("sim2-2"))
    b = p.behaviors[0]
    b.radius, b.horizon, b.position, b.orientation = 1.0, 10.0, (0.0, 0.0), 0.0
    b.environment_state.line_obstacles = [core.LineSegment((-30.0, -5.0), (30.0, -5.0))]
    b.target = core.Target.Velocity((1.0, -0.5))
    cmds = [np.asarray(b.compute_cmd(0.25, core.Frame.absolute).velocity) for _ in range(2)]
    assert cmds[0] == pytest.approx(cmds[1], abs=1e-6)
    assert cmds[0] == pytest.approx([1.0, -0.5], abs=1e-3)


@needs_navground
def test_navground_gives_nan_for_a_zero_target_velocity():
    # the pitfall the planners guard against (MIN_PREF_SPEED); if navground fixes it, the
    # guard is harmless
    import navground.core as core

    b = core.Behavior.make_type("HRVO")
    b.kinematics = core.kinematics.OmnidirectionalKinematics(2.0, 1.0)
    b.radius = 1.0
    b.target = core.Target.Velocity((0.0, 0.0))
    v = np.asarray(b.compute_cmd(0.25, core.Frame.absolute).velocity)
    assert not np.isfinite(v).all() or (v == 0).all()


# --------------------------------------------------------------------------- runs


@needs_navground
@pytest.mark.parametrize("name", NAMES)
def test_same_seed_same_run_and_perturbation_uses_the_rng(name):
    s = load_scenario("sim2-4")
    a = run_scenario(s, seed=3, planner=make_planner(name))
    b = run_scenario(s, seed=3, planner=make_planner(name))
    assert np.array_equal(a.trajectories, b.trajectories)
    exact = [run_scenario(s, seed=k, noise=0.0, planner=make_planner(name)).trajectories
             for k in (0, 1)]
    assert not np.array_equal(*exact)


@needs_navground
def test_registered_and_runs_from_the_cli(cli):
    code, out, err = cli("run", "sim2-8", "--planner", "hrvo", "--noise", "0")
    assert code == 0, err
    assert "planner hrvo" in out and "arrived 8/8" in out


def test_dense_distances_are_the_per_pair_formulas_bit_for_bit():
    """``_dense_distances`` (broadcast) gives ``_segment_dist`` and ``_disc_dist`` (each pair
    gathered, the tree path's) bit for bit: zero-length and tiny segments, points on a
    segment's end and a disc's centre, across scales."""
    from fahpnav.planners.navground.geometry import Geometry

    rng = np.random.default_rng(11)
    for scale in (1e-6, 1.0, 500.0, 1e7):
        seg = rng.uniform(0, scale, (30, 2, 2))
        seg[:3, 1] = seg[:3, 0]  # zero length
        seg[3, 1] = seg[3, 0] + 1e-160
        centers, radii = rng.uniform(0, scale, (40, 2)), rng.uniform(0, scale / 50, 40)
        g = Geometry(seg, centers, radii, 10.0)
        p = rng.uniform(0, scale, (25, 2))
        p[0], p[1] = seg[5, 1], centers[2]
        ds, dd = g._dense_distances(p)
        i, j = np.repeat(np.arange(25), 30), np.tile(np.arange(30), 25)
        ref_s = g._segment_dist(p[i], j).reshape(25, 30)
        i, j = np.repeat(np.arange(25), 40), np.tile(np.arange(40), 25)
        ref_d = g._disc_dist(p[i], j).reshape(25, 40)
        assert ds.view(np.int64).tolist() == ref_s.view(np.int64).tolist()
        assert dd.view(np.int64).tolist() == ref_d.view(np.int64).tolist()


def test_near_all_k_d_tree_finds_the_same_objects_as_every_pair():
    """Above DENSE_PAIRS the k-d tree path gives every point the same segment and disc
    indices, ascending, as measuring every pair (objects exactly at the reach included: a
    disc's rim, a segment's end)."""
    from fahpnav.planners.navground.geometry import DENSE_PAIRS, Geometry

    rng = np.random.default_rng(5)
    seg = rng.uniform(0, 500, (200, 2, 2))
    seg[:, 1] = seg[:, 0] + rng.normal(0, 20, (200, 2))
    seg[:3, 1] = seg[:3, 0]  # zero length
    centers, radii = rng.uniform(0, 500, (3000, 2)), rng.uniform(1, 8, 3000)
    g = Geometry(seg, centers, radii, 10.0)
    p = rng.uniform(0, 500, (400, 2))
    reach = rng.uniform(5, 40, 400)
    p[0] = centers[0] + [radii[0] + reach[0], 0.0]  # disc 0's rim exactly at the reach
    p[1] = seg[10, 1] + [0.0, reach[1]]              # segment 10's end at the reach
    assert len(p) * (len(seg) + len(radii)) > DENSE_PAIRS
    dense, tree = g._near_dense(p, reach), g.near_all(p, reach)
    for a, b in zip(dense, tree, strict=True):
        assert len(a) == len(b) == len(p)
        assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert sum(map(len, tree[1])) > 100 and sum(map(len, tree[0])) > 10  # not vacuous
    assert 0 in tree[1][0]
    # one scalar reach, and no objects of a kind
    empty = Geometry(np.zeros((0, 2, 2)), centers, radii, 10.0)
    segs, discs = empty.near_all(p, 12.0)
    assert all(len(s) == 0 for s in segs)
    assert all(np.array_equal(x, y) for x, y in zip(discs, g._near_dense(p, np.full(400, 12.0))[1],
                                                    strict=True))


def test_neighbours_by_every_pair_are_the_k_d_trees():
    """``_within`` (every pair, up to DENSE_NEIGHBORS) finds each robot the same robots, in
    the same order, as the k-d tree it replaced for small scenes: random crowds at several
    scales, and robots exactly at the range (3-4-5 triangles: squared distances exact)."""
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(3)
    lattice = np.array([[0.0, 0.0], [3.0, 4.0], [-3.0, -4.0], [5.0, 0.0], [0.0, -5.0],
                        [5.0, 1e-12], [4.0, 3.0 + 1e-15], [10.0, 0.0]])
    cases = [(lattice, 5.0), (lattice * 1e3, 5e3)]
    cases += [(rng.uniform(0, s, (n, 2)), s / 4) for s in (1.0, 700.0, 1e6) for n in (1, 7, 12)]
    found_edge = False
    for k, (est, r) in enumerate(cases):
        idx = np.arange(len(est)) if k < 2 else np.flatnonzero(rng.random(len(est)) < 0.7)
        idx = idx if len(idx) else np.arange(1)
        assert len(idx) * len(est) <= ngp.DENSE_NEIGHBORS
        got = ngp._within(est, idx, r)
        ref = cKDTree(est).query_ball_point(est[idx], r)
        assert got == [sorted(x) for x in ref]
        found_edge |= r == 5.0 and 1 in got[0]
    assert found_edge  # a robot exactly at the range is a neighbour, as the tree has it
    big = rng.uniform(0, 100, (40, 2))  # beyond DENSE_NEIGHBORS: the tree itself
    assert [sorted(x) for x in ngp._within(big, np.arange(40), 20.0)] == \
        [sorted(x) for x in cKDTree(big).query_ball_point(big, 20.0)]
