"""Scenario files: the minimal example of issue 3, defaults, round trip, validation errors."""

import math

import pytest
import yaml

from fahpnav.io.scenarios import load_scenario, parse_scenario
from fahpnav.planners import planner_for
from fahpnav.sim.scenario import ScenarioError, from_dict, to_dict

MINIMAL = """
name: example
world:
  bounds: [0, 0, 760, 620]          # xmin, ymin, xmax, ymax
  obstacles:
    - circle: {center: [300, 300], radius: 40}
    - rect: {min: [500, 100], max: [560, 250]}
    - polygon: [[100, 400], [180, 420], [140, 500]]
robot: {radius: 20}                 # defaults for every robot
robots:
  - {start: [70, 140], goal: [690, 140]}
  - {start: [690, 140], goal: [70, 140]}
"""


def _d(text=MINIMAL):
    return yaml.safe_load(text)


def test_minimal_file_and_radius_scaled_defaults():
    s = from_dict(_d())
    assert s.n == 2 and len(s.world.obstacles) == 3
    r = s.robots[0]
    assert r.max_speed == 40.0 and r.lidar.range == 200.0 and r.lidar.rays == 13
    assert r.lidar.fov == pytest.approx(math.pi)
    assert s.noise == 0.0  # a silent file runs exact
    cfg = planner_for(s).base.resolve(s)  # the planner's scale defaults
    assert cfg.d_min == pytest.approx(42.0) and cfg.interaction_range == 200.0
    assert s.steps().tolist() == [10.0, 10.0]
    assert s.robots[1].heading == pytest.approx(math.pi)  # faces its goal


def test_defaults_scale_with_radius():
    d = _d()
    d["world"] = {"bounds": [0, 0, 76, 62]}
    d["robot"] = {"radius": 2.0}
    d["robots"] = [{"start": [7, 14], "goal": [69, 14]}]
    s = from_dict(d)
    assert s.robots[0].lidar.range == 20.0 and s.steps()[0] == 1.0


def test_round_trip_is_identical():
    s = from_dict(_d())
    again = from_dict(yaml.safe_load(yaml.safe_dump(to_dict(s))))
    assert again == s


@pytest.mark.parametrize("mutate, needle", [
    (lambda d: d.update(robts=[]), "unknown key 'robts'; did you mean 'robots'?"),
    (lambda d: d["robot"].update(radius=-1), "radius: must be > 0"),
    (lambda d: d["robot"].update(max_speed=0), "max_speed: must be > 0"),
    (lambda d: d["robot"].update(lidar={"range": 0}), "lidar.range: must be > 0"),
    (lambda d: d["robot"].update(lidar={"rang": 5}), "did you mean 'range'?"),
    (lambda d: d["robots"][0].update(start=[300, 300]), "overlaps an obstacle"),
    (lambda d: d["robots"][0].update(goal=[900, 140]), "outside the bounds"),
    (lambda d: d["robots"][1].update(start=[80, 140]), "robots[0] and robots[1] overlap"),
    (lambda d: d["robots"][0].update(start="here"), "expected a point"),
    (lambda d: d["world"]["obstacles"].append({"circel": {}}), "did you mean 'circle'?"),
    (lambda d: d.update(fahp={"preference": "1,9,1/9;1/9,1,9;9,1/9,1"}), "CR = "),
    (lambda d: d.update(fahp={"preference": "1,2;0.3,1"}), "not reciprocal"),
    (lambda d: d.update(fahp={"preference": "speedy"}), "unknown preset 'speedy'"),
    (lambda d: d.update(planner={"name": "magic"}), "unknown planner 'magic'"),
    (lambda d: d.update(planner={"rule": "dictator"}), "planner.rule: unknown value 'dictator'"),
    (lambda d: d.update(planner={"horizn": 6}), "unknown key 'horizn'; did you mean 'horizon'"),
    (lambda d: d.update(planner={"horizon": 0}), "planner.horizon: must be >= 1, got 0"),
    (lambda d: d.update(planner={"profile": "papr"}), "did you mean 'paper'"),
    (lambda d: d.update(planner={"d_min": 30}), "below two robot radii"),
    (lambda d: d.update(planner={"name": "orca", "horizon": 6}), "unknown key 'horizon'"),
    (lambda d: d.update(noise={"sigma": -0.1}), "noise.sigma: must be >= 0"),
])
def test_validation_errors_name_the_problem(mutate, needle):
    d = _d()
    mutate(d)
    with pytest.raises(ScenarioError, match=None) as exc:
        parse_scenario(d, "f.yaml")  # the structure (from_dict), then the planner's name
    assert needle in str(exc.value)
    assert str(exc.value).startswith("f.yaml")


def test_yaml_syntax_error_gives_line(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("name: x\nworld: {bounds: [0, 0, 1, 1]\nrobots: []\n")
    with pytest.raises(ScenarioError, match=r"YAML syntax error at line \d+"):
        load_scenario(p)


def test_unknown_scenario_name_lists_bundled():
    with pytest.raises(ScenarioError, match="unknown scenario 'sim9'.*sim1-dist"):
        load_scenario("sim9")


def test_missing_file():
    with pytest.raises(ScenarioError, match="no such file"):
        load_scenario("nope/missing.yaml")


@pytest.mark.parametrize("name", ["sim1-dist", "sim1-safety", "sim2-2", "sim2-4", "sim2-8",
                                  "sim2-12"])
def test_bundled_scenarios_load_with_paper_noise(name):
    s = load_scenario(name)
    assert s.noise == 0.03  # the paper's 3% (section 5)
