"""The simulation loop: decide from one snapshot, then move all; check safety continuously.

Each decision cycle (``dt``): the simulator draws every active robot's position estimate
(noise per SPEC section 2), asks the planner for one displacement per robot from that one
snapshot (or takes them from the caller: ``Simulation.step(actions)``), caps each at
``max_speed * dt``, and moves all robots at once: a holonomic robot (the default) in a
straight line, a unicycle along the arc its turn-rate and acceleration limits allow, drawn as
``substeps`` chords (``fahpnav.sim.kinematics``: the same for every planner). During the move
``SafetyMonitor`` checks, in closed form on the *true* state, every robot against every
obstacle and wall and every pair of robots, on every straight piece, and records any overlap
with its depth.

A robot arrives when it is within ``goal_tolerance`` of its goal and is then parked (an
obstacle for the others; a unicycle that arrives, or is parked, at speed first brakes to
rest within its limits, moving and checked like the others, its path counted).
Clearances to obstacles are computed exactly up to the LiDAR range (``min_clearance``
beyond it reads "at least the range"; walls are always exact), so a large map costs only
the obstacles near each robot. A robot that has not come ``R/4`` closer to its goal in
``stuck_steps`` cycles is reported stuck and parked. The run ends when no robot is active
(nor braking) or at ``time_limit``.

Randomness, on common random numbers: the seed's ``numpy.random.SeedSequence`` is split
into three independent streams -- position noise, range noise, the planner's own draws --
and the simulator draws the same amount of position and range noise every cycle (for every
robot and every ray, active or not), so every planner run at seed s sees the same noise,
whatever it does with it. The same seed gives the same run, bit for bit.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.geometry import norms, wrap_angle
from .kinematics import Drive
from .result import SimResult
from .safety import TTC_HORIZON, SafetyMonitor
from .scenario import Scenario, check_noise
from .sensing import noisy_positions

__all__ = ["State", "Timing", "Simulation", "simulate", "streams"]


def streams(seed: int | None) -> tuple[np.random.Generator, ...]:
    """The run's three independent generators (position noise, range noise, the planner's
    own draws), spawned from ``numpy.random.SeedSequence(seed)``."""
    return tuple(np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(3))


@dataclass
class State:
    """What the planner sees at one decision cycle (arrays over all N robots)."""

    t: float
    k: int
    est: np.ndarray          # (N, 2) noisy position estimates (exact without noise)
    headings: np.ndarray     # (N,)
    active: np.ndarray       # (N,) bool: still driving
    true: np.ndarray         # (N, 2) true positions: for baselines that need the true state
    sigma: float = 0.0       # sensing noise of this run (range readings x (1 + N(0, s^2)))
    range_noise: np.ndarray | None = None  # (N, rays) this cycle's relative range errors
    #: (N, 2) true velocities now, if any robot is a unicycle (None: every robot is
    #: holonomic and carries out its displacement exactly, so a planner knows its velocity)
    velocities: np.ndarray | None = None
    turn_rates: np.ndarray | None = None   # (N,) rad/s, likewise (odometry)


@dataclass
class Timing:
    """Measured times of a run, kept beside its (pure) ``SimResult``: ``wall_s`` from reset
    to the end, ``plan_s`` inside the planner, over ``steps`` cycles of ``robots`` robots."""

    wall_s: float = 0.0
    plan_s: float = 0.0
    steps: int = 0
    robots: int = 0

    @property
    def us_per_robot_step(self) -> float:
        """Planner time per robot and cycle, in microseconds."""
        return 1e6 * self.plan_s / max(1, self.steps * self.robots)

    def to_dict(self) -> dict:
        return {"wall_s": self.wall_s, "us_per_robot_step": self.us_per_robot_step}


class Simulation:
    """One run of ``planner`` on ``scenario``: ``reset(seed)``, then ``step()`` until
    ``done``, then ``result()``; or ``run()``. ``noise`` overrides the scenario's sigma.

    ``step(actions)`` applies the caller's displacements (N, 2) instead of asking the planner
    (an RL agent, say); ``observe()`` is the snapshot a planner would decide from."""

    def __init__(self, scenario: Scenario, planner: Any, *, noise: float | None = None):
        self.scenario, self.planner = scenario, planner
        self.sigma = check_noise(scenario.noise if noise is None else noise)
        self.timing = Timing()
        self.seed: int | None = 0
        self._state: State | None = None

    def reset(self, seed: int | None = 0) -> State:
        """Start again from the scenario's starts; returns the first snapshot."""
        s = self.scenario
        self.seed = seed
        self.rng_position, self.rng_range, self.rng = streams(seed)
        self.rays = max(r.lidar.rays for r in s.robots)
        n = s.n
        self.radii, self.steps_len, self.goals = s.radii(), s.steps(), s.goals()
        self._quarter = 0.25 * self.radii  # the stuck rule's progress
        self.pos = s.starts().copy()
        self.headings = np.array([r.heading for r in s.robots], dtype=float)
        self.active = np.ones(n, dtype=bool)
        self.arrived = np.zeros(n, dtype=bool)
        self.stuck = np.zeros(n, dtype=bool)
        self.arrival = np.full(n, np.nan)
        self.length = np.zeros(n)
        self.best = norms(self.goals - self.pos)
        self.best_k = np.zeros(n, dtype=int)
        self.traj = [self.pos.copy()]
        self.heads = [self.headings.copy()]  # the true headings, as the positions
        self.safety = SafetyMonitor(s)
        self.drive = Drive(s.robots, s.dt, s.substeps)
        self.planner.reset(s)
        at_goal = self.best <= s.goal_tolerance
        along = getattr(self.planner, "distance_to_goal", None)
        togo = along(self.pos) if callable(along) else None
        # progress along the planner's route too, where it follows one
        self.best_along: np.ndarray | None = (None if togo is None
                                               else np.asarray(togo, float).copy())
        self.max_steps = int(math.ceil(s.time_limit / s.dt))
        self.k = 0
        self._t0 = time.perf_counter()
        self.timing = Timing(robots=n)
        self.arrived[at_goal], self.active[at_goal], self.arrival[at_goal] = True, False, 0.0
        self._state = None
        return self.observe()

    @property
    def done(self) -> bool:
        coasting = self.drive.any and bool(self.drive.coasting(self.active).any())
        return not (self.active.any() or coasting) or self.k >= self.max_steps

    def observe(self) -> State:
        """This cycle's snapshot (position estimates drawn once per cycle)."""
        if self._state is None:
            est = noisy_positions(self.pos, self.steps_len, self.sigma, self.rng_position)
            ranges = None
            if self.sigma > 0:
                ranges = self.rng_range.normal(0.0, self.sigma, (self.scenario.n, self.rays))
            uni = self.drive.any
            self._state = State(self.k * self.scenario.dt, self.k, est, self.headings.copy(),
                                self.active.copy(), self.pos.copy(), self.sigma, ranges,
                                self.drive.velocities(self.headings) if uni else None,
                                self.drive.turn_rates() if uni else None)
        return self._state

    def step(self, actions=None) -> State:
        """One decision cycle; returns the next snapshot. ``actions``: what a planner's
        ``plan`` returns -- displacements (N, 2), or (displacements, headings) -- to apply
        instead of asking the planner (capped at a step like the planner's)."""
        state = self.observe()
        if actions is None:
            tp = time.perf_counter()
            actions = self.planner.plan(state, self.rng)
            self.timing.plan_s += time.perf_counter() - tp
        disp, turned = actions if isinstance(actions, tuple) else (actions, None)
        disp = np.array(disp, dtype=float)
        active = self.active
        if not active.all():
            disp[~active] = 0.0
        norm = norms(disp)
        over = norm > self.steps_len
        if over.any():
            disp[over] *= (self.steps_len[over] / norm[over])[:, None]
        if self.drive.any:  # unicycles: (v, omega) within their limits, along chords
            moving = active | self.drive.coasting(active)  # arrived at speed: brakes
            path, self.headings = self.drive.move(self.pos, self.headings, disp, turned,
                                                  moving)
            new = path[-1]
            self.safety.check_path(self.k, path, moving)
            self.length += norms(np.diff(path, axis=0)).sum(axis=0)
        else:
            new = self.pos + disp
            self.safety.check(self.k, self.pos, new, active)
            if turned is not None:  # in-place rotation of robots that hold
                self.headings = np.where(active, np.asarray(turned, dtype=float),
                                         self.headings)
            moved = norm > 0
            self.headings[moved] = np.arctan2(disp[moved, 1], disp[moved, 0])
            self.length += norms(disp)  # as capped
        self.pos = new
        self.k += 1
        self.traj.append(self.pos.copy())
        self.heads.append(self.headings.copy())
        self._bookkeep()
        self._state = None
        self.timing.steps = self.k
        self.timing.wall_s = time.perf_counter() - self._t0
        return self.observe() if not self.done else state

    def _bookkeep(self) -> None:
        """Arrivals and the stuck rule after a move. Progress is R/4 of straight-line
        distance to the goal or, for a planner that follows a route
        (``distance_to_goal``), R/4 of distance along it: a robot going round a shelf
        gains the second while the first grows, and a route planned anew (longer) must not
        erase the progress the straight line shows."""
        s, k = self.scenario, self.k
        dist = norms(self.goals - self.pos)
        along = getattr(self.planner, "distance_to_goal", None)
        togo = along(self.pos) if callable(along) and self.best_along is not None else None
        done = self.active & (dist <= s.goal_tolerance)
        if done.any():  # (most cycles nobody arrives: the masked writes cost even so)
            self.arrived[done] = True
            self.arrival[done] = k * s.dt
            self.active &= ~done
        better = dist < self.best - self._quarter
        self.best[better] = dist[better]
        if togo is not None and self.best_along is not None:
            ahead = togo < self.best_along - self._quarter
            self.best_along[ahead] = togo[ahead]
            better |= ahead
        self.best_k[better] = k
        newly_stuck = self.active & (k - self.best_k >= s.stuck_steps)
        if newly_stuck.any():
            self.stuck |= newly_stuck
            self.active &= ~newly_stuck

    def run(self, seed: int | None = 0,
            progress: Callable[[int, int], None] | None = None) -> SimResult:
        """``reset(seed)``, step to the end, and return the result."""
        self.reset(seed)
        while not self.done:
            self.step()
            if progress is not None:
                progress(self.k, self.max_steps)
        return self.result()

    def result(self) -> SimResult:
        """The run so far as a ``SimResult`` (pure data; timings are in ``timing``)."""
        p = self.planner
        return SimResult(
            scenario=self.scenario, planner=getattr(p, "name", type(p).__name__),
            seed=self.seed, noise=self.sigma, trajectories=np.array(self.traj),
            headings=wrap_angle(np.array(self.heads)),  # an asked heading may be unwrapped
            arrived=self.arrived.copy(), arrival_time=self.arrival.copy(),
            stuck=self.stuck.copy(), path_length=self.length.copy(),
            min_clearance=self.safety.min_clear.copy(),
            min_separation=self.safety.min_sep.copy(), safety=self.safety.safety(),
            collisions=list(self.safety.collisions),
            obstacle_collisions=list(self.safety.obstacle_collisions), steps=self.k,
            extras=dict(getattr(p, "stats", {}) or {}),
            game_log=list(getattr(p, "game_log", [])),
            planner_config=_config_dict(p),
            min_time_to_collision=(self.safety.min_ttc if self.safety.min_ttc <= TTC_HORIZON
                                   else math.inf),
        )


def _config_dict(planner) -> dict:
    to_dict = getattr(getattr(planner, "config", None), "to_dict", None)
    return to_dict() if callable(to_dict) else {}


def simulate(scenario: Scenario, planner, *, seed: int | None = 0,
             noise: float | None = None, progress=None) -> SimResult:
    """Run ``planner`` on ``scenario`` (``Simulation(...).run(seed)``); ``noise`` overrides
    the scenario's sigma. The same seed gives the same run, bit for bit."""
    return Simulation(scenario, planner, noise=noise).run(seed, progress)
