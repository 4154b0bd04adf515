"""Ablation (``fahpnav ablate``): every addition of ours to the paper's method, judged on its
own, over seeds.

A *switch* is a planner parameter whose ``fahpnav`` and ``paper`` values differ (the
``paper`` profile's entries, ``FahpCgtConfig.PROFILES``). Two families of variants:

* remove-one: the ``fahpnav`` profile with one switch set to the paper's value;
* add-one: the ``paper`` profile with one switch set to ours.

Each variant runs on every scenario at noise seeds 0..K-1 through the sweep machinery (every
core, progress, resumable). Common random numbers make the comparison paired: a variant
and its base at seed s see the same noise, so the effect of a switch is the mean of the
per-seed differences, with a 95% confidence interval (Student t); an effect is called
significant when that interval excludes 0.
"""

from __future__ import annotations

import csv
import io as _io
import math
from pathlib import Path

import numpy as np

from ..core.errors import InputError
from ..io.scenarios import apply_override, parse_scenario, scenario_mapping
from ..planners.fahp_cgt import PAPER_CGT, FahpCgtConfig
from ..sim.scenario import to_dict
from .metrics import ci95
from .sweep import RunSpec, run_id, run_sweep

__all__ = ["SWITCHES", "variants", "plan", "run_ablation", "summarise", "markdown",
           "to_csv", "ABLATE_METRICS"]

#: The switches, in the order the report lists them: (key, our value, the paper's).
SWITCHES = tuple((k, getattr(FahpCgtConfig(), k), v) for k, v in PAPER_CGT.items())
#: The figures of a variant: (metric, label); the first is the headline.
ABLATE_METRICS = (("mean_increase_pct", "path increase % (arrived)"),
                  ("makespan_ratio", "makespan / straight-line time"),
                  ("success_rate", "robots home, no overlap"),
                  ("collisions", "colliding pairs per run"))


def _value(v):
    return list(v) if isinstance(v, tuple) else v


def variants(profiles=("fahpnav", "paper")) -> list[tuple[str, str, dict]]:
    """(label, base label, planner parameters) per variant; each family's base first."""
    out: list[tuple[str, str, dict]] = []
    if "fahpnav" in profiles:
        out.append(("fahpnav", "fahpnav", {}))
        out += [(f"fahpnav - {k}", "fahpnav", {k: _value(paper)}) for k, _, paper in SWITCHES]
    if "paper" in profiles:
        out.append(("paper", "paper", {"profile": "paper"}))
        out += [(f"paper + {k}", "paper", {"profile": "paper", k: _value(ours)})
                for k, ours, _ in SWITCHES]
    return out


def plan(scenarios, seeds: int, profiles=("fahpnav", "paper")) -> list[RunSpec]:
    """The runs: scenario > variant > seed, each validated (``parse_scenario``)."""
    if int(seeds) < 1:
        raise InputError(f"--seeds: expected an integer >= 1, got {seeds}")
    specs = []
    for ref in scenarios:
        base, _ = scenario_mapping(ref)
        base = apply_override(base, "planner.name", "fahp-cgt")
        for label, _, params in variants(profiles):
            d = base
            for k, v in params.items():
                d = apply_override(d, f"planner.{k}", v)
            s = parse_scenario(d, f"{ref} ({label})")
            content = to_dict(s)
            specs += [RunSpec(run_id(ref, content, "fahp-cgt", (("variant", label),), k), ref,
                              "fahp-cgt", (("variant", label),), k, content)
                      for k in range(int(seeds))]
    return specs


def run_ablation(scenarios, out, *, seeds: int = 10, profiles=("fahpnav", "paper"),
                 workers: int | None = None, resume: bool = False,
                 progress: bool = True, force: bool = False) -> list[dict]:
    """Run (or, ``resume``, finish; ``force``, start anew) the ablation's sweep in
    ``out``/runs; its rows."""
    specs = plan(scenarios, seeds, profiles)
    res = run_sweep(specs, Path(out) / "runs", workers=workers, resume=resume,
                    progress=progress, force=force, label="ablate",
                    describe={"ablate": list(scenarios), "seeds": seeds,
                              "profiles": list(profiles)})
    from ..io.sweep_store import read_rows

    rows, _ = read_rows(res["out"])
    return rows


def _metric(r, m):
    if r["status"] != "ok":
        return None
    return r[m]


def summarise(rows, profiles=("fahpnav", "paper")) -> list[dict]:
    """Per scenario and variant: for each metric the mean and 95% CI over the seeds, and the
    paired effect against the variant's base (mean and CI of the per-seed differences,
    ``significant`` when the interval excludes 0)."""
    base_of = {label: base for label, base, _ in variants(profiles)}
    by: dict[tuple, dict] = {}
    for r in rows:
        by.setdefault((r["scenario"], r["variant"]), {})[r["seed"]] = r
    out: list[dict] = []
    for (scen, label), runs in by.items():
        base = by.get((scen, base_of[label]), {})
        rec = {"scenario": scen, "variant": label, "base": base_of[label], "runs": len(runs),
               "failed": sum(r["status"] != "ok" for r in runs.values())}
        for m, _ in ABLATE_METRICS:
            vals = [_metric(r, m) for r in runs.values()]
            rec[m], rec[m + "_ci"] = ci95(vals)
            rec[m + "_n"] = sum(v is not None for v in vals)
            if label != base_of[label]:
                diffs = [_metric(r, m) - _metric(base[s], m) for s, r in runs.items()
                         if s in base and _metric(r, m) is not None
                         and _metric(base[s], m) is not None]
                d, h = ci95(diffs)
                rec[m + "_effect"], rec[m + "_effect_ci"] = d, h
                rec[m + "_significant"] = (d is not None and h is not None and h > 0
                                           and abs(d) > h)
        out.append(rec)
    return out


def _num(x, fmt=".2f") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else \
        format(x, fmt)


def _pm(mean, half, fmt=".2f") -> str:
    if mean is None:
        return "-"
    return _num(mean, fmt) + ("" if half is None else f" +- {_num(half, fmt)}")


def markdown(summary: list[dict], seeds: int) -> str:
    """One table per scenario: each variant's figures (mean +- 95% CI) and the effect of
    its switch on the path increase and the makespan against its base (paired by seed;
    bold: significant)."""
    one = ("" if seeds > 1 else " With one seed there is no interval: each cell is that "
           "run's figure, each effect one difference, none significant; give --seeds 2 or "
           "more.")
    lines = [f"Over {seeds} noise seed{'s' * (seeds != 1)} per variant, common random numbers "
             "(a variant and its base see the same noise at each seed). Each cell: mean +- 95% "
             "CI (Student t). *Effect*: mean +- 95% CI of the per-seed difference from the "
             "base; **bold** where the interval excludes 0. Path figures over the robots that "
             "arrived." + one, ""]
    for scen in dict.fromkeys(r["scenario"] for r in summary):
        lines += [f"### {scen}", "", "| variant | " + " | ".join(
            lab for _, lab in ABLATE_METRICS) + " | effect on path | effect on makespan |",
            "|---|" + "---|" * (len(ABLATE_METRICS) + 2)]
        for r in (x for x in summary if x["scenario"] == scen):
            cells = [_pm(r[m], r[m + "_ci"], ".3f" if m == "success_rate" else ".2f")
                     for m, _ in ABLATE_METRICS]
            eff = []
            for m in ("mean_increase_pct", "makespan_ratio"):
                if r["variant"] == r["base"]:
                    eff.append("(base)")
                    continue
                t = _pm(r.get(m + "_effect"), r.get(m + "_effect_ci"))
                eff.append(f"**{t}**" if r.get(m + "_significant") else t)
            lines.append(f"| {r['variant']} | " + " | ".join(cells + eff) + " |")
        lines.append("")
    return "\n".join(lines)


def to_csv(summary: list[dict]) -> str:
    """Every field of the summary, full precision."""
    keys = list(dict.fromkeys(k for r in summary for k in r))
    buf = _io.StringIO()
    w = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
    w.writeheader()
    for r in summary:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in keys})
    return buf.getvalue()


def effects(summary: list[dict], metric: str = "mean_increase_pct"):
    """(scenario, variant, effect, CI) rows of the switches (not the bases), for the figure."""
    return [(r["scenario"], r["variant"], r.get(metric + "_effect"),
             r.get(metric + "_effect_ci")) for r in summary if r["variant"] != r["base"]
            and r.get(metric + "_effect") is not None and np.isfinite(r[metric + "_effect"])]
