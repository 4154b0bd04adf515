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

from ..io.files import atomic_write, jsonable, write_json
from ..planners.registry import PLANNERS, planner_for
from .run import timed_run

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
    """``"fahp-cgt,orca"`` -> names; unknown or repeated names raise ValueError (one line)."""
    names = [p.strip() for p in str(text).split(",") if p.strip()]
    if not names:
        raise ValueError(f"--planners: no planner given; choose from {', '.join(PLANNERS)}")
    bad = [p for p in names if p not in PLANNERS]
    if bad:
        raise ValueError(f"unknown planner {bad[0]!r}; choose from {', '.join(PLANNERS)}")
    dup = sorted({p for p in names if names.count(p) > 1})
    if dup:
        raise ValueError(f"planner {dup[0]!r} is listed twice")
    return names


def _stats(values) -> dict:
    v = np.asarray([x for x in values if x is not None], dtype=float)
    if not len(v):
        return {"mean": None, "std": None, "n": 0}
    return {"mean": float(v.mean()), "std": float(v.std()), "n": int(len(v))}


def _aggregate(exact, seeded) -> dict:
    """exact, seeded: (SimResult, Timing) pairs."""
    runs = [exact] + seeded
    sums = [r.summary() for r, _ in runs]
    seps = [s["min_separation"] for s in sums if s["min_separation"] is not None]
    return {
        "runs": len(runs),
        "success_rate": float(np.mean([s["success"] for s in sums])),
        "collisions": int(sum(s["collisions"] for s in sums)),
        "obstacle_collisions": int(sum(s["obstacle_collisions"] for s in sums)),
        "deepest_overlap": float(max(s["deepest_overlap"] for s in sums)),
        "min_separation": float(min(seps)) if seps else None,
        "increase_pct_exact": sums[0]["mean_increase_pct"],
        "increase_pct_seeds": _stats([s["mean_increase_pct"] for s in sums[1:]]),
        "makespan_ratio_exact": sums[0]["makespan_ratio"],
        "makespan_ratio_seeds": _stats([s["makespan_ratio"] for s in sums[1:]]),
        "stuck": int(sum(len(s["stuck"]) for s in sums)),
        "timed_out": int(sum(len(s["timed_out"]) for s in sums)),
        "us_per_robot_step": float(np.mean([t.us_per_robot_step for _, t in runs])),
    }


def _tick(progress, done, total, name) -> None:
    if progress is not None:
        progress(done, total, name)


def _reason(exc: BaseException) -> str:
    msg = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return msg or type(exc).__name__


def compare(scenario, planners, seeds: int = 5, progress=None) -> Comparison:
    """Run every planner (names of ``fahpnav.planners.registry.PLANNERS``) on
    ``scenario``."""
    if int(seeds) < 1:
        raise ValueError(f"--seeds must be >= 1, got {seeds}")
    names = parse_planners(planners if isinstance(planners, str) else ",".join(planners))
    rows: list[dict] = []
    exact_runs: dict = {}
    total = len(names) * (1 + seeds)
    for idx, name in enumerate(names):
        base = idx * (1 + seeds)
        try:
            exact = timed_run(scenario, seed=0, noise=0.0, planner=planner_for(scenario, name))
            _tick(progress, base + 1, total, name)
            seeded = []
            for k in range(seeds):
                seeded.append(timed_run(scenario, seed=k, planner=planner_for(scenario, name)))
                _tick(progress, base + k + 2, total, name)
        except Exception as exc:  # a planner that cannot run is a row, not a crash
            _tick(progress, base + 1 + seeds, total, name)
            rows.append({"planner": name, "status": "failed", "reason": _reason(exc)})
            continue
        exact_runs[name] = exact[0]
        rows.append({"planner": name, "status": "ok", **_aggregate(exact, seeded),
                     "exact": exact[0].summary() | exact[1].to_dict(),
                     "seeds": [r.summary() | t.to_dict() for r, t in seeded],
                     "stats": jsonable(exact[0].extras)})
    return Comparison(scenario.name, float(scenario.noise), int(seeds), rows, exact_runs)


def _f(x, fmt=".2f") -> str:
    return "-" if x is None else format(x, fmt)


def _ms(st, fmt=".2f") -> str:
    if not st["n"]:
        return "-"
    return f"{st['mean']:{fmt}} +- {st['std']:{fmt}}"


HEADER = ("| planner | success | collisions (pairs + obstacle) | deepest overlap | "
          "min separation | path increase %: seeds (exact) | makespan ratio: seeds (exact) | "
          "stuck | us / robot-step |")


def markdown_table(c: Comparison) -> str:
    """The comparison as a Markdown table (also what the CLI prints)."""
    lines = [f"{c.scenario}: exact run + {c.seeds} noise seed(s) (sigma {c.noise:g}) per "
             "planner; success = all arrived, no collision", "", HEADER,
             "|---|---|---|---|---|---|---|---|---|"]
    for r in c.rows:
        if r["status"] != "ok":
            lines.append(f"| {r['planner']} | failed: {r['reason']} |  |  |  |  |  |  |  |")
            continue
        ok = round(r["success_rate"] * r["runs"])
        lines.append(
            f"| {r['planner']} | {ok}/{r['runs']} ({100 * r['success_rate']:.0f}%) | "
            f"{r['collisions']} + {r['obstacle_collisions']} | "
            f"{_f(r['deepest_overlap'], '.3g')} | {_f(r['min_separation'])} | "
            f"{_ms(r['increase_pct_seeds'])} ({_f(r['increase_pct_exact'])}) | "
            f"{_ms(r['makespan_ratio_seeds'])} ({_f(r['makespan_ratio_exact'])}) | "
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
        titles = [f"{res.planner}: {'success' if res.success else 'FAIL'}, "
                  f"path {res.summary()['mean_increase_pct']:+.2f}%" for res in results]
        fig = plot_results(results, titles=titles, ncols=len(results))
    else:
        fig = blank_figure("no planner ran")
    save_figure(fig, out / "compare.png")
