"""FAHP's decision cost for one robot (``make bench``'s "FAHP decision cost" section).

Two readings of "one robot's decision", both of a robot with no neighbours (no game can
form):

* *held*: ``plan`` called again and again on the same state (the robot never moves): the
  same decision every call, after three calls of warm-up; median over repeats. A robot that
  never moves soon counts as stalled, so from its 20th call it also queries its route and
  from its 40th tests whether it should give way (fahp-cgt's ``retreat_after``): the cost
  of a robot held in place.
* *trip*: every ``plan`` call of a whole run of the robot alone, from its start to its
  goal (noise 3%, seed 0): the cost of a robot driving, the median and the mean over its
  trip.

And the batch: one ``plan`` call deciding for n robots that never meet, its cost per robot.
No test asserts a timing.
"""

from __future__ import annotations

import math
import time

import numpy as np
from common import Timed, say

from fahpnav.planners import make_planner
from fahpnav.sim import State, generate, simulate
from fahpnav.sim.scenario import from_dict

__all__ = ["bench_fahp", "bench_batch", "time_plan", "trip_plan", "lone_robots",
           "BATCH_SIZES", "BATCH_GAP_R", "FAHP_COLUMNS", "BATCH_COLUMNS"]

FAHP_COLUMNS = ("scene", "planner", "obstacles", "us/robot-step", "min us", "trip decisions",
                "trip median us", "trip mean us")
BATCH_COLUMNS = ("planner", "robots", "us per call", "us per robot")
#: The noise of the bundled scenes (sigma), for both readings.
SIGMA = 0.03


def bench_fahp(calls: int, repeats: int) -> list[dict]:
    """``FahpPlanner.plan`` for one robot alone: open space, the Sim I obstacles and a
    warehouse's shelves; held in place (``us/robot-step``, ``min us``) and over a whole
    trip (``trip ...``)."""
    from fahpnav.io.scenarios import load_scenario

    rows = []
    for label, s in (("open space (circle, 1 robot)", from_dict(generate.circle(1))),
                     ("Sim I obstacles (sim1-dist)", load_scenario("sim1-dist")),
                     ("warehouse shelves (1 robot)", from_dict(generate.warehouse(1)))):
        for name in ("fahp", "fahp-cgt"):
            times = time_plan(name, s, calls, repeats)
            trip = trip_plan(name, s)
            rows.append({"scene": label, "planner": name, "obstacles": len(s.world.obstacles),
                         "us/robot-step": 1e6 * float(np.median(times)),
                         "min us": 1e6 * min(times), "trip decisions": len(trip),
                         "trip median us": 1e6 * float(np.median(trip)),
                         "trip mean us": 1e6 * float(np.mean(trip))})
            say(f"fahp: {label}, {name}: held {rows[-1]['us/robot-step']:.0f} us, trip "
                f"{rows[-1]['trip median us']:.0f} us (median of {len(trip)})")
    return rows


def time_plan(name: str, s, calls: int, repeats: int) -> list[float]:
    """Seconds per ``plan`` call of a fresh ``name`` planner on scenario ``s`` at its start
    (every robot active, noise sigma 0.03), one figure per repeat of ``calls`` calls, after
    three calls of warm-up. The robots stay where they are: the same decision every call."""
    p = make_planner(name)
    p.reset(s)
    state = State(0.0, 0, s.starts(), np.array([r.heading for r in s.robots]),
                  np.ones(s.n, dtype=bool), s.starts(), SIGMA)
    rng = np.random.default_rng(0)
    for _ in range(3):
        p.plan(state, rng)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(calls):
            p.plan(state, rng)
        times.append((time.perf_counter() - t) / calls)
    return times


def trip_plan(name: str, s, seed: int = 0) -> list[float]:
    """Seconds of each ``plan`` call of a whole run of scenario ``s`` (``simulate``, noise
    sigma 0.03), after one warm-up run (numba's first calls)."""
    times: list[float] = []
    simulate(s, make_planner(name), seed=seed, noise=SIGMA)
    res = simulate(s, Timed(make_planner(name), lambda _state, dt: times.append(dt)),
                   seed=seed, noise=SIGMA)
    if not res.arrived.all():  # a trip that never ends is no trip's cost
        raise RuntimeError(f"{name} on {s.name}: the robot did not arrive")
    return times


#: The batch table's fleet sizes, and the spacing of its robots in R: twice the LiDAR
#: range (10 R), so none senses another and no game forms (each decision is one robot's).
BATCH_SIZES, BATCH_GAP_R = (1, 10, 100, 1000), 20.0


def lone_robots(n: int, radius: float = 10.0) -> object:
    """n robots on a square grid BATCH_GAP_R apart in an empty world, each 5 R from a goal
    due east, facing it."""
    side, gap = math.ceil(math.sqrt(n)), BATCH_GAP_R * radius
    starts = [(gap * (1 + i % side), gap * (1 + i // side)) for i in range(n)]
    return from_dict({
        "name": f"lone-{n}", "world": {"bounds": [0, 0, gap * (side + 2), gap * (side + 2)]},
        "robot": {"radius": radius}, "planner": {"name": "fahp-cgt"},
        "robots": [{"start": list(p), "goal": [p[0] + 5 * radius, p[1]], "heading": 0.0}
                   for p in starts]})


def bench_batch(calls: int, repeats: int, sizes=BATCH_SIZES) -> list[dict]:
    """One ``plan`` call decides for every robot at once (vectorised): its cost per robot
    with n robots that never meet, n = 1 (the table above's fixed cost of a call) to
    1,000."""
    rows = []
    for name in ("fahp", "fahp-cgt"):
        for n in sizes:
            times = time_plan(name, lone_robots(n), max(3, calls // n), repeats)
            rows.append({"planner": name, "robots": n,
                         "us per call": 1e6 * float(np.median(times)),
                         "us per robot": 1e6 * float(np.median(times)) / n})
            say(f"batch: {name}, {n} robots: {rows[-1]['us per robot']:.1f} us per robot")
    return rows
