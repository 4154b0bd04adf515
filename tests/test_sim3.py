"""Simulation III (paper section 5.3): the warehouse of our design (docs/warehouse.md).

The three bundled scenarios share one layout; every start and goal has room; the aisles are
wide enough for two robots to pass; and the exact run of each arrives with no collision and
nobody stuck (each robot also arrives when it drives alone with the same planner).
"""

import math

import numpy as np
import pytest

from fahpnav.experiments import run as runner
from fahpnav.io.scenarios import load_scenario
from fahpnav.sim.world import Circle, Rect

NAMES = ("sim3-1", "sim3-2", "sim3-3")
#: Table 7 of the paper: start and goal of R1..R9; scenario 1 = R1, R2; 2 = R3..R5; 3 = R6..R9.
TABLE7 = {
    "sim3-1": [((70, 42), (22, 15)), ((22, 35), (100, 33))],
    "sim3-2": [((45, 60), (65, 42)), ((45, 42), (65, 60)), ((100, 51), (20, 51))],
    "sim3-3": [((70, 24.5), (100, 35)), ((70, 21.5), (100, 15)), ((83, 40), (87, 10)),
               ((78, 12), (79, 50))],
}
RADIUS = 1.1
MARGIN = 0.4      # start/goal clearance beyond the robot radius (centre to surface)
AISLE = 2 * 2 * RADIUS  # two 2.2 m robots side by side


@pytest.fixture(scope="module")
def scenarios():
    return {n: load_scenario(n) for n in NAMES}


def test_load_with_table7_points_and_paper_settings(scenarios):
    for name, s in scenarios.items():
        assert s.name == name
        pts = [(r.start, r.goal) for r in s.robots]
        assert pts == [((float(a), float(b)), (float(c), float(d)))
                       for (a, b), (c, d) in TABLE7[name]]
        assert all(r.radius == RADIUS for r in s.robots)
        assert s.planner == "fahp-cgt" and s.noise == pytest.approx(0.03)
        assert "consistent with the paper's Table 7 points" in s.description


def test_one_layout_for_all_three(scenarios):
    worlds = {(s.world.bounds, s.world.obstacles) for s in scenarios.values()}
    assert len(worlds) == 1


@pytest.mark.parametrize("name", NAMES)
def test_starts_and_goals_have_clearance(scenarios, name):
    s = scenarios[name]
    pts = np.vstack([s.starts(), s.goals()])
    assert (s.world.clearance(pts) >= RADIUS + MARGIN).all()


def _gap(a, b):
    """Distance between two obstacles (rects and circles); 0 when they touch or overlap."""
    if isinstance(a, Circle) and isinstance(b, Circle):
        return max(0.0, math.dist(a.center, b.center) - a.radius - b.radius)
    if isinstance(a, Circle):
        a, b = b, a
    if isinstance(b, Circle):
        (x0, y0), (x1, y1) = a.min, a.max
        (x, y), r = b.center, b.radius
        return max(0.0, math.hypot(max(x0 - x, x - x1, 0), max(y0 - y, y - y1, 0)) - r)
    dx = max(b.min[0] - a.max[0], a.min[0] - b.max[0], 0)
    dy = max(b.min[1] - a.max[1], a.min[1] - b.max[1], 0)
    return math.hypot(dx, dy)


def test_aisles_fit_two_robots(scenarios):
    """Between any two separate blocks, and between a block and a wall, two robots pass."""
    w = scenarios["sim3-1"].world
    obs = w.obstacles
    assert all(isinstance(o, Rect | Circle) for o in obs)
    for i, a in enumerate(obs):
        for b in obs[i + 1:]:
            g = _gap(a, b)
            assert g == 0.0 or g >= AISLE, (a, b, g)
        x0, y0, x1, y1 = a.bbox
        wall = min(x0 - w.bounds[0], y0 - w.bounds[1], w.bounds[2] - x1, w.bounds[3] - y1)
        assert wall >= AISLE, (a, wall)


@pytest.mark.parametrize("name", NAMES)
def test_exact_run_arrives_without_collision(scenarios, name):
    s = scenarios[name]
    res = runner.run_scenario(s, seed=0, noise=0.0, alone=True)
    alone = np.array(res.extras["alone_path_length"])
    summary = runner.result_dict(res)["summary"]
    assert res.arrived.all(), summary
    assert not res.stuck.any() and summary["stuck"] == [] and summary["timed_out"] == []
    assert res.collisions == [] and res.obstacle_collisions == []
    assert res.success
    assert np.isfinite(alone).all(), alone  # every robot also arrives alone (same planner)
