"""`fahpnav run`, `validate`, `scenarios`: outputs, result.json contents, one-line errors."""

import json

import numpy as np
import pytest
import yaml

from fahpnav.io.scenarios import load_scenario
from fahpnav.planners import planner_for
from fahpnav.sim.scenario import from_dict

ROBOT_KEYS = {"id", "start", "goal", "arrived", "arrival_time", "path_length", "straight_line",
              "increase_pct", "min_clearance", "min_separation", "safety_score"}
SUMMARY_KEYS = {"robots", "arrived", "collisions", "obstacle_collisions", "min_separation",
                "mean_increase_pct", "makespan", "stuck", "steps", "wall_s"}


def test_run_writes_outputs_and_loadable_parameters(cli, tmp_path):
    out = tmp_path / "o"
    code, stdout, err = cli("run", "sim1-dist", "--out", str(out))
    assert code == 0, err
    assert "arrived 1/1" in stdout
    for f in ("result.json", "trajectories.csv", "trajectory.png"):
        assert (out / f).stat().st_size > 0
    r = json.loads((out / "result.json").read_text())
    assert {"scenario", "planner", "seed", "noise", "parameters"} <= set(r)
    assert ROBOT_KEYS <= set(r["robots"][0]) and SUMMARY_KEYS <= set(r["summary"])
    assert r["robots"][0]["arrived"] and r["summary"]["collisions"] == 0
    # parameters are a scenario file again, naming max_speed and dt
    p = r["parameters"]
    assert "max_speed" in p["robots"][0] and "dt" in p["sim"]
    again = from_dict(yaml.safe_load(json.dumps(p)))
    want = load_scenario("sim1-dist")
    assert again.with_(planner_params={}) == want.with_(planner_params={}, fahp_params={})
    # the planner's section echoes its whole resolved config: the same planner again
    assert p["planner"]["horizon" if "horizon" in p["planner"] else "goalward"] is not None
    assert planner_for(again).base.resolve(again) == planner_for(want).base.resolve(want)
    assert set(p["planner"]) == {"name", *planner_for(want).Config.keys()}
    lines = (out / "trajectories.csv").read_text().splitlines()
    assert lines[0] == "step,t,robot,x,y,heading" and len(lines) == r["summary"]["steps"] + 2
    # the heading column: the start's, then (a holonomic robot faces the way it moves) the
    # direction of each step it moved, from the positions of the same file
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert rows[0, 5] == pytest.approx(want.robots[0].heading, abs=1e-6)  # 6 decimals
    step = np.diff(rows[:, 3:5], axis=0)
    moved = np.hypot(*step.T) > 1e-6
    assert moved.sum() > 10
    np.testing.assert_allclose(rows[1:, 5][moved], np.arctan2(step[moved, 1], step[moved, 0]),
                               atol=1e-5)


def test_run_json_and_noise_override(cli):
    code, out, _ = cli("run", "sim1-safety", "--noise", "0", "--json")
    assert code == 0
    r = json.loads(out)
    assert r["noise"] == 0.0 and r["planner"] == "fahp"


def test_a_robot_that_starts_on_its_goal_is_home_with_spl_1(cli, tmp_path):
    # its straight line and its path are both 0: SPL (straight / max(path, straight)) was
    # 0 / 0, a NaN the JSON writer refused ("internal error", exit 1: a new user's trial);
    # its shortest path is the one it drove, so 1, and the other robot's 200 / 200 is 1
    f = tmp_path / "home.yaml"
    f.write_text(yaml.safe_dump({
        "name": "home", "world": {"bounds": [0, 0, 760, 620]}, "robot": {"radius": 20},
        "robots": [{"start": [70, 140], "goal": [70, 140]},
                   {"start": [300, 300], "goal": [500, 300]}]}))
    code, out, err = cli("run", str(f), "--json", "--out", str(tmp_path / "o"))
    assert code == 0 and "Warning" not in err, err
    r = json.loads(out)
    assert r["robots"][0]["arrived"] and r["robots"][0]["path_length"] == 0.0
    assert r["summary"]["spl"] == 1.0 and r["summary"]["arrived"] == 2


def test_a_robot_that_did_not_arrive_shows_no_increase(cli, tmp_path):
    # 2 s is 8 steps of a 620 px trip: nobody arrives, and a path stopped short is no
    # "increase" (it read -87.10%; a stuck robot's -35.69% misled a new user)
    code, out, err = cli("--quiet", "run", "sim2-2", "--set", "sim.time_limit=2", "--out",
                         str(tmp_path / "o"))
    assert code == 0, err
    rows = [line.split() for line in out.splitlines() if line.split()[:1] in (["0"], ["1"])]
    assert len(rows) == 2 and all(r[1] == "no" and r[5] == "-" for r in rows), out
    assert float(rows[0][3]) < float(rows[0][4])  # the path is shorter than the straight line
    assert "timed out [0, 1] (time limit 2 s)" in out.splitlines()[-2]  # the summary says why


def test_scenarios_lists_bundled(cli):
    code, out, _ = cli("scenarios")
    assert code == 0 and "sim1-dist" in out and "sim2-12" in out


def test_validate_ok(cli):
    code, out, err = cli("validate", "sim2-8")
    assert code == 0 and "8 robot(s)" in out and "warning" not in err


def test_validate_warns_of_a_goal_walled_in(cli, tmp_path):
    # robot 0's goal inside a closed box of four walls; robot 1's in the open. validate
    # said "ok" and the run drove 2,210 m before the stuck rule parked it (a new user's
    # trial): still ok (a test of the stuck rule is a fair scene), with a warning
    f = tmp_path / "walled.yaml"
    f.write_text(yaml.safe_dump({
        "name": "walled", "world": {"bounds": [0, 0, 760, 620], "obstacles": [
            {"rect": {"min": [500, 290], "max": [700, 310]}},
            {"rect": {"min": [500, 390], "max": [700, 410]}},
            {"rect": {"min": [500, 290], "max": [520, 410]}},
            {"rect": {"min": [680, 290], "max": [700, 410]}}]},
        "robot": {"radius": 20},
        "robots": [{"start": [100, 350], "goal": [600, 350]},
                   {"start": [100, 100], "goal": [300, 100]}]}))
    code, out, err = cli("validate", str(f))
    assert code == 0 and ": ok - 2 robot(s)" in out
    assert "warning" in err and "for robot 0 from start to goal" in err
    assert len(err.strip().splitlines()) == 1


def test_validate_warns_of_an_obstacle_off_the_map(cli, tmp_path):
    # a circle at (3000, 3000) on a 800 x 400 map was accepted without a word (a new
    # user's trial); one touching the map from outside is not warned of
    f = tmp_path / "off.yaml"
    f.write_text(yaml.safe_dump({
        "name": "off", "world": {"bounds": [0, 0, 800, 400], "obstacles": [
            {"circle": {"center": [3000, 3000], "radius": 30}},
            {"rect": {"min": [300, 100], "max": [340, 300]}},
            {"circle": {"center": [820, 200], "radius": 30}}]},
        "robot": {"radius": 20},
        "robots": [{"start": [60, 200], "goal": [740, 200]}]}))
    code, out, err = cli("validate", str(f))
    assert code == 0 and ": ok - 1 robot(s), 3 obstacle(s)" in out
    assert err.strip() == (f"fahpnav: warning: {f}: obstacle 0 of world.obstacles lies "
                           "wholly outside the world's bounds: no robot can meet it")


@pytest.mark.parametrize("args, needle", [
    (["run", "nonexistent.yaml"], "no such file"),
    (["run", "sim1-dist", "--planner", "magic"], "unknown planner 'magic'"),
    (["run", "sim1-dist", "--preference", "1,9,1/9;1/9,1,9;9,1/9,1"], "CR = "),
    (["run", "nosuch"], "unknown scenario 'nosuch'"),
    (["validate", "BAD"], "unknown key 'robts'; did you mean 'robots'?"),
    (["run", "sim2-2", "--seed", "-1"], "--seed: expected a non-negative integer, got '-1'"),
    (["run", "sim2-2", "--seed", "x"], "--seed: expected a non-negative integer, got 'x'"),
    (["run", "sim2-2", "--noise", "0.7"], "--noise: expected a number in [0, 0.5]"),
    (["run", "sim2-2", "--noise", "-0.1"], "--noise: expected a number in [0, 0.5]"),
    (["run", "sim2-2", "--noise", "nan"], "--noise: expected a number in [0, 0.5]"),
    (["run", "sim2-2", "--planner", "orca", "--rule", "nash-loss", "--preference", "safety"],
     "--rule: planner orca has no parameter 'rule'"),
    (["run", "sim2-2", "--planner", "orca", "--preference", "safety"],
     "--preference: planner orca has no parameter 'preference'"),
    (["run", "sim2-2", "--planner", "orca", "--set", "planner.horizon=3"],
     "--set planner.horizon: planner orca has no parameter 'horizon'"),
    # two options for one value: refused, not the last silently winning (a user's trial)
    (["run", "sim2-2", "--noise", "0", "--set", "noise.sigma=0.05"],
     "--set noise.sigma and --noise both set noise.sigma; give one"),
    (["run", "sim2-2", "--rule", "nash-loss", "--set", "planner.rule=utilitarian"],
     "--set planner.rule and --rule both set planner.rule; give one"),
    (["run", "sim2-2", "--set", "planner.horizon=6", "--set", "planner.horizon=8"],
     "--set planner.horizon is given twice"),
    (["run", "sim2-2", "--set", "fahp.spread=2", "--set", "planner.spread=1"],
     "--set planner.spread and --set fahp.spread both set planner.spread"),
    (["run", "sim2_2"], "did you mean 'sim2-2'?"),
    (["run", "sim2-2", "--planner", "orcaa"], "did you mean 'orca'?"),
    (["run", "sim2-2", "--set", "planner.horizn=6"], "has no parameter 'horizn'; did you mean "
     "'horizon'?"),
    (["run", "sim2-2", "--preference", "1,2;1/2,1"],
     "preference: expected a 3x3 matrix (distance, safety, rotation), got 2x2"),
    (["validate", "PREF2"], "fahp.preference: expected a 3x3 matrix"),
    (["run", "PREF2"], "fahp.preference: expected a 3x3 matrix"),
    (["validate", "RAYS"], "cannot start on this scenario: all robots must share the LiDAR"),
    (["run", "RAYS"], "cannot start on this scenario: all robots must share the LiDAR"),
    (["validate", "DUP"], "line 3, column 1: duplicate key 'robot' (first at line 2)"),
    (["run", "sim2-2", "--video", "avi"], "--video: invalid choice: 'avi'"),
    (["run", "sim2-2", "--gif", "--video", "mp4"], "--gif and --video mp4: choose one"),
    # a point without brackets reads as two values: say how to write one
    (["run", "sim2-2", "--set", "robots.0.goal=1,2"],
     "--set robots.0.goal: one value here, got 2 (a sweep takes several; write a point as "
     "[x, y])"),
    (["run", "sim2-2", "--set", "noise.sigma=2"], "noise.sigma: expected a number in [0, 0.5]"),
])
def test_bad_input_exit_2_one_line_no_files(cli, tmp_path, args, needle):
    bad = tmp_path / "bad.yaml"
    bad.write_text("world: {bounds: [0, 0, 10, 10]}\nrobts: []\n")
    scene = {"world": {"bounds": [0, 0, 400, 200]}, "robot": {"radius": 20},
             "robots": [{"start": [50, 100], "goal": [350, 100]},
                        {"start": [350, 40], "goal": [50, 40]}]}
    files = {"BAD": bad}
    for key, change in (("PREF2", {"fahp": {"preference": "1,2;1/2,1"}}),
                        ("RAYS", {"robots": [dict(scene["robots"][0], lidar={"rays": 7}),
                                             scene["robots"][1]]})):
        files[key] = tmp_path / f"{key}.yaml"
        files[key].write_text(yaml.safe_dump({**scene, **change}))
    files["DUP"] = tmp_path / "dup.yaml"
    files["DUP"].write_text("world: {bounds: [0, 0, 400, 200]}\nrobot: {radius: 20}\n"
                            "robot: {radius: 10}\n"
                            "robots: [{start: [50, 100], goal: [350, 100]}]\n")
    args = [str(files[a]) if a in files else a for a in args]
    out = tmp_path / "out"
    code, stdout, err = cli(*args, "--out", str(out)) if args[0] == "run" else cli(*args)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], err
    assert "Traceback" not in err and stdout == ""
    assert not out.exists() or not any(out.iterdir())


def test_gif_animation_marks_games(cli, tmp_path):
    out = tmp_path / "g"
    code, _, err = cli("run", "sim2-2", "--noise", "0", "--gif", "--out", str(out))
    assert code == 0, err
    from PIL import Image

    im = Image.open(out / "run.gif")
    assert im.n_frames > 10


def test_gif_needs_out(cli):
    code, out, err = cli("run", "sim2-2", "--gif")
    assert code == 2 and "--gif needs --out" in err and out == ""


def test_the_summary_line_starts_with_the_outcome(cli):
    # a new user read the same line for a success and for a run out of time
    code, out, _ = cli("run", "sim2-2", "--set", "sim.time_limit=5")
    assert code == 0 and out.splitlines()[-1].startswith("FAIL: arrived 0/2")
    assert "timed out [0, 1]" in out.splitlines()[-1]
    code, out, _ = cli("run", "sim2-2")
    assert code == 0 and out.splitlines()[-1].startswith("success: arrived 2/2")
