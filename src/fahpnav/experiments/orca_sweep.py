"""The ORCA parameter sweep of docs/orca.md: exact runs of every setting of a grid on the
Sim II swaps, ranked fairly (``python -m fahpnav.experiments.orca_sweep`` regenerates the
table). The chosen setting is ``OrcaPlanner``'s default."""

from __future__ import annotations

import itertools

import numpy as np

from ..io.scenarios import load_scenario
from ..planners.orca import OrcaConfig, OrcaPlanner
from .run import run_scenario

__all__ = ["sweep", "sweep_table", "robustness", "SWEEP_GRID", "SWEEP_SCENARIOS"]

SWEEP_SCENARIOS = ("sim2-2", "sim2-4", "sim2-8", "sim2-12")
SWEEP_GRID = {"time_horizon": (1.0, 2.0, 5.0), "neighbor_dist": (5.0, 10.0),
              "max_neighbors": (10, 100), "perturb": (0.0, 0.01),
              "radius_margin": (0.0, "d_min")}


def _run(name: str, params: dict, dt: float | None = None) -> dict:
    """One exact run (noise 0, seed 0) of ORCA with ``params`` (time_horizon_obst defaults
    to time_horizon) on the bundled scenario ``name``; its summary numbers."""
    s = load_scenario(name)
    if dt is not None:
        s = s.with_(dt=dt)
    p = dict(params)
    p.setdefault("time_horizon_obst", p["time_horizon"])
    res = run_scenario(s, seed=0, noise=0.0, planner=OrcaPlanner(OrcaConfig.from_params(p, "orca")))
    sm = res.summary()
    return {"scenario": name, "dt": s.dt, "arrived": sm["arrived"], "robots": sm["robots"],
            "all_arrived": sm["arrived"] == sm["robots"], "collisions": sm["collisions"],
            "obstacle_collisions": sm["obstacle_collisions"],
            "deepest_overlap": sm["deepest_overlap"], "min_separation": sm["min_separation"],
            "mean_increase_pct": sm["mean_increase_pct"], "makespan_ratio": sm["makespan_ratio"],
            "stuck": len(sm["stuck"]), "success": sm["success"]}


def _rank(entry) -> tuple:
    """The fair choice: fewest scenarios failed (success = all arrive, no collision), then
    least mean makespan / straight-line-time ratio (a run where not all arrive counts
    1e6), then least mean path increase."""
    runs = entry["runs"]
    fails = sum(not r["success"] for r in runs)
    ratio = sum(r["makespan_ratio"] if r["makespan_ratio"] is not None else 1e6 for r in runs)
    path = sum(r["mean_increase_pct"] or 0.0 for r in runs)  # ranked after failures
    return (fails, ratio / len(runs), path / len(runs))


def sweep(scenarios=SWEEP_SCENARIOS, grid=None, progress=None) -> dict:
    """Exact runs of every setting of ``grid`` on ``scenarios`` at each scenario's dt; the
    best setting (``_rank``; ties: the first in grid order) rerun at ORCA's native
    dt = 0.1 s."""
    grid = grid or SWEEP_GRID
    keys = list(grid)
    combos = list(itertools.product(*(grid[k] for k in keys)))
    entries: list[dict] = []
    for values in combos:
        params: dict = dict(zip(keys, values, strict=True))
        entries.append({"params": params, "runs": [_run(name, params) for name in scenarios]})
        if progress:
            progress(len(entries), len(combos))
    best = min(entries, key=_rank)
    native = [_run(name, best["params"], dt=0.1) for name in scenarios]
    return {"scenarios": list(scenarios), "entries": entries, "best": best["params"],
            "native_dt": native}


def _cell(r) -> str:
    ok = "all" if r["all_arrived"] else f"{r['arrived']}/{r['robots']}"
    col = r["collisions"] + r["obstacle_collisions"]
    ov = f" ({r['deepest_overlap']:.2g})" if col else ""
    ratio = "-" if r["makespan_ratio"] is None else f"{r['makespan_ratio']:.2f}"
    inc = "-" if r["mean_increase_pct"] is None else f"{r['mean_increase_pct']:.2f}%"
    return f"{ok}, {col}{ov}, {inc}, x{ratio}"


def robustness(params: dict, scenarios=SWEEP_SCENARIOS, seeds: int = 10) -> str:
    """Markdown: ``params`` over ``seeds`` seeds, exact (only the perturbation differs) and
    at the scenario's noise: successes, collision pairs, makespan ratio mean +- std."""
    lines = ["| scenario | runs | successes | collision pairs | makespan ratio (arrived runs) |",
             "|---|---|---|---|---|"]
    for name in scenarios:
        s = load_scenario(name)
        for label, noise in (("exact", 0.0), (f"noise {s.noise:g}", None)):
            cfg = OrcaConfig.from_params(params, "orca")
            sums = [run_scenario(s, seed=k, noise=noise, planner=OrcaPlanner(cfg)).summary()
                    for k in range(seeds)]
            ratios = np.array([m["makespan_ratio"] for m in sums
                               if m["makespan_ratio"] is not None])
            rs = f"{ratios.mean():.2f} +- {ratios.std():.2f} ({len(ratios)})" \
                if len(ratios) else "-"
            lines.append(f"| {name} | {label}, seeds 0-{seeds - 1} | "
                         f"{sum(m['success'] for m in sums)}/{seeds} | "
                         f"{sum(m['collisions'] for m in sums)} | {rs} |")
    return "\n".join(lines)


def _margin(p) -> str:
    m = p.get("radius_margin", "d_min")
    return "d_min" if m == "d_min" else f"{m:g}"


def sweep_table(result: dict, top: int | None = None) -> str:
    """Markdown: one row per setting, best first (``top`` rows if given). Cells: arrived,
    collisions (robot pairs + obstacle hits, deepest overlap px), mean path increase,
    makespan / straight-line time."""
    names = result["scenarios"]
    lines = ["| T (s) | nbr dist (R) | max nbrs | perturb | radius margin | "
             + " | ".join(names) + " | all succeed |", "|" + "---|" * (6 + len(names))]
    best = result["best"]
    rows = sorted(result["entries"], key=_rank)
    for e in rows[:top] if top else rows:
        p = e["params"]
        mark = " **chosen**" if p == best else ""
        lines.append(f"| {p['time_horizon']:g} | {p['neighbor_dist']:g} | "
                     f"{p['max_neighbors']} | {p['perturb']:g} | {_margin(p)} | "
                     + " | ".join(_cell(r) for r in e["runs"])
                     + f" | {'yes' if _rank(e)[0] == 0 else 'no'}{mark} |")
    lines += ["", "The chosen setting at ORCA's native dt = 0.1 s (reference only): "
              + "; ".join(f"{r['scenario']}: {_cell(r)}" for r in result["native_dt"])]
    return "\n".join(lines)


def main(argv=None) -> int:  # pragma: no cover - the benchmark, not a test
    import argparse
    import json
    import sys

    ap = argparse.ArgumentParser(prog="python -m fahpnav.experiments.orca_sweep",
                                 description="ORCA parameter sweep of docs/orca.md")
    ap.add_argument("--radius-margin", help="fix the radius margin (a number or d_min) "
                    "instead of sweeping {0, d_min}")
    ap.add_argument("--top", type=int, help="print only the best TOP settings")
    ap.add_argument("--json", help="also write every number to this file")
    a = ap.parse_args(argv)
    grid = dict(SWEEP_GRID)
    if a.radius_margin is not None:
        grid["radius_margin"] = (a.radius_margin if a.radius_margin == "d_min"
                                 else float(a.radius_margin),)
    out = sweep(grid=grid, progress=lambda k, n: print(f"\rsetting {k}/{n}", end="",
                                                        file=sys.stderr))
    print(file=sys.stderr)
    print(sweep_table(out, a.top))
    if a.json:
        from ..io.files import write_json

        write_json(a.json, out)
    print(f"\nbest: {json.dumps(out['best'])}\n")
    print(robustness(out["best"]))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
