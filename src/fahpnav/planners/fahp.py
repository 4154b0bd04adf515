"""``fahp``: the FAHP step policy of section 4.1 for every robot, the other robots seen
only as static disks (the feasibility test keeps clear of them). It shows what the game
prevents, and how it jams; ``fahp-cgt`` (``fahpnav.planners.fahp_cgt``) adds the game
through the ``_decide`` hook."""

from __future__ import annotations

import numpy as np

from ..core import ahp
from ..sim.sensing import ray_angles, scan
from .candidates import choose_moves, evaluate, turn_in_place

__all__ = ["FahpPlanner"]


class FahpPlanner:
    """FAHP step policy for every robot; robots see each other only as static disks."""

    name = "fahp"

    def __init__(self, robots_static: bool = True):
        self.robots_static = robots_static
        self.stats: dict = {}

    def reset(self, scenario) -> None:
        s = scenario
        rays = {r.lidar.rays for r in s.robots}
        fovs = {r.lidar.fov for r in s.robots}
        if len(rays) > 1 or len(fovs) > 1:
            raise ValueError("all robots must share the LiDAR ray count and field of view")
        self.s = s
        self.rays, self.fov = rays.pop(), fovs.pop()
        self.radii = s.radii()
        self.steps = s.steps()
        self.goals = s.goals()
        self.ranges = np.array([r.lidar.range for r in s.robots])
        self.w_obj = ahp.weights(s.preference, s.method, s.spread).weights
        self.stats = {}

    def candidates(self, state, rng, idx, static_others):
        """Scored candidates of robots ``idx``; ``static_others`` robots block as disks."""
        s = self.s
        est = state.est[idx]
        angles = ray_angles(state.headings[idx], self.rays, self.fov)
        noise = None if state.range_noise is None else state.range_noise[idx]
        readings = scan(s.world, est, angles, self.ranges[idx], others=state.est,
                        radii=self.radii, exclude=idx, sigma=state.sigma, rng=rng,
                        noise=noise)
        disks = None
        if len(static_others):  # exclude: where robot i itself is among the disks, or -1
            where = np.full(s.n, -1)
            where[static_others] = np.arange(len(static_others))
            disks = (state.est[static_others], self.radii[static_others], where[idx])
        return evaluate(s.world, est, state.headings[idx], self.goals[idx], self.radii[idx],
                        self.steps[idx], angles, readings, self.ranges[idx], self.w_obj,
                        s.goal_tolerance, disks)

    def _decide(self, state, c, idx, choice, disp) -> None:
        """A hook after the FAHP choice (``choice`` per robot of ``idx``, -1: none feasible;
        ``disp`` their moves), for planners that revise it; FAHP alone keeps it."""

    def plan(self, state, rng):
        disp = np.zeros_like(state.est)
        headings = state.headings.copy()
        idx = np.flatnonzero(state.active)
        if not len(idx):
            return disp, headings
        others = np.arange(self.s.n) if self.robots_static else np.flatnonzero(~state.active)
        c = self.candidates(state, rng, idx, others)
        choice = choose_moves(c)
        moving = choice >= 0
        disp[idx[moving]] = c.points[moving, choice[moving]] - c.origin[moving]
        self._decide(state, c, idx, choice, disp)
        blocked = idx[choice < 0]  # no safe move (or the game said hold): look elsewhere
        headings[blocked] = turn_in_place(state.est[blocked], headings[blocked],
                                          self.goals[blocked], self.fov)
        return disp, headings
