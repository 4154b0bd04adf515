"""Planners side by side on one scenario: ``fahpnav compare``.

Each planner runs the exact run (noise 0, seed 0) and ``seeds`` noise runs (seeds 0..K-1 at
the scenario's noise), each from a fresh planner, in the same simulator (same dt, same
continuous collision checks on the true state). A planner that raises (e.g. ORCA without
pyrvo) is reported as failed with the reason; the others still run.

``compare`` computes (no files, no figures); ``markdown_table`` formats; ``write_compare``
writes compare.json, compare.md and compare.png, each atomically.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.errors import InputError
from ..io.files import atomic_write, jsonable, write_json
from ..planners.registry import PLANNERS, planner_for, planner_keys
from .metrics import ci95, row
from .run import PATH_NOTE, panel_title, timed_run

__all__ = ["Comparison", "parse_planners", "compare", "markdown_table", "write_compare"]


@dataclass
class Comparison:
    scenario: str
    noise: float
    seeds: int
    rows: list[dict]                                   # one per planner, JSON-ready
    exact: dict = field(default_factory=dict)          # planner -> exact SimResult

    def to_dict(self) -> dict:
        return {"scenario": self.scenario, "noise": self.noise, "seeds": self.seeds,
                "planners": self.rows}


def parse_planners(text: str) -> list[str]:
    """``"fahp-cgt,orca"`` -> names; unknown or repeated names raise InputError (one line)."""
    names = [p.strip() for p in str(text).split(",") if p.strip()]
    if not names:
        raise InputError(f"--planners: no planner given; choose from {', '.join(PLANNERS)}")
    bad = [p for p in names if p not in PLANNERS]
    if bad:
        raise InputError(f"--planners: unknown planner {bad[0]!r}; choose from "
                         f"{', '.join(PLANNERS)}")
    dup = sorted({p for p in names if names.count(p) > 1})
    if dup:
        raise InputError(f"--planners: planner {dup[0]!r} is listed twice")
    return names


def _stats(values) -> dict:
    """mean, population std, n and the 95% CI half-width (``metrics.ci95``) of the values
    that exist."""
    v = [x for x in values if x is not None]
    if not v:
        return {"mean": None, "std": None, "n": 0, "ci95": None}
    return {"mean": float(np.mean(v)), "std": float(np.std(v)), "n": len(v),
            "ci95": ci95(v)[1]}


#: Per-run metrics of the seeds summarised in a compare row (besides the exact run's).
SEED_METRICS = ("mean_increase_pct", "makespan_ratio", "success_rate", "spl",
                "extra_time_p90", "min_time_to_collision")


def _aggregate(exact, seeded) -> dict:
    """exact, seeded: (SimResult, Timing) pairs; the figures come from the rows of
    ``metrics.row`` (the sweep's schema)."""
    runs = [row(r, t) for r, t in [exact] + seeded]
    seps = [r["min_separation"] for r in runs if r["min_separation"] is not None]
    out: dict = {
        "runs": len(runs),
        "success_rate": float(np.mean([r["success"] for r in runs])),
        "collisions": int(sum(r["collisions"] for r in runs)),
        "obstacle_collisions": int(sum(r["obstacle_collisions"] for r in runs)),
        "deepest_overlap": float(max(r["deepest_overlap"] for r in runs)),
        "min_separation": float(min(seps)) if seps else None,
        "stuck": int(sum(r["stuck"] for r in runs)),
        "timed_out": int(sum(r["timed_out"] for r in runs)),
        "us_per_robot_step": float(np.mean([r["us_per_robot_step"] for r in runs])),
    }
    for m in SEED_METRICS:
        short = m.replace("mean_", "")
        out[f"{short}_exact"] = runs[0][m]
        out[f"{short}_seeds"] = _stats([r[m] for r in runs[1:]])
    return out


def _tick(progress, done, total, name) -> None:
    if progress is not None:
        progress(done, total, name)


def _reason(exc: BaseException) -> str:
    msg = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return msg or type(exc).__name__


def compare(scenario, planners, seeds: int = 5, progress=None,
            params: dict | None = None) -> Comparison:
    """Run every planner (names of ``fahpnav.planners.registry.PLANNERS``) on
    ``scenario``; ``params`` (key -> value) go to each planner that takes the key, on top
    of the scenario's (those its own planner does not take: ``compare --set``)."""
    if int(seeds) < 1:
        raise InputError(f"--seeds: expected an integer >= 1, got {seeds}")
    names = parse_planners(planners if isinstance(planners, str) else ",".join(planners))
    rows: list[dict] = []
    exact_runs: dict = {}
    total = len(names) * (1 + seeds)
    for idx, name in enumerate(names):
        base = idx * (1 + seeds)
        keys = planner_keys(name)
        mine = {k: v for k, v in (params or {}).items() if k in keys}
        try:
            exact = timed_run(scenario, seed=0, noise=0.0,
                              planner=planner_for(scenario, name, **mine))
            _tick(progress, base + 1, total, name)
            seeded = []
            for k in range(seeds):
                seeded.append(timed_run(scenario, seed=k,
                                        planner=planner_for(scenario, name, **mine)))
                _tick(progress, base + k + 2, total, name)
        except Exception as exc:  # a planner that cannot run is a row, not a crash
            _tick(progress, base + 1 + seeds, total, name)
            rows.append({"planner": name, "status": "failed", "reason": _reason(exc)})
            continue
        exact_runs[name] = exact[0]
        rows.append({"planner": name, "status": "ok",
                     # the resolved config in full, as result.json echoes it
                     "config": jsonable(exact[0].planner_config), **_aggregate(exact, seeded),
                     "exact": exact[0].summary() | exact[1].to_dict(),
                     "seeds": [r.summary() | t.to_dict() for r, t in seeded],
                     "stats": jsonable(exact[0].extras)})
    return Comparison(scenario.name, float(scenario.noise), int(seeds), rows, exact_runs)


def _f(x, fmt=".2f") -> str:
    return "-" if x is None else format(x, fmt)


def _ms(st, fmt=".2f") -> str:
    """Mean +- standard deviation; one seed's value alone (no spread was measured)."""
    if not st["n"]:
        return "-"
    if st["n"] == 1:
        return f"{st['mean']:{fmt}}"
    return f"{st['mean']:{fmt}} +- {st['std']:{fmt}}"


HEADER = ("| planner | runs all home, no overlap | robots home, no overlap | collisions "
          "(pairs + obstacle) | min separation | path increase % (arrived): seeds (exact) | "
          "SPL | makespan / straight-line time: seeds (exact) | extra time p90 (s) | "
          "min time to collision (s) | stuck | us / robot-step |")


def _ci(st, fmt=".2f") -> str:
    if not st["n"]:
        return "-"
    half = "" if st["ci95"] is None else f" +- {st['ci95']:{fmt}}"
    return f"{st['mean']:{fmt}}{half}"


def markdown_table(c: Comparison) -> str:
    """The comparison as a Markdown table (also what the CLI prints): seeds as mean +- the
    95% confidence half-width (Student t), the exact run in brackets."""
    cols = HEADER.count("|") - 1
    unit = ""
    if c.exact:
        from ..viz.style import units

        unit = f"; lengths in {units(next(iter(c.exact.values())).scenario)}, times in s"
    lines = [f"{c.scenario}: exact run + {c.seeds} noise seed(s) (sigma {c.noise:g}) per "
             "planner, common random numbers; path figures over the robots that arrived"
             + unit + "; +- is the 95% confidence half-width of the seeds' mean (Student t: "
             "wide at few seeds), the exact run in brackets",
             "", HEADER, "|" + "---|" * cols]
    for r in c.rows:
        if r["status"] != "ok":
            lines.append(f"| {r['planner']} | failed: {r['reason']} |" + "  |" * (cols - 2))
            continue
        ok = round(r["success_rate"] * r["runs"])
        lines.append(
            f"| {r['planner']} | {ok}/{r['runs']} ({100 * r['success_rate']:.0f}%) | "
            f"{_ci(r['success_rate_seeds'], '.3f')} ({_f(r['success_rate_exact'], '.3f')}) | "
            f"{r['collisions']} + {r['obstacle_collisions']} | {_f(r['min_separation'])} | "
            f"{_ci(r['increase_pct_seeds'])} ({_f(r['increase_pct_exact'])}) | "
            f"{_ci(r['spl_seeds'], '.3f')} | "
            f"{_ci(r['makespan_ratio_seeds'])} ({_f(r['makespan_ratio_exact'])}) | "
            f"{_ci(r['extra_time_p90_seeds'])} | {_ci(r['min_time_to_collision_seeds'])} | "
            f"{r['stuck']} | {r['us_per_robot_step']:.1f} |")
    return "\n".join(lines)


def write_compare(c: Comparison, out) -> None:
    """DIR/compare.json (every number), compare.md (the table), compare.png (the exact runs'
    trajectories, one panel per planner that ran), each written atomically."""
    from pathlib import Path

    from ..viz.trajectories import blank_figure, plot_results, save_figure

    out = Path(out)
    write_json(out / "compare.json", jsonable(c.to_dict()))
    with atomic_write(out / "compare.md") as fh:
        fh.write("# fahpnav compare\n\n" + markdown_table(c) + "\n\n![trajectories]"
                 "(compare.png)\n")
    results = [c.exact[r["planner"]] for r in c.rows if r["planner"] in c.exact]
    if results:
        titles = [f"{res.planner}: {panel_title(res)}" for res in results]
        fig = plot_results(results, titles=titles, ncols=len(results),
                           suptitle=f"{results[0].scenario.name}: the exact runs (noise 0)\n"
                                    f"{PATH_NOTE}")
    else:
        fig = blank_figure("no planner ran")
    save_figure(fig, out / "compare.png")
