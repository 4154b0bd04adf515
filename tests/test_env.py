"""fahpnav.env: the PettingZoo parallel environment over the simulator."""

import numpy as np
import pytest

pytest.importorskip("pettingzoo")

from pettingzoo.test import parallel_api_test  # noqa: E402

import fahpnav  # noqa: E402
from fahpnav.env import RewardWeights, parallel_env  # noqa: E402
from fahpnav.planners import make_planner  # noqa: E402


def test_passes_pettingzoos_parallel_api_test():
    parallel_api_test(parallel_env("sim2-4"), num_cycles=300)


def test_reset_with_a_seed_is_deterministic():
    env = parallel_env("sim2-8")
    a, _ = env.reset(seed=5)
    rng = np.random.default_rng(0)
    acts = [{ag: rng.uniform(-10, 10, 3) for ag in env.agents}
            for _ in range(5)]
    first = [env.step(x)[0] for x in acts]
    b, _ = env.reset(seed=5)
    again = [env.step(x)[0] for x in acts]
    for o1, o2 in zip([a, *first], [b, *again], strict=True):
        assert o1.keys() == o2.keys()
        for k in o1:
            np.testing.assert_array_equal(o1[k], o2[k])
    c, _ = env.reset(seed=6)  # another seed: other noise
    assert any(not np.array_equal(a[k], c[k]) for k in a)


def _fahp_cgt_actions(env, planner):
    """fahp-cgt's own decision of this cycle as the env's actions (robot frame)."""
    s, st = env.scenario, env.state
    disp, head = planner.plan(st, env.simulation.rng)
    acts = {}
    for agent in env.agents:
        i = int(agent.split("_")[1])
        h = st.headings[i]
        c, sn = np.cos(h), np.sin(h)
        v = disp[i] / s.dt
        turn = (head[i] - h + np.pi) % (2 * np.pi) - np.pi
        acts[agent] = np.array([c * v[0] + sn * v[1], -sn * v[0] + c * v[1], turn / s.dt])
    return acts


@pytest.mark.parametrize("name, seed", [("sim2-4", 0), ("sim2-8", 2), ("sim3-3", 1)])
def test_driving_the_env_with_fahp_cgt_gives_the_run_of_fahpnav_run(name, seed):
    env = parallel_env(name)
    env.reset(seed=seed)
    planner = make_planner("fahp-cgt")
    planner.reset(env.scenario)
    total = dict.fromkeys(env.possible_agents, 0.0)
    while env.agents:
        _, rew, term, _, _ = env.step(_fahp_cgt_actions(env, planner))
        for a, r in rew.items():
            total[a] += r
    want = fahpnav.run(name, seed=seed)
    got = np.array(env.simulation.traj)
    assert got.shape == want.trajectories.shape
    # the same decisions; the only difference is the rotation into the robot's frame and
    # back (float rounding, far below a micrometre)
    np.testing.assert_allclose(got, want.trajectories, rtol=0, atol=1e-9)
    assert env.simulation.arrived.all()
    # every robot was paid its arrival and about one unit per step of progress
    steps = want.path_length / env.scenario.steps()
    for i, a in enumerate(env.possible_agents):
        assert total[a] > RewardWeights().arrival + 0.9 * want.straight_line[i] / \
            env.scenario.steps()[i] - 0.02 * steps[i]


def test_a_collision_is_penalised_for_both_robots():
    env = parallel_env("sim2-2", noise=0.0)
    env.reset(seed=0)
    s = env.scenario
    v = s.robots[0].max_speed  # both drive straight at each other: they must overlap
    hit = {a: 0.0 for a in env.possible_agents}
    for _ in range(60):
        if not env.agents:
            break
        _, rew, _, _, _ = env.step({a: np.array([v, 0.0, 0.0]) for a in env.agents})
        for a, r in rew.items():
            hit[a] = min(hit[a], r)
    assert env.simulation.safety.collisions  # the simulator recorded it
    assert all(r <= RewardWeights().collision + 1.5 for r in hit.values())


def test_observation_reads_the_lidar_goal_and_velocity():
    env = parallel_env("sim2-2", noise=0.0)
    obs, _ = env.reset(seed=0)
    o = obs["robot_0"]
    rays = env.scenario.robots[0].lidar.rays
    assert o.shape == (rays + 4,) and o.dtype == np.float32
    assert env.observation_space("robot_0").contains(o)
    # robot 0 faces its goal 620 px straight ahead (R = 20 px): (31, 0) in radii
    np.testing.assert_allclose(o[rays:rays + 2], [31.0, 0.0], atol=1e-5)
    np.testing.assert_array_equal(o[rays + 2:], [0.0, 0.0])  # it has not moved yet
    assert (o[:rays] <= 1).all() and (o[:rays] >= 0).all()
    # the other robot, 620 px ahead, is beyond the 200 px LiDAR: the middle ray reads 1
    assert o[rays // 2] == 1.0


def test_rgb_array_render_is_an_image_and_bad_render_mode_is_refused():
    env = parallel_env("sim2-4", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    assert frame.std() > 0  # not blank
    with pytest.raises(ValueError, match="render_mode"):
        parallel_env("sim2-4", render_mode="vr")
