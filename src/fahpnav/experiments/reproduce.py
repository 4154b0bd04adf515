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

import collections
import functools
from pathlib import Path

import numpy as np

from ..io.scenarios import load_scenario
from ..planners.registry import planner_for
from .executors import make_executor
from .paper import PAPER, PAPER_UNIT, SIM1_VARIANTS, VARIANTS
from .paper import variants as _variants
from .progress import Bar
from .run import alone_paths, run_scenario

__all__ = ["PAPER", "reproduce", "VARIANTS", "SIM1_VARIANTS", "PAPER_UNIT"]

@functools.lru_cache(maxsize=64)
def _scenario(name: str, profile: str | None = None, kinematics: str = "holonomic"):
    """A bundled scenario (frozen) read once per process: every job of it parsed it anew."""
    s = load_scenario(name).with_kinematics(kinematics)
    return s if profile is None else s.with_planner(profile=profile)


@functools.lru_cache(maxsize=256)
def _solo(name: str, label: str, profile: str | None, kin: str) -> tuple:
    """What a column's alone runs depend on beyond the scenario: its planner and its
    resolved config but the fields a robot alone never uses (``Config.solo_key``). Columns
    that differ only in the game's settings (our rule columns; under ``--profile paper``
    also ours and the paper's) share their alone runs."""
    planner, params = _variants(name)[label]
    base = getattr(planner_for(_scenario(name, profile, kin), planner, **params), "base", None)
    return planner, () if base is None else base.solo_key()  # None: a planner without a config


def _one_run(job):
    """One job: ``(kind, scenario, column label, k, profile, kinematics)`` with k = 0 the
    exact run and k >= 1 noise seed k - 1. ``kind`` ``run``: the run, a ``SimResult``;
    ``alone``: Sim III's paths of each robot driving alone, same planner, parameters and
    noise (Table 8), an array. Returns ``(job, output, None)`` or ``(job, None, error)``
    (a planner that fails is a cell, not a crash)."""
    kind, name, label, k, profile, kin = job
    planner, params = _variants(name)[label]
    try:
        s = _scenario(name, profile, kin)
        seed, noise = (0, 0.0) if k == 0 else (k - 1, None)
        if kind == "alone":  # the run's own noise: none for the exact run
            return job, alone_paths(s.with_(noise=0.0) if k == 0 else s, seed, planner,
                                    params), None
        return job, run_scenario(s, seed=seed, noise=noise,
                                 planner=planner_for(s, planner, **params)), None
    except Exception as exc:  # noqa: BLE001 - reported, the others still run
        return job, None, str(exc).splitlines()[0] if str(exc) else type(exc).__name__


def _alone_job(job: tuple) -> tuple | None:
    """A Sim III run's alone job: the same scenario, noise run, profile and kinematics, for
    the first column with the run's ``_solo`` (its label stands for them all)."""
    _, name, label, k, profile, kin = job
    if not name.startswith("sim3"):
        return None
    mine = _solo(name, label, profile, kin)
    first = next(c for c in _variants(name) if _solo(name, c, profile, kin) == mine)
    return ("alone", name, first, k, profile, kin)


def _jobs(names, seeds: int, profile, kins) -> list[tuple]:
    """Every run and every distinct alone job; the longest first (the alone jobs, then
    Sim III's runs, then the other scenarios by their number of robots, most first), so
    the last to finish are short and neither core waits long at the end: a scenario's
    figure is drawn once its runs are in, and sim2-12's (the largest, 1.2 s) was drawn
    last, by one core while the other had nothing left (docs/benchmarks.md)."""
    runs = [("run", n, label, k, profile, kin) for kin in kins for n in names
            for label in _variants(n) for k in range(1 + seeds)]
    alone = dict.fromkeys(a for a in map(_alone_job, runs) if a is not None)
    return sorted([*alone, *runs], key=lambda j: (j[0] != "alone", not j[1].startswith("sim3"),
                                                  -_scenario(j[1]).n))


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
    jobs = _jobs(names, seeds, profile, kins)
    book = _Book(names, seeds, profile, jobs)
    with make_executor("local", workers) as pool:
        with Bar(len(jobs), "reproduce", progress) as bar:
            for job, output, err in pool.map_unordered(_task, book.feed(jobs)):
                if book.take(job, output, err):
                    bar.step(f"{job[1]} {job[2].split(' ')[0]}" + (" alone" if job[0] ==
                                                                    "alone" else ""))
        # the figures that became ready after the last run was handed out
        for job, output, err in pool.map_unordered(_task, list(book.ready)):
            book.take(job, output, err)
        out.mkdir(parents=True, exist_ok=True)  # only now: a failed or stopped run leaves none
        return write_report(out, names, book.cells, seeds, profile, kins, pool, book.drawn)


def _task(item):
    """A pool's job: a run or alone job (``_one_run``), or ``("figure", figure job)``
    (``report.draw_figure``: the PNG bytes, drawn while other runs go on)."""
    if item[0] == "figure":
        from .report import draw_figure

        return item, draw_figure(item[1])[1], None
    return _one_run(item)


class _Book:
    """What ``reproduce`` has: the jobs' outputs, the cells of every scenario whose jobs
    have all come in, the figures drawn, and ``ready``, the figure jobs whose scenarios are
    all complete and that are not yet handed out (``feed`` hands them out first)."""

    def __init__(self, names, seeds: int, profile, jobs):
        self.names, self.seeds, self.profile = names, seeds, profile
        self.done: dict = {}
        self.cells: dict = {}
        self.drawn: dict[str, bytes] = {}
        self.left = collections.Counter((j[1], j[5]) for j in jobs)  # (scenario, kin)
        self.ready: collections.deque = collections.deque()
        self.queued: set[str] = set()

    def feed(self, jobs):
        runs = iter(jobs)
        while True:
            if self.ready:
                yield self.ready.popleft()
            elif (job := next(runs, None)) is not None:
                yield job
            else:
                return

    def take(self, job, output, err) -> bool:
        """Store one job's output; True for a run or alone job (a figure: False)."""
        if job[0] == "figure":
            self.drawn[job[1][0]] = output
            return False
        self.done[job] = (output, err)
        key = (job[1], job[5])
        self.left[key] -= 1
        if not self.left[key]:
            self._complete(*key)
        return True

    def runs(self, name, label, kin):
        """A cell's ``[(result, alone, error)]``, exact run first."""
        out = []
        for k in range(1 + self.seeds):
            job = ("run", name, label, k, self.profile, kin)
            res, err = self.done[job]
            alone, alone_err = self.done.get(_alone_job(job), (None, None))
            out.append((res, alone, err or alone_err))
        return out

    def _complete(self, name, kin) -> None:
        from .report import figure_jobs

        for label in _variants(name):
            self.cells[name, label, kin] = _cell(name, self.runs(name, label, kin))
        for fig in figure_jobs(self.names, self.cells, kin):
            if fig[0] not in self.queued and all(not self.left[n, kin] for n in fig[1]):
                self.queued.add(fig[0])
                self.ready.append(("figure", fig))
