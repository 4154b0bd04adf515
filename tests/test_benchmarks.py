"""The benchmark harness's tables (no timings are run or asserted here)."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def harness():
    spec = importlib.util.spec_from_file_location("bench_run", ROOT / "benchmarks" / "run.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_scale_table_has_the_documented_columns():
    run = harness()
    rows = [{"scene": "random-swap", "N": 1000, "obstacles": 200, "planner": "fahp-cgt",
             "cycles": 20, "us/robot-step": 1234.5, "planner us/robot-step": 1200.0,
             "ours/ORCA": 2.5, "peak RSS MB": 150.25, "largest game": 16, "note": None},
            {"scene": "random-swap", "N": 1000, "obstacles": 200, "planner": "orca",
             "cycles": 20, "us/robot-step": 493.8, "planner us/robot-step": 0.07,
             "peak RSS MB": 90.0, "note": "stopped"}]
    lines = run.markdown_table(run.SCALE_COLUMNS, rows).splitlines()
    assert [c.strip() for c in lines[0].strip("|").split("|")] == [
        "scene", "N", "obstacles", "planner", "cycles", "us/robot-step",
        "planner us/robot-step", "ours/ORCA", "peak RSS MB", "largest game", "note"]
    align = lines[1].strip("|").split("|")
    assert align[1] == "---:" and align[0] == "---" and align[-1] == "---"  # numbers right
    cells = [c.strip() for c in lines[2].strip("|").split("|")]
    assert cells[:6] == ["random-swap", "1,000", "200", "fahp-cgt", "20", "1,234"]
    assert cells[7] == "2.5" and cells[-1] == ""
    orca = [c.strip() for c in lines[3].strip("|").split("|")]
    assert orca[6] == "0.07" and orca[7] == "" and orca[-1] == "stopped"  # a missing cell


def test_game_median_reads_the_solver_table():
    run = harness()
    text = ("| instance | robots | rule | median ms | p95 ms | worst ms | median nodes |\n"
            "|---|---:|---|---:|---:|---:|---:|\n"
            "| all-meet 12 | 12 | utilitarian | 1.01 | 1.09 | 1.16 | 12 |\n"
            "| all-meet 12 | 12 | nash-loss | 1.00 | 1.12 | 1.18 | 12 |\n")
    assert run.game_median(text, "all-meet 12") == 1.01
    assert run.game_median(text, "all-meet 12", "nash-loss") == 1.00
    assert run.game_median(text, "jam 4x4") is None
