"""Unicycle kinematics (fahpnav.sim.kinematics): the schema, the limits the simulator keeps
for every planner, the arcs and their continuous check, and planning the true moves."""

import json
import math

import numpy as np
import pytest

from fahpnav import cli
from fahpnav.io.scenarios import load_scenario
from fahpnav.planners import planner_for
from fahpnav.planners.motion import Motion
from fahpnav.sim import simulate
from fahpnav.sim.engine import Simulation
from fahpnav.sim.kinematics import arc_chord
from fahpnav.sim.safety import SafetyMonitor
from fahpnav.sim.scenario import ScenarioError, from_dict, to_dict


def _scene(kin="unicycle", robots=None, **world):
    return from_dict({
        "world": {"bounds": [0, 0, 400, 200], **world},
        "robot": {"radius": 10, "kinematics": kin},
        "robots": robots or [{"start": [30, 100], "goal": [370, 100]}],
    })


def test_kinematics_parsed_with_defaults_that_scale_with_r():
    # the module's defaults: 1.5 rad/s (ir-sim's w_max), 2 R/s^2, 3 rad/s^2
    k = _scene().robots[0].kinematics
    assert (k.model, k.max_angular_speed, k.max_acceleration,
            k.max_angular_acceleration) == ("unicycle", 1.5, 20.0, 3.0)
    k = _scene({"model": "unicycle", "max_acceleration": 5}).robots[0].kinematics
    assert k.max_acceleration == 5.0 and k.max_angular_speed == 1.5
    assert _scene("holonomic").robots[0].kinematics.model == "holonomic"
    s = _scene({"model": "unicycle", "max_angular_speed": 0.5})
    assert from_dict(to_dict(s)) == s
    # a robot's own kinematics mapping is merged over the fleet's, key by key
    k = _scene({"model": "unicycle"}, robots=[{"start": [30, 100], "goal": [370, 100],
                                               "kinematics": {"max_acceleration": 3}}]
               ).robots[0].kinematics
    assert (k.model, k.max_acceleration) == ("unicycle", 3.0)


def test_bad_values_from_python_are_refused():
    from fahpnav.sim.kinematics import Kinematics

    with pytest.raises(ScenarioError, match="substeps"):
        _scene().with_(substeps=0)
    with pytest.raises(ScenarioError, match="max_acceleration"):
        Kinematics("unicycle", max_acceleration=-1.0)


@pytest.mark.parametrize("kin, message", [
    ("tank", "robot.kinematics: unknown kinematics 'tank'"),  # set under robot: (defaults)
    ({"model": "unicycle", "max_acceleration": -1}, "max_acceleration: must be > 0"),
    ({"model": "unicycle", "max_accel": 1}, "did you mean 'max_acceleration'"),
])
def test_bad_kinematics_named(kin, message):
    with pytest.raises(ScenarioError, match=message.replace("[", r"\[").replace("]", r"\]")):
        _scene(kin)


class Sideways:
    """Test planner: every robot asks to move a full step at right angles to the x axis."""

    name = "sideways"

    def reset(self, scenario):
        self.step = scenario.steps()

    def plan(self, state, rng):
        return np.column_stack([np.zeros(len(self.step)), self.step])


def test_simulator_keeps_turn_rate_and_accelerations():
    s = _scene()
    k = s.robots[0].kinematics
    sim = Simulation(s, Sideways())
    sim.reset(0)
    heads, speeds, rates = [sim.headings[0]], [0.0], [0.0]
    for _ in range(12):
        sim.step()
        heads.append(sim.headings[0])
        speeds.append(sim.drive.v[0])
        rates.append(sim.drive.w[0])
    turn = np.abs(np.diff(np.unwrap(heads)))
    assert turn.max() <= k.max_angular_speed * s.dt + 1e-12
    assert np.abs(np.diff(speeds)).max() <= k.max_acceleration * s.dt + 1e-12
    assert np.abs(np.diff(rates)).max() <= k.max_angular_acceleration * s.dt + 1e-12
    assert heads[-1] == pytest.approx(math.pi / 2, abs=1e-6)  # it did turn to the move
    assert max(np.unwrap(heads)) <= math.pi / 2 + 1e-9  # and never past it (no overshoot)
    # at rest facing +x, a move at +90 deg gives no forward speed: it only turns at first
    assert speeds[1] == pytest.approx(0.0, abs=1e-9)


def test_chords_lie_on_the_exact_arc():
    # the arc of constant (v, w) from heading th0: x = v/w (sin(th0 + w t) - sin th0),
    # y = v/w (cos th0 - cos(th0 + w t)) -- the substep chords end on it
    v, w, th0, dt, m = 3.0, 1.2, 0.4, 0.25, 4
    p, th = np.zeros(2), th0
    for _ in range(m):
        p = p + arc_chord(np.array(v), np.array(w), np.array(th), dt / m)
        th += w * dt / m
    t = dt
    exact = [v / w * (math.sin(th0 + w * t) - math.sin(th0)),
             v / w * (math.cos(th0) - math.cos(th0 + w * t))]
    np.testing.assert_allclose(p, exact, rtol=1e-12)
    straight = arc_chord(np.array(v), np.array(0.0), np.array(th0), dt)
    np.testing.assert_allclose(straight, [v * dt * math.cos(th0), v * dt * math.sin(th0)])


def test_a_bent_path_is_checked_on_its_chords():
    # robot 0 goes (0, 0) -> (20, 20) -> (40, 0); robot 1 stands at (20, 30): the straight
    # line from start to end keeps 30 apart (no overlap), the path comes within 10
    s = _scene(robots=[{"start": [100, 50], "goal": [300, 50], "max_speed": 160},
                       {"start": [120, 80], "goal": [300, 150], "max_speed": 160}])
    path = np.array([[[100, 50], [120, 80]], [[120, 70], [120, 80]], [[140, 50], [120, 80]]],
                    float)
    active = np.array([True, False])
    straight = SafetyMonitor(s)
    straight.check(0, path[0], path[-1], active)
    assert not straight.collisions and straight.min_sep[0] == pytest.approx(30.0)
    bent = SafetyMonitor(s)
    bent.check_path(0, path, active)
    (event,) = bent.collisions
    assert event["depth"] == pytest.approx(10.0)  # 2 R - 10 apart
    assert event["t"] == pytest.approx(0.5 * s.dt)  # half-way through the cycle


def test_planner_predicts_what_the_simulator_does():
    s = _scene()
    sim = Simulation(s, Sideways())
    sim.reset(0)
    for _ in range(3):
        sim.step()  # under way: speed and turn rate not zero
    state = sim.observe()
    assert state.velocities is not None and state.turn_rates is not None
    cmd = np.array([[[0.0, 5.0]]])
    chord = Motion(s).chords(state, np.array([0]), cmd)
    hold = np.zeros((1, 1, 2))
    _, _, (_, cycle) = Motion(s).predict(state, np.array([0]), cmd)  # the game's chord
    before = sim.pos[0].copy()
    sim.step(cmd[:, 0])
    np.testing.assert_allclose(chord[0, 0], sim.pos[0] - before, atol=1e-9)
    np.testing.assert_allclose(cycle[0, 0], sim.pos[0] - before, atol=1e-9)
    # asked to hold from there on, the robot brakes to rest where the planner says
    state, before = sim.observe(), sim.pos[0].copy()
    _, _, (stopping, _) = Motion(s).predict(state, np.array([0]), hold)
    for _ in range(20):
        sim.step(hold[:, 0])
    assert sim.drive.v[0] == 0.0 and sim.drive.w[0] == 0.0
    np.testing.assert_allclose(stopping[0, 0], sim.pos[0] - before, atol=1e-9)


def test_mixed_fleet_velocities_are_true_for_both_kinds():
    s = from_dict({"world": {"bounds": [0, 0, 400, 200]}, "robot": {"radius": 10},
                   "robots": [{"start": [30, 50], "goal": [370, 50]},
                              {"start": [30, 150], "goal": [370, 150],
                               "kinematics": "unicycle"}]})
    sim = Simulation(s, Sideways())
    sim.reset(0)
    for _ in range(3):
        before = sim.pos.copy()
        sim.step()
    vel = sim.observe().velocities
    np.testing.assert_allclose(vel[0], (sim.pos[0] - before[0]) / s.dt)  # holonomic
    assert np.hypot(*vel[1]) == pytest.approx(sim.drive.v[1])            # unicycle


def test_a_unicycle_that_arrives_at_speed_brakes_within_its_limit():
    s = load_scenario("sim2-2").with_kinematics("unicycle")
    sim = Simulation(s, planner_for(s, "fahp-cgt"), noise=0.0)
    sim.reset(0)
    speeds = [sim.drive.v.copy()]
    while not sim.done:
        sim.step()
        speeds.append(sim.drive.v.copy())
    assert sim.result().arrived.all()
    dv = np.abs(np.diff(np.array(speeds), axis=0)).max()
    assert dv <= s.robots[0].kinematics.max_acceleration * s.dt + 1e-9
    assert not sim.drive.v.any()  # the run ends with every robot at rest


def test_holonomic_state_has_no_odometry_and_unicycle_ones_do():
    assert Simulation(_scene("holonomic"), Sideways()).reset(0).velocities is None
    st = Simulation(_scene(), Sideways()).reset(0)
    np.testing.assert_array_equal(st.velocities, [[0.0, 0.0]])  # at rest at the start


@pytest.mark.parametrize("planner", ["fahp-cgt", "orca", "hrvo"])
def test_every_planner_is_held_to_the_limits(planner):
    s = load_scenario("sim2-4").with_kinematics("unicycle")
    p = planner_for(s, planner)
    sim = Simulation(s, p)
    sim.reset(0)
    heads = [sim.headings.copy()]
    for _ in range(40):
        if sim.done:
            break
        sim.step()
        heads.append(sim.headings.copy())
    turn = np.abs(np.diff(np.unwrap(np.array(heads), axis=0), axis=0))
    wmax = s.robots[0].kinematics.max_angular_speed
    assert turn.max() <= wmax * s.dt + 1e-9


def _runs(name, **params):
    s = load_scenario(name).with_kinematics("unicycle")
    return [simulate(s, planner_for(s, "fahp-cgt", **params), seed=k, noise=0.03)
            for k in range(2)]


def test_planning_the_true_moves_keeps_a_unicycle_swap_safe():
    # measured on sim2-12 with unicycles, 3% noise, seeds 0-4 (docs/kinematics.md): aware,
    # all arrive, one pair overlapped 0.002 R once; ignore, 4 of 5 runs all home, 4
    # colliding pairs, up to 0.74 R deep (seeds 0 and 1 here: aware clean, ignore not)
    aware = _runs("sim2-12")
    assert all(r.arrived.all() for r in aware)
    deepest = max((c["depth"] for r in aware for c in r.collisions), default=0.0)
    assert deepest < 0.05 * aware[0].scenario.robots[0].radius
    ignore = _runs("sim2-12", kinematics="ignore")
    assert not all(r.arrived.all() for r in ignore)
    assert max(c["depth"] for r in ignore for c in r.collisions) > \
        0.1 * ignore[0].scenario.robots[0].radius


def test_single_robot_goes_round_obstacles_as_a_unicycle():
    s = load_scenario("sim1-safety").with_kinematics("unicycle")
    r = simulate(s, planner_for(s, "fahp"), seed=0, noise=0.0)
    assert r.arrived.all() and not r.obstacle_collisions


def test_cli_kinematics_option(capsys):
    assert cli.main(["run", "sim2-2", "--kinematics", "unicycle", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    (entry,) = res["kinematics"]["unicycle"]
    assert entry["robots"] == 2 and entry["limits"]["max_angular_speed"] == 1.5
    assert "holonomic" not in res["kinematics"]
    assert res["summary"]["arrived"] == 2
    assert cli.main(["run", "sim2-2", "--kinematics", "tank"]) == 2
    err = capsys.readouterr().err
    assert "--kinematics" in err and "tank" in err and "Traceback" not in err


def test_reproduce_shows_both_kinematics(tmp_path):
    from fahpnav.experiments.reproduce import reproduce

    table = reproduce(tmp_path / "r", seeds=1, progress=False, scenarios=["sim2-2"],
                      workers=1, kinematics=("holonomic", "unicycle"))
    assert "### Holonomic robots" in table and "### Unicycle robots" in table
    data = json.loads((tmp_path / "r" / "results.json").read_text())
    assert set(data["sim2-2"]["kinematics"]) == {"holonomic", "unicycle"}
    assert (tmp_path / "r" / "sim2-2-unicycle.png").exists()
    assert data["sim2-2"]["planners"] == data["sim2-2"]["kinematics"]["holonomic"]["planners"]


@pytest.mark.parametrize("scene, seed", [("circle", 1), ("doorway", 1)])
def test_the_game_keeps_turning_unicycles_apart_within_the_cycle(scene, seed):
    """Unicycles of a 16-robot circle and an 8-robot doorway (noise 3%): no pair overlaps.
    Before the game tested each unicycle's chord of the cycle besides the horizon's move
    (along the direction asked) and the stopping path (one interval, timed roughly), each
    of these runs had a colliding pair (docs/kinematics.md). Safety only: how many come
    through the doorway is measured, not asserted (docs/kinematics.md)."""
    from fahpnav.sim import generate, passages

    d = generate.circle(16) if scene == "circle" else passages.doorway(8)
    s = from_dict(d).with_kinematics("unicycle")
    r = simulate(s, planner_for(s, "fahp-cgt"), seed=seed, noise=0.03)
    assert not r.collisions and not r.obstacle_collisions
    if scene == "circle":
        assert r.arrived.all()
