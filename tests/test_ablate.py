"""`fahpnav ablate`: the variants, the paired effects and their intervals, the files."""

import numpy as np
import pytest
from scipy import stats

from fahpnav.experiments import ablate
from fahpnav.planners.fahp_cgt import PAPER_CGT, FahpCgtConfig


def test_every_switch_is_removed_from_ours_and_added_to_the_papers_once():
    v = ablate.variants()
    labels = [label for label, _, _ in v]
    assert labels[0] == "fahpnav" and "paper" in labels
    for key, paper in PAPER_CGT.items():
        ours = getattr(FahpCgtConfig(), key)
        assert ours != paper, key  # a switch differs between the profiles
        rem = [p for label, _, p in v if label == f"fahpnav - {key}"]
        add = [p for label, _, p in v if label == f"paper + {key}"]
        assert rem == [{key: list(paper) if isinstance(paper, tuple) else paper}]
        assert add == [{"profile": "paper", key: list(ours) if isinstance(ours, tuple)
                        else ours}]


def test_plan_validates_every_variant_and_sets_its_switch():
    specs = ablate.plan(["sim2-2"], seeds=2, profiles=("fahpnav",))
    assert len(specs) == (1 + len(PAPER_CGT)) * 2
    by = {dict(s.params)["variant"]: s for s in specs if s.seed == 0}
    assert by["fahpnav - horizon"].content["planner"]["horizon"] == 1
    assert "horizon" not in by["fahpnav"].content["planner"]
    assert len({s.run_id for s in specs}) == len(specs)


def _row(variant, seed, inc, ok="ok"):
    return {"scenario": "x", "variant": variant, "seed": seed, "status": ok,
            "mean_increase_pct": inc, "makespan_ratio": 1.0, "success_rate": 1.0,
            "collisions": 0}


def test_effects_are_paired_by_seed_with_a_student_t_interval():
    base = [1.0, 2.0, 3.0, 4.0]
    var = [1.5, 2.9, 3.2, 4.8]  # differences 0.5, 0.9, 0.2, 0.8
    rows = [_row("fahpnav", k, b) for k, b in enumerate(base)]
    rows += [_row("fahpnav - horizon", k, x) for k, x in enumerate(var)]
    summ = {r["variant"]: r for r in ablate.summarise(rows, ("fahpnav",))}
    eff = summ["fahpnav - horizon"]
    d = np.subtract(var, base)
    half = stats.t.ppf(0.975, len(d) - 1) * d.std(ddof=1) / np.sqrt(len(d))  # independent
    assert eff["mean_increase_pct_effect"] == pytest.approx(d.mean())
    assert eff["mean_increase_pct_effect_ci"] == pytest.approx(half)
    assert eff["mean_increase_pct_significant"]  # 0.6 +- 0.47: excludes 0
    assert summ["fahpnav"]["mean_increase_pct"] == pytest.approx(2.5)
    # an unpaired difference of the means would be the same number but a far wider
    # interval: pairing is what makes 4 seeds enough here
    unpaired = stats.ttest_ind(var, base).pvalue
    assert unpaired > 0.05


def test_a_failed_run_is_left_out_of_the_pairs():
    rows = [_row("fahpnav", 0, 1.0), _row("fahpnav", 1, 2.0),
            _row("fahpnav - rule", 0, 1.5), _row("fahpnav - rule", 1, None, "failed")]
    eff = {r["variant"]: r for r in ablate.summarise(rows, ("fahpnav",))}["fahpnav - rule"]
    assert eff["failed"] == 1 and eff["mean_increase_pct_effect"] == pytest.approx(0.5)
    assert eff["mean_increase_pct_effect_ci"] is None  # one pair: no interval
    assert not eff["mean_increase_pct_significant"]


def test_cli_ablate_writes_the_table_csv_and_figure(cli, tmp_path):
    out = tmp_path / "abl"
    code, stdout, err = cli("ablate", "sim2-2", "--seeds", "1", "--profile", "fahpnav",
                            "--workers", "1", "--out", str(out))
    assert code == 0, err
    for f in ("ablation.md", "ablation.csv", "ablation.png"):
        assert (out / f).stat().st_size > 0
    assert "| fahpnav - horizon |" in stdout and "(base)" in stdout
    code, _, err = cli("ablate", "sim2-2", "--profile", "papers", "--out", str(tmp_path / "b"))
    assert code == 2 and "--profile: unknown profile 'papers'" in err
