"""`fahpnav compare` and `fahpnav.compare`: rows per planner, failures as rows, files, errors."""

import importlib.util
import json
import sys

import pytest

import fahpnav
from fahpnav.experiments.compare import compare, markdown_table, parse_planners, write_compare
from fahpnav.io.scenarios import load_scenario
from fahpnav.planners import PLANNERS

needs_pyrvo = pytest.mark.skipif(importlib.util.find_spec("pyrvo") is None,
                                 reason="pyrvo not installed")


@needs_pyrvo
def test_cli_compare_writes_three_files(cli, tmp_path):
    out = tmp_path / "cmp"
    code, stdout, err = cli("compare", "sim2-2", "--planners", "fahp-cgt,orca,fahp",
                            "--seeds", "1", "--out", str(out))
    assert code == 0, err
    for f in ("compare.json", "compare.md", "compare.png"):
        assert (out / f).stat().st_size > 0
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary left
    d = json.loads((out / "compare.json").read_text())
    assert d["scenario"] == "sim2-2" and d["seeds"] == 1 and d["noise"] == 0.03
    rows = {r["planner"]: r for r in d["planners"]}
    assert list(rows) == ["fahp-cgt", "orca", "fahp"]
    for name in ("fahp-cgt", "orca"):
        r = rows[name]
        assert r["status"] == "ok" and r["runs"] == 2 and len(r["seeds"]) == 1
        assert r["success_rate"] == 1.0 and r["collisions"] == 0
        assert r["exact"]["arrived"] == 2 and r["us_per_robot_step"] > 0
        assert r["increase_pct_seeds"]["n"] == 1
    assert (out / "compare.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    md = (out / "compare.md").read_text()
    for name in rows:
        assert f"| {name} |" in md and f"| {name} |" in stdout
    assert "lengths in px, times in s" in md.splitlines()[2]  # the table states its units


@pytest.mark.parametrize("args, needle", [
    (["--planners", "fahp,magic"], "unknown planner 'magic'; choose from fahp, fahp-cgt, orca"),
    (["--planners", "fahp,fahp"], "listed twice"),
    (["--seeds", "0"], "--seeds: expected an integer >= 1, got '0'"),
    (["--seeds", "-3"], "--seeds: expected an integer >= 1, got '-3'"),
    (["--seeds", "two"], "--seeds: expected an integer >= 1, got 'two'"),
    (["--video", "webm"], "--video: invalid choice: 'webm'"),
    (["--video"], "--video needs --out"),
    # a planner parameter none of the planners compared takes: refused, as run and sweep
    # refuse it (it ran as if not given: a new user's trial)
    (["--planners", "orca,hrvo", "--set", "planner.rule=nash-loss"],
     "--set planner.rule: none of the planners compared (orca, hrvo) takes 'rule' (a "
     "parameter of fahp-cgt)"),
    (["--planners", "orca", "--set", "fahp.method=buckley"], "takes 'method'"),
])
def test_cli_compare_usage_errors(cli, args, needle):
    code, out, err = cli("compare", "sim2-2", *args)
    assert code == 2 and out == ""
    assert needle in err and len(err.strip().splitlines()) == 1, err


def test_cli_compare_unwritable_out(cli, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, _, err = cli("compare", "sim2-2", "--seeds", "1", "--out", str(blocker / "sub"))
    assert code == 2 and "cannot create output directory" in err
    assert len(err.strip().splitlines()) == 1


def test_parse_planners():
    assert parse_planners(" fahp-cgt, orca ") == ["fahp-cgt", "orca"]
    with pytest.raises(ValueError, match="no planner given"):
        parse_planners(" , ")


def test_failing_planner_is_a_row_not_a_crash(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "pyrvo", None)  # ORCA cannot import pyrvo
    c = compare(load_scenario("sim2-2"), ["orca", "fahp-cgt"], seeds=1)
    orca, cgt = c.rows
    assert orca["status"] == "failed" and "needs pyrvo" in orca["reason"]
    assert cgt["status"] == "ok" and cgt["success_rate"] == 1.0
    table = markdown_table(c)
    assert "| orca | failed: the orca planner needs pyrvo" in table
    write_compare(c, tmp_path)  # the figure has the one planner that ran
    d = json.loads((tmp_path / "compare.json").read_text())
    assert [r["status"] for r in d["planners"]] == ["failed", "ok"]
    assert (tmp_path / "compare.png").stat().st_size > 0


def test_compare_counts_failures_and_collisions(monkeypatch):
    class Blind:  # drives straight through the other robot
        name = "blind"

        def reset(self, s):
            self.g = s.goals()

        def plan(self, state, rng):
            return self.g - state.est

    monkeypatch.setitem(PLANNERS, "blind", Blind)
    c = compare(load_scenario("sim2-2"), ["blind"], seeds=2)
    r = c.rows[0]
    assert r["runs"] == 3 and r["success_rate"] == 0.0
    assert r["collisions"] == 3 and r["deepest_overlap"] > 30
    assert r["min_separation"] < 10
    table = markdown_table(c)
    assert "| blind | 0/3 (0%) | 0.000 +- 0.000 (0.000) | 3 + 0 |" in table  # nobody clean


def test_a_failed_panel_says_what_failed():
    # a compare.png title said only "hrvo: FAIL" (a new user's trial)
    from fahpnav.experiments.compare import panel_title

    home = fahpnav.run("sim2-2", noise=0.0)
    late = fahpnav.run(fahpnav.load_scenario("sim2-2").with_(time_limit=2.0), noise=0.0)
    jam = fahpnav.run("sim2-8", planner="fahp", noise=0.0)  # FAHP alone: robots overlap
    assert panel_title(home).startswith("success, path +")
    assert panel_title(late) == "FAIL: 2 timed out, 0/2 arrived"  # it said only FAIL
    pairs = jam.summary()["collisions"]
    assert pairs > 1 and panel_title(jam).startswith(f"FAIL: {pairs} colliding pairs, ")


@pytest.fixture
def orca_scene(tmp_path):
    """sim2-2 with ORCA as its own planner: a scenario whose planner takes no FAHP key."""
    import yaml

    d = load_scenario("sim2-2").to_dict()
    d["planner"] = {"name": "orca"}
    d.pop("fahp", None)
    path = tmp_path / "orca2.yaml"
    path.write_text(yaml.safe_dump(d))
    return path


@needs_pyrvo
def test_cli_compare_gives_a_key_the_scenarios_planner_lacks_to_those_that_take_it(
        cli, orca_scene, tmp_path):
    """``--set planner.rule`` on a scenario whose own planner (ORCA) has no rule: fahp-cgt
    runs with it, ORCA without (it was refused because ORCA lacks it); each row's config is
    echoed in compare.json."""
    out = tmp_path / "cmp"
    code, _, err = cli("compare", str(orca_scene), "--planners", "orca,fahp-cgt", "--seeds",
                       "1", "--set", "planner.rule=nash-loss", "--set",
                       "fahp.preference=safety", "--out", str(out), "--quiet")
    assert code == 0, err
    rows = {r["planner"]: r for r in json.loads((out / "compare.json").read_text())["planners"]}
    cgt, orca = rows["fahp-cgt"]["config"], rows["orca"]["config"]
    assert cgt["rule"] == "nash-loss" and cgt["preference"] == "safety"
    assert "rule" not in orca and "preference" not in orca and orca["route"] == "geodesic"
    assert rows["fahp-cgt"]["status"] == rows["orca"]["status"] == "ok"


@pytest.mark.parametrize("sets, needle", [
    (["planner.rule=bogus"], "fahp-cgt: planner.rule: unknown value 'bogus'"),
    # d_min goes to ORCA in the file and on to fahp-cgt, which refuses it at start-up: a
    # line before any run, not a failed row after the others ran
    (["planner.d_min=1"], "fahp-cgt: planner.d_min 1 is below two robot radii 40"),
    (["fahp.preference=dist", "planner.preference=safety"],
     "--set planner.preference and --set fahp.preference both set planner.preference; give "
     "one"),
    # fahp.K only for the fahp: section's keys, whatever the scenario's planner (a review:
    # fahp.rule ran on an ORCA scenario and was refused on a fahp-cgt one)
    (["fahp.rule=nash-loss"], "fahp: unknown key 'rule'"),
])
def test_cli_compare_refuses_a_value_a_compared_planner_refuses(cli, orca_scene, sets, needle):
    args = [a for s in sets for a in ("--set", s)]
    code, out, err = cli("compare", str(orca_scene), "--planners", "orca,fahp-cgt", *args)
    assert code == 2 and out == ""
    assert needle in err and len(err.strip().splitlines()) == 1, err


def test_a_key_read_in_different_units_gets_a_note(capsys):
    """``--set planner.horizon=6`` is 6 cycles to fahp-cgt and 6 R to HRVO (a new user's
    trial: no word of it); a key read alike, or by one planner only, gets none."""
    from fahpnav.cli.options import note_units
    from fahpnav.planners.registry import planner_keys

    assert "horizon" in planner_keys("fahp-cgt") and "horizon" in planner_keys("hrvo")
    note_units(["fahp-cgt", "orca", "hrvo"], ["planner.horizon", "planner.d_min",
                                               "planner.rule", "sim.dt"])
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["fahpnav: note: --set planner.horizon: the planners read it differently: "
                   "fahp-cgt in cycles, hrvo in R"]


def test_compare_on_a_scene_without_noise_says_its_seeds_repeat_the_exact_run(cli):
    # "3 noise seed(s) (sigma 0)" and +- 0.00 read as replicates (a new user's trial)
    code, _, err = cli("compare", "sim2-2", "--planners", "fahp-cgt", "--seeds", "1",
                       "--set", "noise.sigma=0", "--quiet")
    assert code == 0 and "has no noise (noise.sigma 0): its --seeds runs repeat" in err
    code, _, err = cli("compare", "sim2-2", "--planners", "fahp-cgt", "--seeds", "1",
                       "--quiet")
    assert code == 0 and "has no noise" not in err
