"""Scenario generators (`fahpnav.sim.generate`, `fahpnav generate`): valid scenes of any size,
seeded, with the documented geometry; checked with brute-force distances and the world's
own clearance, not with the generators' cKDTree code."""

import math

import numpy as np
import pytest
import yaml
from scipy.spatial.distance import pdist

from fahpnav.io.scenarios import load_scenario, scenario_yaml
from fahpnav.planners import make_planner, planner_for
from fahpnav.sim import generate as g
from fahpnav.sim import simulate
from fahpnav.sim.scenario import from_dict
from fahpnav.sim.world import Circle


def scene(kind, n, seed=0):
    if kind == "circle":
        return g.circle(n)
    if kind == "random-swap":
        return g.random_swap(n, obstacles=max(1, n // 5), seed=seed)
    return g.warehouse(n, seed=seed)


def rounded(radius):
    return 1e-4 * radius  # coordinates are rounded to 1e-4 R or finer


@pytest.mark.parametrize("kind", list(g.KINDS))
@pytest.mark.parametrize("n, seed", [(1, 0), (2, 3), (7, 1), (60, 2), (400, 5)])
def test_generated_scenes_are_valid(kind, n, seed):
    d = scene(kind, n, seed)
    s = from_dict(yaml.safe_load(scenario_yaml(d)))  # the file form loads
    assert s.n == n
    R = s.robots[0].radius
    starts, goals = s.starts(), s.goals()
    if n > 1:
        sep = (g.D_MIN + g.SEPARATION_MARGIN) * R - 2 * rounded(R)
        assert pdist(starts).min() >= sep and pdist(goals).min() >= sep
        # the planner's default clearance, which the rule is built on
        assert planner_for(s).base.resolve(s).d_min == pytest.approx(g.D_MIN * R)
    for p in (starts, goals):
        assert s.world.inside_bounds(p, margin=g.OBSTACLE_CLEARANCE * R - rounded(R)).all()
        assert (s.world.clearance(p) >= g.OBSTACLE_CLEARANCE * R - 2 * rounded(R)).all()
    trip = np.linalg.norm(goals - starts, axis=1)
    assert (trip > 0).all()
    if kind == "random-swap":
        side = s.world.bounds[2]
        assert (trip >= side * g.MIN_TRIP - rounded(R)).all()
        assert side >= math.sqrt(n * g.AREA_PER_ROBOT) * R


def test_random_obstacles_leave_passages():
    s = from_dict(g.random_swap(300, obstacles=150, seed=9))
    R, side = s.robots[0].radius, s.world.bounds[2]
    small, big = g.OBSTACLE_SIZE[0] * R - 1e-3, g.OBSTACLE_SIZE[1] * R + 1e-3
    c, b = [], []
    for o in s.world.obstacles:  # centre and bounding radius, from the file's shapes
        if isinstance(o, Circle):
            c.append(o.center), b.append(o.radius)
            assert small <= o.radius <= big
        else:
            lo, hi = np.array(o.min), np.array(o.max)
            c.append((lo + hi) / 2), b.append(np.linalg.norm(hi - lo) / 2)
            assert small <= min(hi - lo) / 2 and max(hi - lo) / 2 <= big
    c, b = np.array(c), np.array(b)
    gap = pdist(c) - pdist(b[:, None], lambda u, v: u[0] + v[0])
    assert gap.min() >= g.PASSAGE * R - 1e-2
    wall = np.minimum(c, side - c).min(axis=1) - b
    assert wall.min() >= g.PASSAGE * R - 1e-2
    assert {type(o).__name__ for o in s.world.obstacles} == {"Circle", "Rect"}


def test_warehouse_tasks_go_shelf_to_shelf():
    s = from_dict(g.warehouse(300, seed=4))
    R = s.robots[0].radius
    lo = np.array([o.min for o in s.world.obstacles])
    hi = np.array([o.max for o in s.world.obstacles])
    assert np.allclose(hi - lo, [g.SHELF_LENGTH * R, g.SHELF_DEPTH * R])

    def shelf(p):  # the shelf whose long face the point waits at, 1.5 R away
        dx = np.maximum(np.maximum(lo[:, 0] - p[0], p[0] - hi[:, 0]), 0)
        dy = np.minimum(np.abs(p[1] - lo[:, 1]), np.abs(p[1] - hi[:, 1]))
        near = np.flatnonzero((dx == 0) & np.isclose(dy, g.SLOT_OFFSET * R, atol=1e-3))
        assert len(near) == 1
        return near[0]

    a = [shelf(p) for p in s.starts()]
    b = [shelf(p) for p in s.goals()]
    assert all(x != y for x, y in zip(a, b, strict=True))
    # no slot holds two tasks' ends: starts and goals are disjoint too
    both = np.vstack([s.starts(), s.goals()])
    assert pdist(both).min() >= g.SLOT_PITCH * R - 1e-3
    # aisles: between shelf rows and columns, and along the walls
    xs, ys = np.unique(lo[:, 0].round(6)), np.unique(lo[:, 1].round(6))
    assert np.allclose(np.diff(xs), (g.SHELF_LENGTH + g.AISLE) * R)
    assert np.allclose(np.diff(ys), (g.SHELF_DEPTH + g.AISLE) * R)
    assert xs[0] == pytest.approx(g.AISLE * R) and ys[0] == pytest.approx(g.AISLE * R)
    assert s.world.bounds[2] == pytest.approx(hi[:, 0].max() + g.AISLE * R)
    # half the slots at most are used: 4 slots a shelf, 2 N ends
    assert 2 * 300 <= g.SLOT_USE * 4 * len(lo)


@pytest.mark.parametrize("n, rho", [(8, 310.0), (12, 310.0), (100, 100 * 6 * 20 / (2 * math.pi))])
def test_circle_is_antipodal_with_documented_spacing(n, rho):
    s = from_dict(g.circle(n, radius=20.0))
    c = np.array(s.world.bounds[2:]) / 2
    st, go = s.starts(), s.goals()
    assert np.allclose(st + go, 2 * c, atol=1e-9)  # goal = start reflected in the centre
    assert np.allclose(np.linalg.norm(st - c, axis=1), rho, atol=1e-3)
    ang = np.unwrap(np.arctan2(st[:, 1] - c[1], st[:, 0] - c[0]))
    assert np.allclose(np.diff(ang), 2 * np.pi / n, atol=1e-5)  # evenly spaced
    assert st[0] == pytest.approx([c[0], c[1] + rho], abs=1e-3)  # the first at the top
    assert 2 * np.pi * rho / n >= 3 * 2 * 20.0 - 1e-9  # arc >= 3 robot diameters
    assert s.world.bounds[2] >= 2 * (rho + g.RING_WALL * 20.0)


def test_same_seed_same_scene_other_seed_other_scene():
    for kind in ("random-swap", "warehouse"):
        a, b, c = (scenario_yaml(scene(kind, 50, seed)) for seed in (7, 7, 8))
        assert a == b and a != c


def test_scales_to_thousands():
    for d in (g.random_swap(5000, obstacles=1000, seed=1), g.warehouse(5000, seed=1)):
        st = np.array([r["start"] for r in d["robots"]])
        gl = np.array([r["goal"] for r in d["robots"]])
        for p in (st, gl):
            from scipy.spatial import cKDTree

            nearest = cKDTree(p).query(p, k=2)[0][:, 1]
            assert nearest.min() >= (g.D_MIN + g.SEPARATION_MARGIN) * d["robot"]["radius"] \
                - 1e-3


def test_cli_round_trip_byte_identical(cli, tmp_path):
    f1, f2, f3 = tmp_path / "a.yaml", tmp_path / "b.yaml", tmp_path / "c.yaml"
    args = ["generate", "random-swap", "--robots", "30", "--obstacles", "6"]
    assert cli(*args, "--seed", "2", "--out", str(f1))[0] == 0
    assert cli(*args, "--seed", "2", "--out", str(f2))[0] == 0
    assert cli(*args, "--seed", "3", "--out", str(f3))[0] == 0
    assert f1.read_bytes() == f2.read_bytes() != f3.read_bytes()
    code, out, err = cli("validate", str(f1))
    assert code == 0 and "30 robot(s), 6 obstacle(s)" in out, err
    # the header comment names the command that writes the file again
    assert f1.read_text().startswith("# fahpnav generate random-swap --robots 30 --seed 2 "
                                     "--obstacles 6")
    code, out, _ = cli("generate", "warehouse", "--robots", "5")
    assert code == 0 and len(yaml.safe_load(out)["robots"]) == 5  # standard output
    for kind, n in (("doorway", 6), ("corridor", 4), ("pocket", 1)):  # the narrow places
        code, out, err = cli("generate", kind, *(["--robots", str(n)] if n > 1 else []))
        assert code == 0 and len(yaml.safe_load(out)["robots"]) == n, err
    assert load_scenario(f1).n == 30


@pytest.mark.parametrize("args, needle", [
    (["circle", "--robots", "0"], "--robots: expected an integer >= 1, got '0'"),
    (["warehouse", "--robots", "many"], "--robots: expected an integer >= 1, got 'many'"),
    (["circle", "--robots", "4", "--radius", "-2"], "--radius: expected a finite number > 0"),
    (["circle", "--robots", "4", "--radius", "inf"], "--radius: expected a finite number > 0"),
    (["random-swap", "--robots", "4", "--obstacles", "-1"],
     "--obstacles: expected a non-negative integer, got '-1'"),
    (["warehouse", "--robots", "4", "--seed", "-1"],
     "--seed: expected a non-negative integer, got '-1'"),
    (["maze", "--robots", "4"], "invalid choice: 'maze'"),
    (["corridor", "--robots", "20"], "--robots must be at most 14"),
    # 10^8 robots ran for minutes with no word (a new user's trial)
    (["circle", "--robots", "100000000"], "--robots must be at most 50,000"),
    (["random-swap", "--robots", "4", "--obstacles", "60000"],
     "--obstacles must be at most 50,000"),
    (["pocket", "--robots", "2"], "unrecognized arguments: --robots 2"),
    (["circle"], "required: --robots"),
    (["circle", "--robots", "3", "--out", "/no/such/dir/x.yaml"],
     "--out /no/such/dir/x.yaml: no such directory /no/such/dir"),
    (["circle", "--robots", "3", "--out", "EXISTS"], "file exists; add --force to replace it"),
    (["circle", "--robots", "3", "--out", "DIR"], "is a directory, not a file"),
])
def test_cli_bad_input_one_line_exit_2(cli, tmp_path, args, needle):
    (tmp_path / "exists.yaml").write_text("keep me\n")
    args = [str(tmp_path / "exists.yaml") if a == "EXISTS" else str(tmp_path) if a == "DIR"
            else a for a in args]
    code, out, err = cli("generate", *args)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and needle in err, err
    assert (tmp_path / "exists.yaml").read_text() == "keep me\n"  # nothing overwritten


def test_cli_generate_force_replaces_an_existing_file(cli, tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("old\n")
    code, _, err = cli("generate", "circle", "--robots", "3", "--out", str(f), "--force")
    assert code == 0, err
    assert load_scenario(f).n == 3


@pytest.mark.parametrize("d", [g.random_swap(6, obstacles=3, seed=0), g.warehouse(6, seed=0)],
                         ids=["random-swap", "warehouse"])
def test_small_generated_scenes_run_without_collision(d):
    s = from_dict(d)
    res = simulate(s, make_planner("fahp-cgt"), seed=0)
    assert not res.collisions and not res.obstacle_collisions
    assert (res.arrived | res.stuck).all()  # the run ended before the time limit
    assert res.arrived.sum() >= 5  # (a local planner may stall behind a shelf)
