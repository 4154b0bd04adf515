"""The benchmark harness's tables (no timings are run or asserted here)."""

import importlib.util
from pathlib import Path

from benchmark_module import load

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


def _met(text):
    out = {}
    for line in text.splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        out[cells[0]] = (cells[1], cells[2])
    return out


def test_linear_target_compares_the_largest_n_with_1000_robots():
    """Issue #14's "linear to 5,000": fahp-cgt's cost per robot-step at the largest N over
    its cost at 1,000 (x1.2 > LINEAR_TOL = 1.1: not met; x1.05: met), ORCA's growth beside."""
    run = harness()
    rows = [_whole("fahp-cgt", 1000, 100.0, 2.0, 120.0, 50.0, 5.0),
            _whole("orca", 1000, 98.0, 1.5, None, 10.0),
            _whole("fahp-cgt", 5000, 100.0, 2.0, 300.0, 60.0, 4.0),
            _whole("orca", 5000, 98.0, 1.5, None, 15.0)]
    met = _met(run.summary_text(rows, None, None, None))
    measured, ok = met["random-swap: whole-run cost linear in N (per robot-step at the "
                       "largest N within x1.1 of N = 1,000)"]
    assert ok == "no" and "to 5,000 robots: x1.20 per robot-step" in measured
    assert "ORCA x1.50" in measured
    rows[2]["us/robot-step"] = 52.5
    met = _met(run.summary_text(rows, None, None, None))
    assert [v for k, v in met.items() if "linear" in k][0][1] == "yes"
    # without a run beyond 1,000 robots there is no such row
    assert not [k for k in _met(run.summary_text(rows[:2], None, None, None)) if "linear" in k]


def test_decision_target_is_the_worst_scene_of_the_decision_table():
    run = harness()
    fahp = [{"scene": "a", "planner": "fahp", "us/robot-step": 19.0},
            {"scene": "b", "planner": "fahp-cgt", "us/robot-step": 21.0}]
    met = _met(run.summary_text([], None, None, None, fahp))
    assert met["one robot's decision alone <= 20 us"] == (
        "19-21 us (the scenes and planners of \"FAHP decision cost\", held in place and "
        "over a whole trip)", "no")
    fahp[1]["us/robot-step"] = 20.0
    assert _met(run.summary_text([], None, None, None, fahp))[
        "one robot's decision alone <= 20 us"][1] == "yes"
    # the driving reading counts too: a trip's median over the target misses it
    fahp[0]["trip median us"] = 23.0
    met = _met(run.summary_text([], None, None, None, fahp))
    assert met["one robot's decision alone <= 20 us"][1] == "no"
    assert met["one robot's decision alone <= 20 us"][0].startswith("19-23 us")


OLD_DOC = """# Benchmarks

Generated on 2026-01-01.

## Targets (issues #11, #14)

| target | measured | met |
|---|---|---|
| a | 1 s | yes |
| by hand | 5 us | no |
| b | 2 s | no |

## Whole runs

old whole table

## A hand section (added after this file was generated)

kept text

## Reproduction and demo

old reproduce
"""

NEW_DOC = """# Benchmarks

Generated on 2026-02-02.

## Targets (issues #11, #14)

| target | measured | met |
|---|---|---|
| b | 3 s | yes |
| a | 0.5 s | yes |
| c | new | yes |

## Whole runs

new whole table

## Game solver

new game
"""


def test_regenerating_keeps_hand_and_skipped_sections_in_place():
    """``make bench`` used to write only what it measured: the hand sections and those a
    ``--skip`` left out were lost. Now: regenerated sections replaced in place, the others
    kept where they were, new ones after their predecessor, target rows merged by key."""
    dm = load("docmerge")
    out = dm.merge_document(NEW_DOC, OLD_DOC, {"## Targets (issues #11, #14)": [(1, 1)]})
    pre, secs = dm.split_sections(out)
    assert "2026-02-02" in pre and "2026-01-01" not in out
    heads = [h for h, _ in secs]
    assert heads == ["## Targets (issues #11, #14)", "## Whole runs", "## Game solver",
                     "## A hand section (added after this file was generated)",
                     "## Reproduction and demo"]
    body = dict(secs)
    assert "new whole table" in body["## Whole runs"] and "old whole" not in out
    assert "kept text" in out and "old reproduce" in body["## Reproduction and demo"]
    rows = [line for line in body["## Targets (issues #11, #14)"].splitlines()
            if line.startswith("| ") and not line.startswith("| target")]
    keys = [r.strip("|").split("|")[0].strip() for r in rows]
    assert keys == ["b", "a", "by hand", "c"]  # the old row after the one before it there
    assert "3 s" in rows[0] and "0.5 s" in rows[1] and dm.KEPT.strip() in rows[2]
    assert dm.KEPT.strip() not in rows[0] + rows[1] + rows[3]
    # merging again neither duplicates the mark nor moves anything
    again = dm.merge_document(NEW_DOC, out, {"## Targets (issues #11, #14)": [(1, 1)]})
    assert again == out and again.count(dm.KEPT.strip()) == 1
    # a first run (no old file) writes the new text as it is
    assert dm.merge_document(NEW_DOC, None) == NEW_DOC


def test_merging_a_document_into_itself_changes_nothing():
    dm = load("docmerge")
    doc = (ROOT / "docs" / "benchmarks.md").read_text()
    # (but the file's trailing blank lines, which the merge writes as one newline)
    tables = {"## Targets (issues #11, #14)": [(1, 1)], "## Whole runs": [(3, -1), (2, -1)]}
    assert dm.merge_document(doc, doc, tables) == doc.rstrip() + "\n"


def test_a_new_planners_whole_run_rows_join_their_scene_and_size():
    """``run.py --planners hrvo``: HRVO's rows go beside the kept fahp-cgt and ORCA rows of
    the same scene and N (keyed by scene, N, planner), the kept ones marked in their note."""
    dm = load("docmerge")
    head = "| scene | N | planner | arrived % | note |\n|---|---:|---|---:|---|\n"
    old = head + ("| rs | 100 | fahp-cgt | 100 |  |\n| rs | 100 | orca | 99 |  |\n"
                  "| rs | 200 | fahp-cgt | 100 |  |\n| rs | 200 | orca | 98 | slow |\n")
    new = head + "| rs | 100 | hrvo | 97 |  |\n| rs | 200 | hrvo | 95 |  |\n"
    rows = dm.merge_rows(new.splitlines(), old.splitlines(), 3, -1)[2:]
    who = [tuple(c.strip() for c in r.strip("|").split("|")[1:3]) for r in rows]
    assert who == [("100", "fahp-cgt"), ("100", "orca"), ("100", "hrvo"),
                   ("200", "fahp-cgt"), ("200", "orca"), ("200", "hrvo")]
    notes = [r.strip("|").split("|")[-1].strip() for r in rows]
    assert notes == [dm.KEPT.strip(), dm.KEPT.strip(), "", dm.KEPT.strip(),
                     "slow" + dm.KEPT, ""]
    # measured again, a row replaces its old self in place
    again = head + "| rs | 200 | orca | 99.5 |  |\n"
    rows = dm.merge_rows(again.splitlines(), old.splitlines(), 3, -1)[2:]
    assert len(rows) == 4 and "99.5" in rows[3] and dm.KEPT.strip() not in rows[3]


def test_decision_target_shows_the_batch_cost_beside_and_is_judged_alone():
    """A call for 1,000 robots at 5 us each does not meet "one robot's decision alone"."""
    run = harness()
    fahp = [{"scene": "a", "planner": "fahp", "us/robot-step": 300.0}]
    batch = [{"planner": "fahp", "robots": 10, "us per robot": 40.0},
             {"planner": "fahp", "robots": 1000, "us per robot": 7.25},
             {"planner": "fahp-cgt", "robots": 1000, "us per robot": 4.31}]
    measured, ok = _met(run.summary_text([], None, None, None, fahp, batch))[
        "one robot's decision alone <= 20 us"]
    assert ok == "no" and "4.3-7.2 us per robot" in measured and "1,000 robots" in measured


def test_every_table_of_a_section_merges_by_its_own_key_and_alignment_survives():
    """The whole-runs section has two tables (the runs; the generation times, by scene and
    N): an HRVO-only run lost the warehouse's generation rows, and its blank ours/ORCA
    column turned the column's right alignment into text."""
    dm = load("docmerge")
    old = ("text\n\n| scene | N | planner | ratio |\n|---|---:|---|---:|\n"
           "| rs | 100 | orca | 2.0 |\n| wh | 100 | orca | 1.5 |\n\nGeneration:\n\n"
           "| scene | N | s |\n|---|---:|---:|\n| rs | 100 | 0.1 |\n| wh | 100 | 0.2 |")
    new = ("text\n\n| scene | N | planner | ratio |\n|---|---:|---|---|\n"
           "| rs | 100 | hrvo |  |\n\nGeneration:\n\n"
           "| scene | N | s |\n|---|---:|---:|\n| rs | 100 | 0.3 |")
    out = dm.merge_tables(new, old, [(3, -1), (2, -1)]).splitlines()
    assert out[3] == "|---|---:|---|---:|"  # right-aligned as before
    runs = [x for x in out if x.startswith("| rs") or x.startswith("| wh")]
    assert [r.split("|")[3].strip() for r in runs[:3]] == ["orca", "hrvo", "orca"]
    gen = runs[3:]
    assert gen[0].startswith("| rs | 100 | 0.3 |") and gen[1].startswith("| wh | 100 |")
    assert dm.KEPT.strip() in gen[1] and dm.KEPT.strip() not in gen[0]


def test_the_first_line_names_the_options_that_narrowed_the_run():
    """A `--planners hrvo --skip ...` run's file must say so: its sections and rows came
    from a narrowed run, the rest from earlier ones (the review: seeds, scale, budget and
    --quick went unnamed)."""
    run = harness()
    m = {"platform": "p", "cpu": "c", "cores": 2, "python": "3", "numpy": "n", "scipy": "s",
         "pyrvo": "y"}
    head = run.render(m, {}, {"given": {"planners": "hrvo", "seeds": "0", "quick": True}})
    assert "(that run: `--planners hrvo` `--seeds 0` `--quick`;" in head.splitlines()[2]
    assert "(that run" not in run.render(m, {}, {"given": {}})


def test_tables_pair_by_their_columns_not_their_place():
    """A table added by hand before the generation table is not merged with it (the review:
    tables were paired by position)."""
    dm = load("docmerge")
    old = ("| scene | N | planner | x |\n|---|---:|---|---:|\n| rs | 100 | orca | 1 |\n\n"
           "by hand:\n\n| what | value |\n|---|---|\n| note | kept |\n\n"
           "| scene | N | s |\n|---|---:|---:|\n| wh | 100 | 0.2 |")
    new = ("| scene | N | planner | x |\n|---|---:|---|---:|\n| rs | 100 | hrvo | 2 |\n\n"
           "| scene | N | s |\n|---|---:|---:|\n| rs | 100 | 0.3 |")
    out = dm.merge_tables(new, old, [(3, -1), (2, -1)])
    # the generation table merged with its own kind (paired by place, it met the hand one);
    # a generated section's body is the new one, so hand notes belong in hand sections
    assert "| wh | 100 | 0.2 |" in out.replace(dm.KEPT, "") and "| what |" not in out
    assert "| rs | 100 | orca |" in out and "| rs | 100 | hrvo |" in out
