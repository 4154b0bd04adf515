"""`fahpnav sweep` and `plot-sweep`: the grid, durable rows, resume after a kill, failed runs,
the same rows on every executor and worker count, and one-line errors."""

import os
import signal
import subprocess
import sys
import time
from importlib import resources

import numpy as np
import pyarrow.parquet as pq
import pytest

from fahpnav import cli
from fahpnav.experiments.executors import LocalPool
from fahpnav.experiments.metrics import aggregate
from fahpnav.experiments.sweep import (
    TIMING,
    SweepError,
    apply_override,
    expand,
    parse_set,
    run_sweep,
)
from fahpnav.io.scenarios import scenario_mapping
from fahpnav.io.sweep_store import SweepStopped, read_rows
from fahpnav.sim.scenario import ScenarioError

RULES = ("planner.rule", ["utilitarian", "nash-loss"])


def _specs(seeds=3, sets=(RULES,), scenario="sim2-2"):
    return expand([(scenario, scenario_mapping(scenario)[0])], list(sets), seeds)


def _strip(rows):
    """Rows without the measured times: what must be equal bit for bit."""
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted sweep, in this process (workers=1)."""
    out = tmp_path_factory.mktemp("ref") / "sweep"
    run_sweep(_specs(), out, workers=1, progress=False)
    return out, read_rows(out)[0]


# --------------------------------------------------------------------------- pure parts


def test_parse_set_reads_numbers_words_and_yaml():
    assert parse_set("fahp.spread=0.5,1,2") == ("fahp.spread", [0.5, 1, 2])
    assert parse_set("planner.rule=nash-loss, utilitarian") == \
        ("planner.rule", ["nash-loss", "utilitarian"])
    assert parse_set("noise.sigma=0,3e-2") == ("noise.sigma", [0, 0.03])
    key, vals = parse_set("fahp.preference=dist,'1,2,4;1/2,1,1;1/4,1,1',[[1,2],[0.5,1]]")
    assert vals == ["dist", "1,2,4;1/2,1,1;1/4,1,1", [[1, 2], [0.5, 1]]]
    # a bare matrix as rows, --preference's form, is one value (it read as seven, and was
    # refused: "the value 1 is listed twice")
    assert parse_set("fahp.preference=1,2,4;1/2,1,1;1/4,1,1") == \
        ("fahp.preference", ["1,2,4;1/2,1,1;1/4,1,1"])
    assert parse_set("robots.0.goal=[100,100]") == ("robots.0.goal", [[100, 100]])
    assert parse_set("name=2020-01-01") == ("name", ["2020-01-01"])  # not a YAML date


@pytest.mark.parametrize("text, needle", [
    ("fahp.spread", "expected key=value"),
    ("=1,2", "expected key=value"),
    ("fahp.spread=1,,2", "empty value"),
    ("fahp.spread=1,1.0", "listed twice"),
    ("fahp.preference=[[1,2]", "unbalanced"),
    ("planner.name=fahp", "--planners"),
    ("seed=1,2", "not a scenario parameter"),
    ("fahp spread=1", "dotted name"),
])
def test_parse_set_rejects(text, needle):
    with pytest.raises(ValueError, match=needle):
        parse_set(text)


def test_apply_override_dotted_indexed_and_robot_wide():
    d = {"robot": {"radius": 20}, "robots": [{"start": [0, 0], "goal": [1, 1]},
                                             {"start": [5, 5], "goal": [2, 2], "radius": 10}]}
    r = apply_override(d, "robot.radius", 30)
    assert r["robot"]["radius"] == 30 and r["robots"][1]["radius"] == 30  # every robot
    assert "radius" not in r["robots"][0] and d["robots"][1]["radius"] == 10  # copy
    assert apply_override(d, "robots.1.goal", [9, 9])["robots"][1]["goal"] == [9, 9]
    assert apply_override(d, "fahp.spread", 2)["fahp"] == {"spread": 2}  # new section
    with pytest.raises(ScenarioError, match="not an index"):
        apply_override(d, "robots.7.goal", [0, 0])
    with pytest.raises(ScenarioError, match="not a section"):
        apply_override(d, "robot.radius.x", 1)


def test_expand_order_identity_and_validation():
    specs = _specs(seeds=2, sets=[RULES, ("fahp.spread", [0.5, 2])])
    assert len(specs) == 2 * 2 * 2
    assert [(dict(s.params)["planner.rule"], dict(s.params)["fahp.spread"], s.seed)
            for s in specs[:3]] == [("utilitarian", 0.5, 0), ("utilitarian", 0.5, 1),
                                    ("utilitarian", 2, 0)]
    assert specs[0].content["planner"]["rule"] == "utilitarian"
    assert specs[2].content["fahp"]["spread"] == 2.0
    ids = [s.run_id for s in specs]
    assert len(set(ids)) == len(ids) and ids == [s.run_id for s in _specs(
        seeds=2, sets=[RULES, ("fahp.spread", [0.5, 2])])]
    with pytest.raises(ScenarioError, match="did you mean 'rule'"):
        _specs(sets=[("planner.rul", ["nash-loss"])])
    with pytest.raises(ScenarioError, match="fahp.spread: expected a number"):
        _specs(sets=[("fahp.spread", ["wide"])])


def test_planner_keys_go_only_to_the_planners_that_take_them():
    # README's grid: ORCA has no arbitration rule and no FAHP step: it runs once per
    # scenario and seed, its rows None for both keys; fahp-cgt gets every value
    sets = [RULES, ("fahp.method", ["crisp", "buckley"]), ("noise.sigma", [0.0, 0.03])]
    specs = expand([("sim2-2", scenario_mapping("sim2-2")[0])], sets, 2, ["fahp-cgt", "orca"])
    cgt = [s for s in specs if s.planner == "fahp-cgt"]
    orca = [s for s in specs if s.planner == "orca"]
    assert len(cgt) == 2 * 2 * 2 * 2 and len(orca) == 2 * 2  # sigma reaches both
    assert {dict(s.params)["planner.rule"] for s in cgt} == {"utilitarian", "nash-loss"}
    for s in orca:
        p = dict(s.params)
        assert p["planner.rule"] is None and p["fahp.method"] is None
        assert "rule" not in s.content["planner"] and s.content["noise"]["sigma"] == \
            p["noise.sigma"]
    assert len({s.run_id for s in specs}) == len(specs)
    # so too over scenario files of different planners (no --planners)
    mine = scenario_mapping("sim2-2")[0]
    two = [("a", mine), ("b", apply_override(mine, "planner.name", "orca"))]
    specs = expand(two, [("fahp.spread", [0.5, 2.0])], 1)
    assert [(s.scenario, dict(s.params)["fahp.spread"]) for s in specs] == [
        ("a", 0.5), ("a", 2.0), ("b", None)]
    # plot-sweep's x axis: the rows without the key have no x; the axis stays numeric
    from fahpnav.experiments.metrics import series

    rows = [{"status": "ok", "fahp.spread": x, "y": y, "planner": p} for x, y, p in
            ((2.0, 1.0, "fahp-cgt"), (0.5, 3.0, "fahp-cgt"), (None, 5.0, "orca"))]
    ((_, xs, means, _, _),) = series(rows, "fahp.spread", "y")
    assert xs == [0.5, 2.0] and means == [3.0, 1.0]
    # a key no planner of the sweep takes is still refused, naming the planner
    with pytest.raises(ScenarioError, match="planner 'orca' takes no 'rule'"):
        expand([("sim2-2", scenario_mapping("sim2-2")[0])], [RULES], 1, ["orca"])


def test_aggregate_by_hand():
    rows = [{"p": 1, "status": "ok", "m": 1.0}, {"p": 1, "status": "ok", "m": 3.0},
            {"p": 1, "status": "ok", "m": None}, {"p": 1, "status": "failed", "m": None},
            {"p": 2, "status": "ok", "m": 5.0}]
    a = aggregate(rows, ["p"], metrics=("m",))
    assert a[0] == {"p": 1, "metric": "m", "runs": 4, "failed": 1, "n": 2, "mean": 2.0,
                    "std": 1.0, "min": 1.0, "max": 3.0}
    assert a[1]["n"] == 1 and a[1]["std"] == 0.0 and a[1]["runs"] == 1


# --------------------------------------------------------------------------- executors


def test_same_rows_for_one_and_two_workers(reference, tmp_path):
    ref_out, ref_rows = reference
    run_sweep(_specs(), tmp_path / "w2", workers=2, progress=False)
    rows = read_rows(tmp_path / "w2")[0]
    assert len(rows) == 6 and all(r["status"] == "ok" for r in rows)
    assert _strip(rows) == _strip(ref_rows)
    assert (tmp_path / "w2" / "aggregate.csv").read_bytes() == \
        (ref_out / "aggregate.csv").read_bytes()
    # the noise seeds really differ, so equality is not a constant
    assert len({r["mean_path_length"] for r in rows}) > 2


def test_same_rows_on_ray(reference, tmp_path):
    ray = pytest.importorskip("ray", reason="ray is not installed (pip install fahpnav[ray])")
    ref_out, ref_rows = reference
    ray.init(num_cpus=2, include_dashboard=False, logging_level="WARNING")
    try:
        run_sweep(_specs(), tmp_path / "ray", executor="ray", progress=False)
    finally:
        ray.shutdown()
    assert _strip(read_rows(tmp_path / "ray")[0]) == _strip(ref_rows)
    assert (tmp_path / "ray" / "aggregate.csv").read_bytes() == \
        (ref_out / "aggregate.csv").read_bytes()


def test_ray_missing_is_one_clear_error(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    with pytest.raises(SweepError, match=r"pip install 'fahpnav\[ray\]'"):
        run_sweep(_specs(seeds=1), tmp_path / "o", executor="ray", progress=False)


def _die(_):
    os._exit(3)


def test_killed_worker_stops_the_pool_with_resume_hint():
    with pytest.raises(SweepStopped, match="worker process died.*--resume"):  # noqa: SIM117
        with LocalPool(2) as pool:
            list(pool.map_unordered(_die, range(4)))


# --------------------------------------------------------------------------- durability


def _sweep_cmd(out, *extra):
    return [sys.executable, "-m", "fahpnav.cli", "sweep", "sim2-2", "--set",
            "planner.rule=utilitarian,nash-loss", *extra, "--out", str(out)]


def _start_and_stop(out, sig, seeds=10, parts=3):
    """Start a real sweep subprocess, wait until ``parts`` runs are on disk, send ``sig``
    (to the whole process group: the workers too)."""
    p = subprocess.Popen(_sweep_cmd(out, "--seeds", str(seeds), "--workers", "2"),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    deadline = time.monotonic() + 60
    while len(list((out / "parts").glob("*.parquet"))) < parts:
        assert p.poll() is None and time.monotonic() < deadline, p.communicate()[1]
        time.sleep(0.01)
    os.killpg(p.pid, sig) if sig == signal.SIGKILL else p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    return p.returncode, err


def test_resume_after_sigkill_loses_nothing_and_repeats_nothing(tmp_path):
    out = tmp_path / "s"
    seeds = 10
    code, _ = _start_and_stop(out, signal.SIGKILL, seeds)
    assert code == -signal.SIGKILL
    before = {r["run_id"]: r for r in read_rows(out)[0]}
    assert 3 <= len(before) < 2 * seeds and not (out / "runs.parquet").exists()

    p = subprocess.run(_sweep_cmd(out, "--seeds", str(seeds), "--workers", "2", "--resume"),
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert f"({2 * seeds - len(before)} now, {len(before)} recorded before, 0 failed)" \
        in p.stdout
    table = pq.read_table(out / "runs.parquet").to_pylist()
    ids = [r["run_id"] for r in table]
    assert len(ids) == len(set(ids)) == 2 * seeds
    # runs finished before the kill were not run again: their measured times are untouched
    for r in table:
        if r["run_id"] in before:
            assert r["wall_s"] == before[r["run_id"]]["wall_s"]
    # and the rows equal an uninterrupted sweep's, in the same order
    ref = tmp_path / "ref"
    specs = expand([("sim2-2", scenario_mapping("sim2-2")[0])],
                   [("planner.rule", ["utilitarian", "nash-loss"])], seeds)
    run_sweep(specs, ref, workers=2, progress=False)
    assert _strip(table) == _strip(read_rows(ref)[0])
    assert (out / "aggregate.csv").read_bytes() == (ref / "aggregate.csv").read_bytes()


def test_ctrl_c_exits_130_with_a_resume_hint(tmp_path):
    code, err = _start_and_stop(tmp_path / "s", signal.SIGINT)
    assert code == 130
    note = [ln for ln in err.splitlines() if "interrupted with" in ln]
    assert len(note) == 1 and "continue with --resume" in note[0]
    done = len(read_rows(tmp_path / "s")[0])
    assert f"with {done} of 20 runs recorded" in note[0] and not list(
        (tmp_path / "s" / "parts").glob(".*.tmp"))


def test_failing_run_is_recorded_and_the_rest_complete(tmp_path, capsys):
    # 7 rays for robot 0 (13 for robot 1) passes validation but the planner refuses it at
    # start-up (every robot must share the ray count): those runs fail, the others run
    out = tmp_path / "f"
    code = cli.main(["sweep", "sim2-2", "--seeds", "2", "--workers", "2", "--set",
                     "robots.0.lidar.rays=7,13", "--out", str(out)])
    assert code == 0
    assert "(4 now, 0 recorded before, 2 failed)" in capsys.readouterr().out
    rows, _ = read_rows(out)
    bad = [r for r in rows if r["robots.0.lidar.rays"] == 7]
    good = [r for r in rows if r["robots.0.lidar.rays"] == 13]
    assert [r["status"] for r in bad] == ["failed", "failed"]
    assert all("ValueError" in r["error"] and "ray count" in r["error"] for r in bad)
    assert all(r["mean_path_length"] is None for r in bad)
    assert [r["status"] for r in good] == ["ok", "ok"] and all(r["arrived"] == 2 for r in good)
    md = (out / "aggregate.md").read_text()
    assert "## Failed runs" in md and md.count("ValueError") == 2


# --------------------------------------------------------------------------- the CLI


@pytest.mark.parametrize("args, needle", [
    (["--set", "planner.rul=nash-loss"], "unknown key 'rul'; did you mean 'rule'?"),
    (["--set", "plannr.rule=nash-loss"], "did you mean 'planner'?"),
    (["--set", "fahp.spread=wide"], "fahp.spread: expected a number, got 'wide'"),
    (["--set", "noise.sigma=0,-1"], "noise.sigma: expected a number in [0, 0.5]"),
    (["--set", "fahp.spread"], "expected key=value"),
    (["--set", "fahp.spread=1", "--set", "fahp.spread=2"], "given twice"),
    (["--planners", "fahp,rrt"], "unknown planner 'rrt'"),
    (["--seeds", "0"], "--seeds: expected an integer >= 1, got '0'"),
    (["--workers", "0"], "--workers: expected an integer >= 1, got '0'"),
    (["--resume", "--force"], "--resume and --force: choose one"),
    (["--executor", "ray", "--address", "nonsense"], "expected HOST:PORT"),
    (["--address", "auto"], "--address goes with --executor ray"),
])
def test_sweep_usage_errors_are_one_line(args, needle, tmp_path, capsys):
    out = tmp_path / "o"
    assert cli.main(["sweep", "sim2-2", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err, err
    assert not out.exists() or not any(out.iterdir())  # nothing ran, nothing written


def test_out_dir_must_be_empty_unless_resuming(reference, tmp_path, capsys):
    ref_out, _ = reference
    (tmp_path / "junk").write_text("x")
    assert cli.main(["sweep", "sim2-2", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is not empty; add --resume" in err
    assert cli.main(["sweep", "sim2-2", "--resume", "--out", str(tmp_path)]) == 2
    assert "holds no sweep" in capsys.readouterr().err
    # --resume where there is nothing yet starts the sweep, and says so
    fresh = tmp_path / "new"
    assert cli.main(["sweep", "sim2-2", "--seeds", "1", "--resume", "--out", str(fresh)]) == 0
    assert f"nothing to resume in {fresh}" in capsys.readouterr().err
    assert (fresh / "runs.parquet").is_file()
    # resuming with another grid is refused; with the same grid it runs nothing
    assert cli.main(["sweep", "sim2-2", "--seeds", "4", "--set",
                     "planner.rule=utilitarian,nash-loss", "--resume", "--out",
                     str(ref_out)]) == 2
    assert "holds another sweep" in capsys.readouterr().err
    assert cli.main(["sweep", "sim2-2", "--seeds", "3", "--set",
                     "planner.rule=utilitarian,nash-loss", "--resume", "--out",
                     str(ref_out)]) == 0
    assert "(0 now, 6 recorded before, 0 failed)" in capsys.readouterr().out


def test_plot_sweep_writes_a_png_and_names_bad_columns(reference, tmp_path, capsys):
    ref_out, rows = reference
    png = tmp_path / "p.png"
    assert cli.main(["plot-sweep", str(ref_out), "--x", "planner.rule", "--y",
                     "mean_increase_pct", "--hue", "scenario", "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*.tmp"))
    assert cli.main(["plot-sweep", str(ref_out), "--x", "fahp.spread", "--y",
                     "mean_increase_pct"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--x 'fahp.spread': not a column" in err
    assert cli.main(["plot-sweep", str(ref_out), "--x", "seed", "--y", "planner"]) == 2
    assert "--y 'planner': a metric" in capsys.readouterr().err


def test_series_means_match_rows(reference):
    from fahpnav.experiments.metrics import series

    _, rows = reference
    (h, xs, means, stds, ns), = series(rows, "planner.rule", "mean_path_length")
    assert h is None and xs == ["utilitarian", "nash-loss"] and ns == [3, 3]
    util = [r["mean_path_length"] for r in rows if r["planner.rule"] == "utilitarian"]
    assert means[0] == pytest.approx(np.mean(util)) and stds[0] == pytest.approx(np.std(util))


# --------------------------------------------------------------------------- manifest, Ray


def test_manifest_records_the_version_durably_and_resume_refuses_another(tmp_path,
                                                                         monkeypatch):
    import json

    import fahpnav
    from fahpnav.io import sweep_store

    calls = []
    real = sweep_store.atomic_write

    def spy(path, mode="w", durable=False):
        calls.append((path.name, durable))
        return real(path, mode, durable)

    monkeypatch.setattr(sweep_store, "atomic_write", spy)
    out = tmp_path / "s"
    specs = _specs(seeds=1, sets=())
    run_sweep(specs, out, workers=1, progress=False)
    manifest = json.loads((out / "sweep.json").read_text())
    assert manifest["fahpnav"] == fahpnav.__version__
    assert ("sweep.json", True) in calls  # fsynced file and directory
    manifest["fahpnav"] = "0.0.1"
    (out / "sweep.json").write_text(json.dumps(manifest))
    with pytest.raises(SweepError, match=r"sweep of fahpnav 0\.0\.1, this is "):
        run_sweep(specs, out, workers=1, progress=False, resume=True)
    # --force starts anew in it: the old sweep's files go, the new manifest is this version
    (out / "aggregate.md").write_text("stale")
    run_sweep(specs, out, workers=1, progress=False, force=True)
    assert json.loads((out / "sweep.json").read_text())["fahpnav"] == fahpnav.__version__
    assert "stale" not in (out / "aggregate.md").read_text()


def _free_port():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_ray_address_fails_fast_and_leaves_nothing(cli, tmp_path):
    pytest.importorskip("ray")
    out = tmp_path / "r"
    t0 = time.monotonic()
    code, stdout, err = cli("sweep", "sim2-2", "--executor", "ray", "--address",
                            f"127.0.0.1:{_free_port()}", "--out", str(out))
    assert time.monotonic() - t0 < 30
    assert code == 2 and stdout == "" and len(err.strip().splitlines()) == 1, err
    assert "cannot reach the Ray cluster" in err
    assert not out.exists()  # no sweep.json, no empty parts/


def test_plot_sweep_out_policy(reference, tmp_path, capsys):
    ref_out, _ = reference
    png = tmp_path / "p.png"
    png.write_bytes(b"old")
    args = ["plot-sweep", str(ref_out), "--x", "planner.rule", "--y", "mean_increase_pct"]
    assert cli.main([*args, "--out", str(png)]) == 2
    assert "file exists; add --force" in capsys.readouterr().err and png.read_bytes() == b"old"
    assert cli.main([*args, "--out", str(png), "--force"]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert cli.main(args) == 0  # the default path: DIR/Y-vs-X.png
    assert (ref_out / "mean_increase_pct-vs-planner.rule.png").is_file()
    assert cli.main(args) == 2  # ... is not overwritten either
    assert "the default --out" in capsys.readouterr().err
    # by a hue: a file of its own (the same x and y by another hue was refused as existing)
    assert cli.main([*args, "--hue", "planner"]) == 0
    assert (ref_out / "mean_increase_pct-vs-planner.rule-by-planner.png").is_file()
    capsys.readouterr()
    assert cli.main([*args, "--out", str(tmp_path / "p.txt")]) == 2  # PNG bytes in a .txt
    assert "give a name ending in .png" in capsys.readouterr().err
    assert not (tmp_path / "p.txt").exists()


def test_plot_sweep_does_not_read_a_pipe_again(tmp_path):
    # a sweep of a named pipe (or /dev/stdin) read it once; plot-sweep's unit lookup read
    # it again and waited for ever (review)
    import os

    from fahpnav.cli.sweeps import _length_unit

    fifo = tmp_path / "ff"
    os.mkfifo(fifo)
    assert _length_unit([{"scenario": str(fifo)}, {"scenario": "-"}]) is None
    assert _length_unit([{"scenario": "sim2-2"}]) == "px"


def test_standard_input_named_twice_is_refused_before_it_is_read(tmp_path, monkeypatch,
                                                                  capsys):
    # `sweep - -` read the scenario once and an empty second one: "-: expected a mapping at
    # the top level" (a new user's trial); now one line naming the cause, exit 2, and no
    # directory made
    import io

    text = (resources.files("fahpnav.scenarios") / "sim2-2.yaml").read_text()

    class Stdin:
        buffer = io.BytesIO(text.encode())

    monkeypatch.setattr("sys.stdin", Stdin())
    out = tmp_path / "sw"
    assert cli.main(["sweep", "-", "-", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "'-' is given twice" in err and "read once" in err and err.count("\n") == 1
    assert Stdin.buffer.tell() == 0 and not out.exists()


@pytest.mark.parametrize("command", ["sweep", "ablate"])
def test_one_pipe_under_two_names_is_refused_before_it_is_read(tmp_path, capsys, command):
    # a named pipe and a link to it are one stream (as `-` and /dev/stdin are): the second
    # read would find nothing; refused by (device, inode), before any directory is made
    fifo, link = tmp_path / "ff", tmp_path / "link"
    os.mkfifo(fifo)
    link.symlink_to(fifo)
    out = tmp_path / "o"
    assert cli.main([command, str(fifo), str(link), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "are the same stream" in err and str(link) in err and not out.exists()
    assert cli.main([command, str(fifo), str(fifo), "--out", str(out), "--quiet"]) == 2
    assert "is given twice" in capsys.readouterr().err and not out.exists()


def test_force_removes_the_previous_sweeps_plots_not_the_users_files(tmp_path):
    """A new sweep (--force) over an old one removed its rows but left plot-sweep's
    figures of them (a new user's trial); a PNG of another name is the user's and stays."""
    out = tmp_path / "grid"
    args = ["sweep", "sim2-2", "--seeds", "1", "--out", str(out), "--quiet"]
    assert cli.main([*args, "--set", "planner.rule=utilitarian,nash-loss"]) == 0
    assert cli.main(["plot-sweep", str(out), "--x", "planner.rule", "--y",
                     "mean_increase_pct", "--hue", "scenario", "--quiet"]) == 0
    plot = out / "mean_increase_pct-vs-planner.rule-by-scenario.png"
    mine = out / "my-vs-notes.png"
    mine.write_bytes(b"mine")
    assert plot.exists()
    assert cli.main([*args, "--force"]) == 0
    assert not plot.exists() and mine.read_bytes() == b"mine"
    assert (out / "runs.parquet").exists()
