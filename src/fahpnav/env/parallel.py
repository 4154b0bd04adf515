"""A PettingZoo ``ParallelEnv`` over ``fahpnav.sim.Simulation``: every robot an agent.

Observation of a robot (float32 vector, ``rays + 4`` long):

* its LiDAR readings divided by its range (1 = nothing within range), with the run's
  sensing noise -- the same numbers a planner sees that cycle;
* the goal in the robot's frame (x forward, y left), in robot radii;
* its own velocity over the last cycle in the robot's frame, as a fraction of its maximum
  speed.

Action (``Box(3)``, float32): forward and leftward velocity in the robot's frame, each in
[-max_speed, max_speed] (the simulator caps the speed at max_speed, as for every planner),
and a turn rate in [-fov / (2 dt), fov / (2 dt)] rad/s that acts only when the robot stands
still (it faces where it drives, as in every fahpnav run: the turn is how a robot that
cannot move looks elsewhere, as FAHP's planners do).

Rewards (``RewardWeights``, documented defaults): ``progress`` x the distance gained toward
the goal in steps (about +1 a cycle at full speed straight at it), ``arrival`` once on
arriving, ``collision`` for each overlap the simulator records for the robot in the cycle
(robot-robot or robot-obstacle, judged continuously on the true state), and ``time`` every
cycle. A robot that arrives is terminated (and parked); one reported stuck, or every robot at
the time limit or at ``max_cycles``, is truncated.

``reset(seed=s)`` is deterministic: the simulator's noise comes from ``seed`` only.
``render_mode``: ``"rgb_array"`` (an (H, W, 3) uint8 frame) or ``"human"`` (a matplotlib
window).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from ..core.geometry import wrap_angle
from ..io.scenarios import load_scenario
from ..planners.registry import make_planner
from ..sim.engine import Simulation, State
from ..sim.scenario import Scenario
from ..sim.sensing import ray_angles, scan

__all__ = ["FahpnavParallelEnv", "RewardWeights", "parallel_env"]


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (module docstring)."""

    progress: float = 1.0
    arrival: float = 10.0
    collision: float = -10.0
    time: float = -0.01


class FahpnavParallelEnv(ParallelEnv):
    """The robots of a scenario as PettingZoo agents ``robot_0`` ... (module docstring)."""

    RENDER_MODES = ("rgb_array", "human")
    metadata = {"name": "fahpnav_v0", "render_modes": list(RENDER_MODES),
                "render_fps": 10, "is_parallelizable": True}

    def __init__(self, scenario: Scenario | str = "sim2-4", *, noise: float | None = None,
                 render_mode: str | None = None, max_cycles: int | None = None,
                 rewards: RewardWeights = RewardWeights()):
        s = load_scenario(scenario) if isinstance(scenario, str) else scenario
        if render_mode is not None and render_mode not in self.RENDER_MODES:
            raise ValueError(f"render_mode {render_mode!r}: choose one of "
                             f"{', '.join(self.RENDER_MODES)}")
        if len({r.lidar.rays for r in s.robots}) > 1:
            raise ValueError("every robot must have the same number of LiDAR rays")
        self.scenario, self.render_mode, self.rewards = s, render_mode, rewards
        self.max_cycles = max_cycles
        # the simulator needs a planner to reset; the env never asks it for a move
        self.simulation = Simulation(s, make_planner("fahp"), noise=noise)
        self.possible_agents = [f"robot_{i}" for i in range(s.n)]
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.agents: list[str] = []
        self._fig = None

    # ------------------------------------------------------------------ spaces

    @functools.cache  # noqa: B019 - one space object per agent, by design
    def observation_space(self, agent: str) -> spaces.Box:
        r = self.scenario.robots[self._index[agent]]
        low = np.r_[np.zeros(r.lidar.rays), -np.inf, -np.inf, -1.0, -1.0].astype(np.float32)
        high = np.r_[np.ones(r.lidar.rays), np.inf, np.inf, 1.0, 1.0].astype(np.float32)
        return spaces.Box(low, high, dtype=np.float32)

    @functools.cache  # noqa: B019
    def action_space(self, agent: str) -> spaces.Box:
        r = self.scenario.robots[self._index[agent]]
        w = r.lidar.fov / (2 * self.scenario.dt)
        high = np.array([r.max_speed, r.max_speed, w], dtype=np.float32)
        return spaces.Box(-high, high, dtype=np.float32)

    # ------------------------------------------------------------------ API

    def reset(self, seed: int | None = None, options: dict | None = None):
        """Back to the starts. ``seed``: the noise seed; None keeps the last one (0 at
        first), so that a run is repeatable unless a new seed is asked for."""
        if seed is not None:
            self._seed = seed
        self.simulation.reset(getattr(self, "_seed", 0))
        self.agents = [a for a, i in self._index.items() if self.simulation.active[i]]
        self._vel = np.zeros((self.scenario.n, 2))
        state = self.simulation.observe()
        return self._observations(state), {a: {} for a in self.agents}

    @property
    def state(self) -> State:
        """This cycle's snapshot, as a planner sees it (``fahpnav.sim.State``)."""
        return self.simulation.observe()

    def step(self, actions: dict):
        sim, s = self.simulation, self.scenario
        state = sim.observe()
        n = s.n
        disp, turned = np.zeros((n, 2)), state.headings.copy()
        for agent, act in actions.items():
            i = self._index[agent]
            if not state.active[i]:
                continue
            a = np.asarray(act, dtype=float).reshape(3)
            h = state.headings[i]
            c, sn = np.cos(h), np.sin(h)
            disp[i] = np.array([c * a[0] - sn * a[1], sn * a[0] + c * a[1]]) * s.dt
            turned[i] = wrap_angle(h + a[2] * s.dt)
        before = np.linalg.norm(s.goals() - sim.pos, axis=1)
        was = sim.active.copy()
        seen = len(sim.safety.collisions), len(sim.safety.obstacle_collisions)
        sim.step((disp, turned))
        self._vel = np.where(was[:, None], (sim.pos - state.true) / s.dt, 0.0)
        hits = np.zeros(n)
        for ev in sim.safety.collisions[seen[0]:]:
            hits[ev["robots"]] += 1
        for ev in sim.safety.obstacle_collisions[seen[1]:]:
            hits[ev["robot"]] += 1
        w = self.rewards
        gained = (before - np.linalg.norm(s.goals() - sim.pos, axis=1)) / s.steps()
        reward = (w.progress * gained + w.time + w.collision * hits
                  + w.arrival * (sim.arrived & was))
        over = sim.done or (self.max_cycles is not None and sim.k >= self.max_cycles)
        live = self.agents
        terminated = {a: bool(sim.arrived[self._index[a]]) for a in live}
        truncated = {a: bool(sim.stuck[self._index[a]]
                             or (over and sim.active[self._index[a]])) for a in live}
        rewards = {a: float(reward[self._index[a]]) for a in live}
        obs = self._observations(sim.observe(), live)
        infos = {a: {"arrived": terminated[a], "stuck": bool(sim.stuck[self._index[a]])}
                 for a in live}
        self.agents = [a for a in live if not (terminated[a] or truncated[a])]
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terminated, truncated, infos

    def _observations(self, state: State, agents=None) -> dict:
        s = self.scenario
        agents = self.agents if agents is None else agents
        if not agents:
            return {}
        idx = np.array([self._index[a] for a in agents])
        r0 = s.robots[0].lidar
        ranges = np.array([s.robots[i].lidar.range for i in idx])
        angles = ray_angles(state.headings[idx], r0.rays, r0.fov)
        noise = None if state.range_noise is None else state.range_noise[idx]
        read = scan(s.world, state.est[idx], angles, ranges, others=state.est,
                    radii=s.radii(), exclude=idx, noise=noise)
        read = np.where(np.isfinite(read), read, ranges[:, None]) / ranges[:, None]
        h = state.headings[idx]
        c, sn = np.cos(h), np.sin(h)

        def frame(v):  # world -> robot frame
            return np.stack([c * v[:, 0] + sn * v[:, 1], -sn * v[:, 0] + c * v[:, 1]], axis=1)

        goal = frame(s.goals()[idx] - state.est[idx]) / s.radii()[idx, None]
        vmax = np.array([s.robots[i].max_speed for i in idx])
        vel = frame(self._vel[idx]) / vmax[:, None]
        out = np.concatenate([read, goal, vel], axis=1).astype(np.float32)
        return {a: out[k] for k, a in enumerate(agents)}

    def render(self):
        if self.render_mode is None:
            return None
        from ..viz.frames import render_frame

        frame = render_frame(self.simulation.result())
        if self.render_mode == "rgb_array":
            return frame
        import matplotlib.pyplot as plt

        if self._fig is None:
            self._fig = plt.figure()
        self._fig.clf()
        self._fig.add_subplot().imshow(frame)
        plt.pause(0.001)
        return None

    def close(self):
        if self._fig is not None:
            import matplotlib.pyplot as plt

            plt.close(self._fig)
            self._fig = None


def parallel_env(scenario: Scenario | str = "sim2-4", **kwargs) -> FahpnavParallelEnv:
    """``FahpnavParallelEnv(scenario, **kwargs)``: a scenario (bundled name, file or
    ``Scenario``) as a PettingZoo parallel environment."""
    return FahpnavParallelEnv(scenario, **kwargs)
