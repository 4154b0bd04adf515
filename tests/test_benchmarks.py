"""The benchmark harness's tables (no timings are run or asserted here)."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def harness():
    spec = importlib.util.spec_from_file_location("bench_run", ROOT / "benchmarks" / "run.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _whole(planner, n, arrived, inc, makespan, us, ratio=None, collisions=0):
    return {"scene": "random-swap", "N": n, "planner": planner, "seeds": 3,
            "arrived %": arrived, "stuck": 0, "collisions": collisions, "obstacle hits": 0,
            "increase % (arrived)": inc, "makespan s": makespan, "cycles": 400,
            "us/robot-step": us, "planner us/robot-step": us * 0.9, "ours/ORCA": ratio,
            "peak RSS MB": 150.25, "note": None}


def test_whole_run_table_has_the_documented_columns():
    run = harness()
    rows = [_whole("fahp-cgt", 1000, 99.7, 2.0, 120.0, 1234.5, 2.5),
            _whole("orca", 1000, 98.0, 1.5, None, 493.8)]
    lines = run.markdown_table(run.WHOLE_COLUMNS, rows).splitlines()
    assert [c.strip() for c in lines[0].strip("|").split("|")] == list(run.WHOLE_COLUMNS)
    align = lines[1].strip("|").split("|")
    assert align[1] == "---:" and align[0] == "---" and align[-1] == "---"  # numbers right
    cells = [c.strip() for c in lines[2].strip("|").split("|")]
    assert cells[:2] == ["random-swap", "1,000"] and cells[-1] == ""
    orca = [c.strip() for c in lines[3].strip("|").split("|")]
    assert orca[9] == ""  # no makespan: not every robot arrived


def test_summary_states_each_target_and_whether_it_is_met():
    run = harness()
    rows = [_whole("fahp-cgt", 1000, 99.7, 2.0, 120.0, 60.0, 6.5),
            _whole("orca", 1000, 98.0, 1.5, None, 9.2),
            _whole("fahp-cgt", 200, 99.5, 1.0, 50.0, 30.0, 3.0),
            _whole("orca", 200, 100.0, 1.0, 40.0, 10.0)]
    text = run.summary_text(rows, None, {"wall_s": 9.0, "ok": True}, None)
    met = {}
    for line in text.splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        met[cells[0]] = cells[2]
    assert met["random-swap N = 1,000: arrived >= 99.5%, 0 collisions"] == "yes"
    assert met["random-swap N = 200: arrived >= 100%, 0 collisions"] == "no"  # 99.5 < 100
    assert met["random-swap N = 1,000: path increase <= 1.5 x ORCA's"] == "yes"  # 1.33
    assert met["random-swap N = 1,000: makespan <= ORCA's"] == "yes"  # ORCA never all home
    assert met["random-swap N = 200: makespan <= ORCA's"] == "no"  # 50 > 40
    assert met["random-swap N = 1,000: whole run <= 6 x ORCA's do_step per robot-step"] == "no"
    assert met["`fahpnav reproduce --seeds 1` <= 10 s"] == "yes"


def test_speed_target_is_against_orcas_do_step_not_its_whole_run():
    """Issue #14: our whole run against ORCA's plan calls alone: within 6x of ORCA's whole
    run (60 / 12 = 5) is not enough when its do_step is 8 us (60 / 8 = 7.5)."""
    run = harness()
    orca = _whole("orca", 1000, 98.0, 1.5, None, 12.0)
    orca["planner us/robot-step"] = 8.0
    text = run.summary_text([_whole("fahp-cgt", 1000, 99.7, 2.0, 120.0, 60.0, 5.0), orca],
                            None, None, None)
    row = next(line for line in text.splitlines() if "do_step" in line)
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[2] == "no" and "x7.5" in cells[1] and "whole runs x5.0" in cells[1]


def test_game_median_reads_the_solver_table():
    run = harness()
    text = ("| instance | robots | rule | median ms | p95 ms | worst ms | median nodes |\n"
            "|---|---:|---|---:|---:|---:|---:|\n"
            "| all-meet 12 | 12 | utilitarian | 1.01 | 1.09 | 1.16 | 12 |\n"
            "| all-meet 12 | 12 | nash-loss | 1.00 | 1.12 | 1.18 | 12 |\n")
    assert run.game_median(text, "all-meet 12") == 1.01
    assert run.game_median(text, "all-meet 12", "nash-loss") == 1.00
    assert run.game_median(text, "jam 4x4") is None
