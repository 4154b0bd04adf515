"""The reproduction report: every planner column, the paper quoted, files written."""

import json

import numpy as np
import pytest

from fahpnav.experiments.paper import PAPER, VARIANTS
from fahpnav.experiments.reproduce import metric_620, reproduce
from fahpnav.io.scenarios import load_scenario
from fahpnav.sim.result import SimResult


def test_reproduce_subset_writes_report(tmp_path):
    table = reproduce(tmp_path, seeds=1, progress=False, scenarios=["sim1-dist", "sim2-2"])
    for col in VARIANTS:
        assert col in table
    assert "1.7% (ROA 3.9%, SDA 3.4%)" in table  # quoted from the paper's Table 4
    for f in ("report.md", "report.html", "results.json", "sim2-2.png", "sim1-dist.png"):
        assert (tmp_path / f).stat().st_size > 0
    html = (tmp_path / "report.html").read_text()
    assert "data:image/png;base64," in html  # self-contained
    # every figure has its caption (naming the markers), and the best cell is marked
    assert html.count("<figure>") == html.count("<figcaption>") == 3  # sim1, 2 scenarios
    assert "a black x a robot that did not arrive" in html
    assert html.count("class='best'") == 1  # sim2-2's row (Sim I has two preferences)
    data = json.loads((tmp_path / "results.json").read_text())
    assert data["sim2-2"]["paper"] == PAPER["sim2-2"]
    cgt = data["sim2-2"]["planners"]["fahp-cgt (ours)"]
    assert cgt["status"] == "ok" and cgt["runs"] == 2 and cgt["success"] == 2
    assert cgt["exact"]["collisions"] == 0


def test_reproduce_rejects_bad_seeds(cli, tmp_path):
    code, out, err = cli("reproduce", "--seeds", "0", "--out", str(tmp_path / "r"))
    assert code == 2 and "--seeds: expected an integer >= 1, got '0'" in err and out == ""
    assert not (tmp_path / "r").exists()


def _timeless(x):
    """results.json without the measured wall times (they differ from run to run)."""
    if isinstance(x, dict):
        return {k: _timeless(v) for k, v in x.items() if k not in ("wall_s", "us_per_robot_step")}
    if isinstance(x, list):
        return [_timeless(v) for v in x]
    return x


def test_reproduce_numbers_do_not_depend_on_the_worker_count(tmp_path):
    """Every run is seeded: one process and a pool of two give the same results.json."""
    subset = ["sim2-4", "sim3-1"]
    reproduce(tmp_path / "one", seeds=2, progress=False, scenarios=subset, workers=1)
    reproduce(tmp_path / "two", seeds=2, progress=False, scenarios=subset, workers=2)
    one = json.loads((tmp_path / "one" / "results.json").read_text())
    two = json.loads((tmp_path / "two" / "results.json").read_text())
    assert _timeless(one) == _timeless(two)
    cell = one["sim2-4"]["planners"]["fahp-cgt (ours)"]
    assert cell["runs"] == 3 and cell["seeds"][0] != cell["seeds"][1]  # seeds differ


def test_reproduce_rejects_bad_workers(cli, tmp_path):
    code, out, err = cli("reproduce", "--workers", "0", "--out", str(tmp_path / "r"))
    assert code == 2 and "--workers: expected an integer >= 1, got '0'" in err and out == ""
    assert not (tmp_path / "r").exists()


def test_the_paper_unit_divides_every_path_by_620_px():
    """The paper's Table 4: R1 of the 4-robot case drove 641.42 px, "+3.5%" (over 620 px,
    though its straight line is 622.25 px)."""
    s = load_scenario("sim2-4")
    n = s.n
    res = SimResult(s, "x", 0, 0.0, np.zeros((1, n, 2)), np.ones(n, bool), np.ones(n),
                    np.zeros(n, bool), np.full(n, 641.42), np.ones(n), np.ones(n),
                    np.ones(n))
    assert metric_620(res) == pytest.approx(3.4548, abs=1e-4)  # 641.42 / 620 - 1
    straight = np.hypot(440.0, 440.0)  # (160, 160) -> (600, 600): 622.25 px
    assert float(res.increase_pct.mean()) == pytest.approx(100 * (641.42 / straight - 1))
    res.arrived[:] = False
    assert metric_620(res) is None  # no arrived robot: no path figure


def test_the_paper_profile_column_is_in_the_report_and_shows_its_collisions(tmp_path):
    reproduce(tmp_path, seeds=1, progress=False, scenarios=["sim2-4"])
    data = json.loads((tmp_path / "results.json").read_text())
    paper = data["sim2-4"]["planners"]["paper as printed"]
    assert paper["status"] == "ok" and paper["collisions"] > 0  # eq. 23 on end points
    ours = data["sim2-4"]["planners"]["fahp-cgt (ours)"]
    assert ours["collisions"] == 0 and ours["exact"]["metric_620"] > ours["exact"]["metric"]


def test_columns_that_differ_only_in_the_game_share_their_alone_runs(tmp_path):
    """Sim III's alone paths (Table 8's baseline) run once per distinct planner set-up: our
    rule columns differ only in the game's rule, which a robot alone never plays, so they
    share ours; each shared path equals the one computed for that column directly."""
    from fahpnav.experiments import reproduce as rp
    from fahpnav.experiments.run import alone_paths

    jobs = rp._jobs(["sim3-1"], 1, None, ("holonomic",))
    alone = [j for j in jobs if j[0] == "alone"]
    labels = {j[2] for j in alone}
    assert labels == set(VARIANTS) - {"nash-bargaining", "nash-loss (eq. 21)"}
    assert len(alone) == 2 * len(labels)  # the exact run and one noise run each
    assert jobs[:len(alone)] == alone  # handed out first: the longest jobs
    # under the paper profile ours is the paper's set-up: one alone job for both
    paper = {j[2] for j in rp._jobs(["sim3-1"], 0, "paper", ("holonomic",))
             if j[0] == "alone"}
    assert paper == labels - {"paper as printed"}
    reproduce(tmp_path, seeds=1, progress=False, scenarios=["sim3-1"], workers=1)
    data = json.loads((tmp_path / "results.json").read_text())["sim3-1"]["planners"]
    s = load_scenario("sim3-1").with_(noise=0.0)
    for label in ("nash-bargaining", "nash-loss (eq. 21)"):
        planner, params = VARIANTS[label]
        direct = alone_paths(s, 0, planner, params)
        assert data[label]["alone_path_length_exact"] == direct.tolist()
        assert data[label]["alone_path_length_exact"] == \
            data["fahp-cgt (ours)"]["alone_path_length_exact"]


def test_figure_jobs_wait_for_every_scenario_they_show():
    """A figure is drawn as soon as its scenarios' cells are in (``reproduce`` draws them
    while the other runs go on): a scenario without cells has none yet, and Sim I's map
    depends on both preferences."""
    import fahpnav
    from fahpnav.experiments.report import figure_jobs

    res = {"status": "ok", "result": fahpnav.run("sim1-dist", noise=0.0)}  # panels say how
    cells = {("sim1-dist", label, "holonomic"): res for label in
             ("fahp-cgt (ours)", "paper as printed", "orca", "hrvo")}
    names = ["sim1-dist", "sim1-safety", "sim2-2"]
    jobs = {j[0]: j for j in figure_jobs(names, cells, "holonomic")}
    assert set(jobs) == {"sim1", "sim1-dist"}  # nothing of sim2-2 or sim1-safety yet
    assert jobs["sim1"][1] == {"sim1-dist", "sim1-safety"}  # waits for both
    assert jobs["sim1-dist"][1] == {"sim1-dist"} and len(jobs["sim1-dist"][2]) == 4
    assert jobs["sim1"][3] is None and [t for t, _ in jobs["sim1"][2]] == ["RM_dist"]
    assert jobs["sim1-dist"][3][0] == "fahp-cgt (ours)\nsuccess, path " + \
        f"{res['result'].summary()['mean_increase_pct']:+.2f}% (1/1 arrived)"


def test_the_report_embeds_the_figures_it_writes(tmp_path):
    """The figures drawn while the runs go on are the files written and the pictures in
    report.html, each once."""
    import base64
    import re

    reproduce(tmp_path, seeds=1, progress=False, scenarios=["sim2-2"], workers=2)
    html = (tmp_path / "report.html").read_text()
    embedded = re.findall(r"data:image/png;base64,([A-Za-z0-9+/=]+)", html)
    assert [base64.b64decode(e) for e in embedded] == [(tmp_path / "sim2-2.png").read_bytes()]


def test_shared_alone_runs_carry_each_runs_own_noise(tmp_path):
    """A noise run's alone paths are driven with the scenario's noise and seed (the exact
    run's without): the seed metric of a column that shares ours equals the one computed
    from that column's own run and alone paths."""
    from fahpnav.experiments.reproduce import metric
    from fahpnav.experiments.run import alone_paths, run_scenario
    from fahpnav.planners.registry import planner_for

    reproduce(tmp_path, seeds=1, progress=False, scenarios=["sim3-1"], workers=1)
    cell = json.loads((tmp_path / "results.json").read_text())["sim3-1"]["planners"][
        "nash-loss (eq. 21)"]
    s = load_scenario("sim3-1")
    planner, params = VARIANTS["nash-loss (eq. 21)"]
    res = run_scenario(s, seed=0, planner=planner_for(s, planner, **params))
    assert res.noise > 0
    assert cell["seeds"][0]["metric"] == metric("sim3-1", res, alone_paths(s, 0, planner,
                                                                              params))


def test_sim1_map_is_drawn_once_both_preferences_are_in(tmp_path):
    """The pool draws a figure as soon as the runs it shows are in: Sim I's map shows both
    preferences, so it must wait for the second (the same picture as drawn from the two
    exact runs directly)."""
    from fahpnav.experiments.report import draw_figure
    from fahpnav.experiments.run import run_scenario
    from fahpnav.planners.registry import planner_for

    reproduce(tmp_path, seeds=1, progress=False, scenarios=["sim1-dist", "sim1-safety"],
              workers=2)
    runs = []
    for name in ("sim1-dist", "sim1-safety"):
        s = load_scenario(name)
        runs.append((f"RM_{name.split('-')[1]}",
                     run_scenario(s, seed=0, noise=0.0, planner=planner_for(s, "fahp"))))
    _, png = draw_figure(("sim1", frozenset(), runs, None))
    assert (tmp_path / "sim1.png").read_bytes() == png


def test_a_failed_alone_run_fails_the_cells_that_share_it():
    """An alone job's error is the cell's, for every column that shares it; the other
    columns stay, and the scenario's figure shows them."""
    import fahpnav
    from fahpnav.experiments import reproduce as rp

    res = fahpnav.run("sim3-1", noise=0.0)  # stands for every run: a cell only reads it
    jobs = rp._jobs(["sim3-1"], 0, None, ("holonomic",))
    book = rp._Book(["sim3-1"], 0, None, jobs)
    for job in jobs:
        if job[0] == "run":
            book.take(job, res, None)
        elif job[2] == "fahp-cgt (ours)":
            book.take(job, None, "alone run failed")
        else:
            book.take(job, np.full(res.scenario.n, 10.0), None)
    shared = ("fahp-cgt (ours)", "nash-bargaining", "nash-loss (eq. 21)")
    for label in VARIANTS:
        cell = book.cells["sim3-1", label, "holonomic"]
        assert cell["status"] == ("failed" if label in shared else "ok"), label
        if label in shared:
            assert cell["reason"] == "alone run failed"
    (kind, fig), = book.ready
    assert kind == "figure" and fig[0] == "sim3-1"
    assert [t.split("\n")[0] for t in fig[3]] == [c for c in VARIANTS if c not in shared]


def test_the_largest_scenes_run_first_so_their_figures_are_not_drawn_last():
    # sim2-12 (12 robots, the largest figure) before sim2-2 whatever order they are named in
    import fahpnav.experiments.reproduce as rp

    jobs = rp._jobs(["sim2-2", "sim1-dist", "sim2-12"], 0, None, ("holonomic",))
    order = list(dict.fromkeys(j[1] for j in jobs))
    assert order == ["sim2-12", "sim2-2", "sim1-dist"]


def test_one_seed_shows_its_value_without_a_spread():
    """``--seeds 1`` printed "seeds 20.08 +- 0.00 m": a spread nobody measured."""
    from fahpnav.experiments import compare, report

    assert report._ms([20.081]) == "20.08"
    assert report._ms([1.0, 3.0, None, float("nan")]) == "2.00 +- 1.00"  # population std
    assert report._ms([None]) == "-"
    assert compare._ms({"n": 1, "mean": 2.5, "std": 0.0}) == "2.50"
    assert compare._ms({"n": 2, "mean": 2.5, "std": 0.5}) == "2.50 +- 0.50"
