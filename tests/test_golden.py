"""Golden tier: the paper's scenarios, exact run and 20 noise seeds each (issue 4's "must"):
every robot arrives, no collision of any kind, nobody stuck. Aggregate path figures are
reported by `fahpnav reproduce`, not asserted here beyond sanity bounds."""

import numpy as np
import pytest

from fahpnav.io.scenarios import load_scenario
from fahpnav.planners import make_planner
from fahpnav.sim import simulate

SCENARIOS = ["sim2-2", "sim2-4", "sim2-8", "sim2-12", "sim3-1", "sim3-2", "sim3-3"]


@pytest.mark.parametrize("name", SCENARIOS)
def test_exact_and_twenty_seeds_all_arrive_without_collision(name):
    s = load_scenario(name)
    runs = [simulate(s, make_planner("fahp-cgt"), seed=0, noise=0.0)]
    runs += [simulate(s, make_planner("fahp-cgt"), seed=k) for k in range(20)]
    for r in runs:
        assert r.arrived.all(), (name, r.seed, np.flatnonzero(~r.arrived))
        assert not r.collisions and not r.obstacle_collisions, (name, r.seed)
        assert not r.stuck.any()
        # a detour, never a teleport: at least the straight line, at most twice it
        assert np.all(r.path_length >= r.straight_line - 2 * s.goal_tolerance)
        assert np.all(r.path_length <= 2.0 * r.straight_line)
