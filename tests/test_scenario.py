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
    # a default's bad value named as the key written, robot.<key> (not robots[0].<key>)
    (lambda d: d["robot"].update(radius=-1), "f.yaml: robot.radius: must be > 0"),
    (lambda d: d["robot"].update(max_speed=0), "f.yaml: robot.max_speed: must be > 0"),
    (lambda d: d["robot"].update(lidar={"range": 0}), "f.yaml: robot.lidar.range: must be > 0"),
    # ... also when each robot gives its own radius (the review: only checked with one)
    (lambda d: d.update(robot={"max_speed": 0}) or [r.update(radius=20) for r in d["robots"]],
     "f.yaml: robot.max_speed: must be > 0"),
    (lambda d: d["robot"].update(lidar={"rang": 5}), "did you mean 'range'?"),
    (lambda d: d["robots"][0].update(start=[300, 300]), "overlaps an obstacle"),
    (lambda d: d["robots"][0].update(goal=[900, 140]), "outside the bounds"),
    (lambda d: d["robots"][1].update(start=[80, 140]), "robots[0] and robots[1] overlap"),
    (lambda d: d["robots"][0].update(start="here"), "expected a point"),
    (lambda d: d["world"]["obstacles"].append({"circel": {}}), "did you mean 'circle'?"),
    (lambda d: d.update(fahp={"preference": "1,9,1/9;1/9,1,9;9,1/9,1"}), "CR = "),
    (lambda d: d.update(fahp={"preference": "1,2,4;0.3,1,1;1/4,1,1"}), "not reciprocal"),
    (lambda d: d.update(fahp={"preference": "speedy"}), "unknown preset 'speedy'"),
    (lambda d: d.update(planner={"name": "magic"}), "unknown planner 'magic'"),
    (lambda d: d.update(planner={"rule": "dictator"}), "planner.rule: unknown value 'dictator'"),
    (lambda d: d.update(planner={"horizn": 6}), "unknown key 'horizn'; did you mean 'horizon'"),
    (lambda d: d.update(planner={"horizon": 0}), "planner.horizon: must be >= 1, got 0"),
    (lambda d: d.update(planner={"profile": "papr"}), "did you mean 'paper'"),
    (lambda d: d.update(planner={"d_min": 30}), "below two robot radii"),
    # the range the user set is named: the LiDAR's, not the interaction range it defaults
    # to (a new user's trial: --set robot.lidar.range=0.001 named interaction_range)
    (lambda d: d.update(robot={**d.get("robot", {}), "lidar": {"range": 1.0}}),
     "the LiDAR range 1 (planner.interaction_range's default) is below 2 x step + d_min"),
    (lambda d: d.update(planner={"interaction_range": 5}),
     "planner.interaction_range 5 is below 2 x step + d_min"),
    (lambda d: d.update(planner={"name": "orca", "horizon": 6}),
     "planner 'orca' takes no 'horizon'"),
    (lambda d: d.update(noise={"sigma": -0.1}), "noise.sigma: expected a number in [0, 0.5]"),
    # above 0.5 the noise is the signal (at 2 a run asked for 24 GB): refused as --noise is
    (lambda d: d.update(noise={"sigma": 2}), "noise.sigma: expected a number in [0, 0.5] (0: "
     "the exact run; 0.03: the paper's 3%), got 2"),
    (lambda d: d.update(fahp={"preference": "1,2;1/2,1"}),
     "fahp.preference: expected a 3x3 matrix (distance, safety, rotation), got 2x2"),
    (lambda d: d.update(fahp={"preference": [[1, 2, 2, 2], [0.5, 1, 1, 1], [0.5, 1, 1, 1],
                                             [0.5, 1, 1, 1]]}), "got 4x4"),
    # two goals closer than the two radii: the first home blocks the other
    (lambda d: d["robots"][1].update(goal=[690, 160]),
     "robots[0] and robots[1] have goals [690.0, 140.0] and [690.0, 160.0] closer than"),
    # a robot parked on its own goal, which is another robot's goal too
    (lambda d: d["robots"].append({"start": [400, 560], "goal": [400, 560]})
     or d["robots"][0].update(goal=[420, 560]),
     "robots[2] starts on its own goal [400.0, 560.0] and on robots[0]'s goal"),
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


def test_a_swap_is_not_a_blocked_goal():
    # the paper's Sim II: robot i's goal is robot j's start, and j drives away
    d = _d()
    assert d["robots"][0]["goal"] == d["robots"][1]["start"]
    parse_scenario(d, "f.yaml")
    # a parked robot away from every other goal is fine too
    d["robots"].append({"start": [400, 560], "goal": [400, 560]})
    assert parse_scenario(d, "f.yaml").n == 3


@pytest.mark.parametrize("name", ["sim1-dist", "sim1-safety", "sim2-2", "sim2-4", "sim2-8",
                                  "sim2-12", "sim3-1", "sim3-2", "sim3-3"])
def test_bundled_scenarios_pass_the_blocked_goal_rules(name):
    load_scenario(name)


# --------------------------------------------------------------------------- YAML


def _write(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("text, needle", [
    (MINIMAL + "robot: {radius: 10}\n", "line 13, column 1: duplicate key 'robot' (first at "
     "line 9)"),
    (MINIMAL.replace("{start: [70, 140], goal: [690, 140]}",
                     "{start: [70, 140], goal: [690, 140], goal: [600, 140]}"),
     "duplicate key 'goal'"),
    ("base: &b {radius: 20}\nrobot: *b\n", "anchors and aliases are not allowed"),
    ("base: &b {radius: 20}\nrobot: {<<: *b}\n", "anchors and aliases are not allowed"),
])
def test_yaml_duplicate_keys_and_aliases_are_refused(tmp_path, text, needle):
    with pytest.raises(ScenarioError) as exc:
        load_scenario(_write(tmp_path, text))
    assert needle in str(exc.value) and str(exc.value).count("\n") == 0


def test_billion_laughs_fails_fast_in_one_line(tmp_path, cli):
    import time

    rows = ["a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for k in "bcdefghi":
        prev = chr(ord(k) - 1)
        rows.append(f"{k}: &{k} [" + ", ".join([f"*{prev}"] * 9) + "]")
    text = "\n".join(rows) + "\n"
    assert len(text) < 1024  # 9^9 = 387 million 'lol's once expanded
    p = _write(tmp_path, text)
    t0 = time.perf_counter()
    with pytest.raises(ScenarioError, match="anchors and aliases are not allowed"):
        load_scenario(p)
    assert time.perf_counter() - t0 < 0.5
    code, out, err = cli("validate", str(p))
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1


def test_a_file_over_the_size_cap_is_refused_before_reading(tmp_path, monkeypatch):
    from fahpnav.io import scenarios

    p = _write(tmp_path, MINIMAL)
    monkeypatch.setattr(scenarios, "MAX_YAML_BYTES", 100)
    with pytest.raises(ScenarioError, match="over the 0 MB limit"):
        load_scenario(p)
    with pytest.raises(ScenarioError, match="limit for a scenario file"):
        scenarios.read_yaml(MINIMAL, "text")


def test_a_scenario_read_from_standard_input(tmp_path):
    # `fahpnav generate ... | fahpnav validate -` (or run /dev/stdin): a new user's trial
    # got "unknown scenario '-'" and "/dev/stdin: no such file"
    import subprocess
    import sys

    text = (tmp_path / "s.yaml")
    text.write_text(MINIMAL)

    def fahpnav(*args, stdin):
        return subprocess.run([sys.executable, "-m", "fahpnav.cli", *args], input=stdin,
                              capture_output=True, timeout=600)

    p = fahpnav("validate", "-", stdin=text.read_bytes())
    assert p.returncode == 0 and p.stdout.decode().startswith("-: ok"), p.stderr
    p = fahpnav("validate", "/dev/stdin", stdin=text.read_bytes())
    assert p.returncode == 0, p.stderr
    p = fahpnav("validate", "-", stdin=b"robts: 1\n")
    assert p.returncode == 2 and p.stderr.decode().count("\n") == 1
    assert "-: unknown key 'robts'" in p.stderr.decode()
    p = fahpnav("validate", "-", stdin=b"\xff\xfe\x00")
    assert p.returncode == 2 and "not a text file" in p.stderr.decode()


def test_a_closed_standard_input_is_one_line(monkeypatch):
    import sys

    from fahpnav.io.scenarios import scenario_mapping

    monkeypatch.setattr(sys, "stdin", None)  # what Python sets when fd 0 is closed (<&-)
    with pytest.raises(ScenarioError, match="standard input is closed"):
        scenario_mapping("-")


def test_a_binary_file_is_one_line(tmp_path):
    p = tmp_path / "b.yaml"
    p.write_bytes(b"\xff\xfe\x00robots")
    with pytest.raises(ScenarioError, match="not a text file"):
        load_scenario(p)


def test_strict_loader_reads_what_safe_load_reads():
    from fahpnav.io.scenarios import read_yaml, scenario_yaml
    from fahpnav.sim import generate

    for d in (generate.warehouse(300, seed=2), generate.random_swap(50, 10, seed=1)):
        text = scenario_yaml(d, header="a comment")
        assert read_yaml(text, "gen") == yaml.safe_load(text)
