"""The crowd tier (issue #11): generated random-swap and warehouse scenes of 50 robots, three
seeds each, where every robot must arrive with no overlap; the narrow places of
``fahpnav.sim.passages`` (their geometry, and that everybody gets through). Version 0.1 left
2-5 of 50 warehouse robots stuck on these scenes (docs/crowds.md, exact and at 3% noise).
No timing here: the costs are in benchmarks/crowds.py."""

import numpy as np
import pytest

from fahpnav.io.scenarios import parse_scenario
from fahpnav.planners import planner_for
from fahpnav.sim import Simulation, generate, passages
from fahpnav.sim.scenario import D_MIN_R, from_dict


def _run(d, seed=0, planner=None, **params):
    s = from_dict(d)
    return s, Simulation(s, planner_for(s, planner, **params)).run(seed)


def _everybody_home(r):
    assert not r.collisions and not r.obstacle_collisions
    assert r.arrived.all(), (np.flatnonzero(~r.arrived), np.flatnonzero(r.stuck))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_swap_50_all_arrive(seed):
    _, r = _run(generate.random_swap(50, obstacles=10, seed=seed), seed)
    _everybody_home(r)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_warehouse_50_all_arrive(seed):
    _, r = _run(generate.warehouse(50, seed=seed), seed)
    _everybody_home(r)


def test_a_gap_closed_by_a_parked_robot_is_routed_round():
    """Found in the 100-robot random swap of seed 1 (benchmarks/run.py's scene): robot 69's
    route ran between a disk and a robot parked at its goal, too close to pass; re-planned
    round, it string-pulled back to the free-looking gap, for ever (docs/crowds.md)."""
    d = generate.random_swap(100, obstacles=20, seed=1)
    _, blind = _run(d, 1, route_parked=0)
    assert not blind.arrived.all()  # the scene still shows the failure without the switch
    _, r = _run(d, 1)
    _everybody_home(r)


def _walls(s):
    """The passage's two wall rects, lower first: (gap between them, their x extent)."""
    lo, hi = sorted(s.world.obstacles, key=lambda o: o.min[1])
    return hi.min[1] - lo.max[1], hi.max[0] - hi.min[0]


@pytest.mark.parametrize("kind, width, length", [
    ("doorway", passages.DOOR, 2.0), ("corridor", passages.CORRIDOR_WIDTH,
                                       passages.CORRIDOR_LENGTH)])
def test_passages_let_one_robot_through_not_two(kind, width, length):
    s = parse_scenario(getattr(passages, kind)(4))
    R = s.robots[0].radius
    gap, extent = _walls(s)
    assert gap == pytest.approx(width * R) and extent == pytest.approx(length * R)
    # one robot fits; two abreast, d_min apart, do not: d_min + 2 R across
    assert 2 * R < gap < (D_MIN_R + 2) * R
    # every trip crosses the wall's plane (a swap between the two rooms)
    x0 = s.world.obstacles[0].min[0]
    assert np.all((s.starts()[:, 0] < x0) != (s.goals()[:, 0] < x0))


def test_the_pocket_blocks_the_straight_line():
    s = parse_scenario(passages.pocket())
    R = s.robots[0].radius
    start, goal = s.starts(), s.goals()
    assert s.world.segment_clearance(start, goal)[0] < R  # the straight way is shut
    assert s.world.clearance(goal)[0] > 2 * R  # the goal itself is in the open


@pytest.mark.parametrize("seed", range(3))
def test_everybody_gets_through_a_doorway(seed):
    _, r = _run(passages.doorway(4), seed)
    _everybody_home(r)


def test_a_corridor_one_robot_wide_clears():
    """Four robots from both ends of a corridor one robot wide: without giving way
    (``retreat_after: 0``) the two sides meet inside and wait for ever in some noise seeds
    (3 of seeds 0-9 when measured: docs/crowds.md; ORCA and HRVO get nobody through in
    any seed); with it (planners/retreat.py) every robot gets home in every seed, never an
    overlap. Seeds 30-39 were in none of the rule's measurements."""
    failed = 0
    for seed in [0, 7, 9, *range(30, 40)]:
        _, r = _run(passages.corridor(4), seed)
        _everybody_home(r)
        _, r0 = _run(passages.corridor(4), seed, retreat_after=0)
        failed += not r0.arrived.all()
    assert failed >= 3, failed  # the deadlocks the rule breaks are there to break


def test_the_pocket_robot_goes_around():
    _, r = _run(passages.pocket())
    _everybody_home(r)
    assert r.path_length[0] > 1.1 * r.straight_line[0]  # round the U, not through it


def test_passages_refuse_more_robots_than_fit():
    with pytest.raises(generate.GenerateError, match="--robots must be at most 14"):
        passages.corridor(passages.MAX_ROBOTS + 1)
