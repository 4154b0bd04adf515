"""The reproduction behind ``fahpnav reproduce`` and ``make demo``.

Every paper scenario runs, in one simulator and on common random numbers, with our planner
(its default, and under each other arbitration rule), the paper's method as printed
(``profile: paper``), FAHP alone (no game), ORCA and HRVO: the exact run and ``seeds``
noise runs, with holonomic robots (the paper's), unicycles (``fahpnav.sim.kinematics``) or
both. The paper's figures (single runs) are quoted beside ours. ``reproduce``
computes and writes (``fahpnav.experiments.report`` lays out report.md, report.html and
results.json); it returns the summary table.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.scenarios import load_scenario
from ..planners.registry import planner_for
from .executors import make_executor
from .paper import PAPER, PAPER_UNIT, SIM1_VARIANTS, VARIANTS
from .progress import Bar
from .run import alone_paths, run_scenario

__all__ = ["PAPER", "reproduce", "VARIANTS", "SIM1_VARIANTS", "PAPER_UNIT"]

def _variants(name: str) -> dict:
    return SIM1_VARIANTS if name.startswith("sim1") else VARIANTS


def _scenario(name: str, profile: str | None = None, kinematics: str = "holonomic"):
    s = load_scenario(name).with_kinematics(kinematics)
    return s if profile is None else s.with_planner(profile=profile)


def _one_run(job):
    """One run: ``(scenario, column label, k, profile, kinematics)`` with k = 0 the exact
    run and
    k >= 1 noise seed k - 1. Returns ``(job, result, alone, None)`` or ``(job, None, None,
    error)`` (a planner that fails is a cell, not a crash); ``alone``: Sim III's paths of
    each robot driving alone, same planner, parameters and noise seed (Table 8)."""
    name, label, k, profile, kin = job
    planner, params = _variants(name)[label]
    try:
        s = _scenario(name, profile, kin)
        seed, noise = (0, 0.0) if k == 0 else (k - 1, None)
        res = run_scenario(s, seed=seed, noise=noise, planner=planner_for(s, planner, **params))
        alone = (alone_paths(s.with_(noise=res.noise), seed, planner, params)
                 if name.startswith("sim3") else None)
    except Exception as exc:  # noqa: BLE001 - reported, the others still run
        return job, None, None, str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return job, res, alone, None


def metric(name: str, res, alone=None) -> float | None:
    """The scenario's headline number over the robots that arrived (None if none): Sim I,
    the path length; Sim II, the mean increase over the straight line; Sim III, the mean
    increase over each robot's FAHP-alone path (Table 8)."""
    ok = res.arrived.copy()
    if alone is not None:
        ok &= np.isfinite(alone)
    if not ok.any():
        return None
    if name.startswith("sim1"):
        return float(res.path_length[ok].mean())
    if alone is not None:
        return float(np.mean(100 * (res.path_length[ok] - alone[ok]) / alone[ok]))
    return float(res.increase_pct[ok].mean())


def metric_620(res) -> float | None:
    """Sim II in the paper's unit: the mean of every arrived path's increase over 620 px."""
    ok = res.arrived
    return float(np.mean(100 * (res.path_length[ok] / PAPER_UNIT - 1))) if ok.any() else None


def _cell(name: str, runs):
    """A cell's numbers from its runs ``[(result, alone, error)]`` (exact run first)."""
    for _, _, err in runs:
        if err is not None:
            return {"status": "failed", "reason": err}
    results = [r for r, _, _ in runs]

    def one(r, a):
        out = r.summary() | {"metric": metric(name, r, a)}
        if name.startswith("sim2"):
            out["metric_620"] = metric_620(r)
        return out

    rows = [one(r, a) for r, a, _ in runs]
    cell = {
        "status": "ok", "exact": rows[0], "seeds": rows[1:], "runs": len(rows),
        "success": sum(r.success and not r.stuck.any() for r in results),
        "collisions": sum(r["collisions"] + r["obstacle_collisions"] for r in rows),
        "result": results[0],
    }
    if runs[0][1] is not None:  # Sim III: the exact run's paths alone
        cell["alone_path_length_exact"] = [float(x) for x in runs[0][1]]
    return cell


def reproduce(out, seeds: int = 5, progress: bool = True, scenarios=None,
              workers: int | None = None, profile: str | None = None,
              kinematics=("holonomic",)) -> str:
    """Run the paper's scenarios; write the report; return the Markdown summary table.

    ``profile``: a planner profile for every column (default: each column's own; the
    'paper as printed' column is always the paper's). The runs go to ``workers`` processes
    (default: one per core; 1: this process); every run is seeded, so the numbers do not
    depend on how many. ``kinematics``: the robots' models, one table each."""
    from .report import write_report

    out = Path(out)
    names = list(scenarios or PAPER)
    kins = tuple(kinematics)
    jobs = [(n, label, k, profile, kin) for kin in kins for n in names
            for label in _variants(n) for k in range(1 + seeds)]
    # the longest first (Sim III also drives each robot alone): the last runs to finish
    # are short ones, so neither core waits long for the other at the end
    jobs.sort(key=lambda j: not j[0].startswith("sim3"))
    done = {}
    with make_executor("local", workers) as pool:
        with Bar(len(jobs), "reproduce", progress) as bar:
            for job, res, alone, err in pool.map_unordered(_one_run, jobs):
                done[job] = (res, alone, err)
                bar.step(f"{job[0]} {job[1].split(' ')[0]}")
        cells = {(name, label, kin): _cell(name, [done[(name, label, k, profile, kin)]
                                                  for k in range(1 + seeds)])
                 for kin in kins for name in names for label in _variants(name)}
        out.mkdir(parents=True, exist_ok=True)  # only now: a failed or stopped run leaves none
        return write_report(out, names, cells, seeds, profile, kins, pool)  # figures too
