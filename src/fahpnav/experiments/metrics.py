"""One results schema and one aggregation, shared by run, compare, reproduce and sweep.

``row(result, timing)`` is the flat record of one run (the sweep's row, the compare and
reproduce cells' source): the ``METRICS`` columns, then the ``TIMING`` ones (measured, kept
out of every aggregate and equality check). ``aggregate`` groups rows by parameter
combination; ``summarise`` gives one group's figures.
"""

from __future__ import annotations

import csv
import io as _io
import math

import numpy as np

__all__ = ["METRICS", "TIMING", "AGG_METRICS", "row", "aggregate", "aggregate_csv",
           "aggregate_markdown", "series", "stats", "ci95"]

#: Metric columns of a row, with their kind (``SimResult.summary`` documents them; path
#: figures are over the robots that arrived, None when none did).
METRICS = {
    "robots": "int", "arrived": "int", "success": "bool", "success_rate": "float",
    "collision_rate": "float", "timeout_rate": "float", "stuck_rate": "float",
    "stuck": "int", "timed_out": "int",
    "collisions": "int", "collision_events": "int", "obstacle_collisions": "int",
    "deepest_overlap": "float", "min_separation": "float", "min_clearance": "float",
    "min_time_to_collision": "float",
    "mean_increase_pct": "float", "mean_path_length": "float", "mean_safety_score": "float",
    "spl": "float", "extra_time_mean": "float", "extra_time_p90": "float", "jerk": "float",
    "total_rotation": "float", "makespan": "float", "makespan_ratio": "float", "steps": "int",
    # the game's counters (fahp-cgt only; None for the other planners)
    "games": "int", "largest_game": "int", "infeasible_games": "int", "inexact_games": "int",
    "inexact_solves": "int",
}
#: Measured times: kept in the rows, left out of the aggregates and of every equality check.
TIMING = {"wall_s": "float", "us_per_robot_step": "float"}
#: The aggregated metrics: all but the fleet size, which is the scenario's, not the run's.
AGG_METRICS = tuple(m for m in METRICS if m != "robots")
_GAME = ("games", "largest_game", "infeasible_games", "inexact_games", "inexact_solves")
_LISTS = ("stuck", "timed_out")  # the summary lists robots; a row counts them


def _f(x):
    x = float(x)
    return x if math.isfinite(x) else None


def row(res, timing=None) -> dict:
    """One run's metric (and, given its ``Timing``, timing) columns, from
    ``SimResult.summary()`` and the planner's counters."""
    sm = res.summary()
    out = {k: (len(sm[k]) if k in _LISTS else sm[k]) for k in METRICS
           if k in sm and k not in _GAME}
    out["min_clearance"] = _f(res.min_clearance.min())
    out.update({k: (int(res.extras[k]) if k in res.extras else None) for k in _GAME})
    if timing is not None:
        out.update(wall_s=timing.wall_s, us_per_robot_step=timing.us_per_robot_step)
    return out


#: Two-sided 95% Student t quantiles by degrees of freedom (scipy.stats.t.ppf(0.975, df)).
def t95(df: int) -> float:
    from scipy.stats import t

    return float(t.ppf(0.975, df))


def ci95(values) -> tuple[float | None, float | None]:
    """(mean, half-width of the 95% confidence interval of the mean: Student t, sample
    std), None where there are no values (half-width None for one value)."""
    v = np.asarray([float(x) for x in values if x is not None], dtype=float)
    if not len(v):
        return None, None
    if len(v) == 1:
        return float(v[0]), None
    return float(v.mean()), float(t95(len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v)))


def stats(values) -> dict:
    v = np.asarray([float(x) for x in values if x is not None], dtype=float)
    if not len(v):
        return {"n": 0, "mean": None, "std": None, "min": None, "max": None}
    return {"n": int(len(v)), "mean": float(v.mean()), "std": float(v.std()),
            "min": float(v.min()), "max": float(v.max())}


def aggregate(rows, keys, metrics=AGG_METRICS) -> list[dict]:
    """One record per parameter combination (``keys``) and metric: how many runs, how many
    failed, and over the finished runs that give the metric (``n``) its mean, population
    std, min and max. Combinations in the order of the rows (grid order)."""
    groups: dict[tuple, list] = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in keys), []).append(r)
    out = []
    for key, rs in groups.items():
        ok = [r for r in rs if r["status"] == "ok"]
        for m in metrics:
            out.append({**dict(zip(keys, key, strict=True)), "metric": m, "runs": len(rs),
                        "failed": len(rs) - len(ok), **stats(r[m] for r in ok)})
    return out


_COLS = ("metric", "runs", "failed", "n", "mean", "std", "min", "max")


def aggregate_csv(agg, keys) -> str:
    """Full precision (``repr`` of each float): equal aggregates give equal files."""
    buf = _io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([*keys, *_COLS])
    for a in agg:
        w.writerow(["" if a[c] is None else a[c] for c in [*keys, *_COLS]])
    return buf.getvalue()


def _md(v) -> str:
    if v is None:
        return "-"
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def aggregate_markdown(agg, keys, rows) -> str:
    head = [*keys, *_COLS]
    lines = ["# fahpnav sweep", "",
             f"{len(rows)} runs. Per parameter combination and metric: runs, failed runs, "
             "then over the finished runs that give the metric (n) the mean, population "
             "std, min and max.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(_md(a[c]) for c in head) + " |" for a in agg]
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        lines += ["", "## Failed runs", "", "| run_id | " + " | ".join(keys) +
                  " | seed | error |", "|" + "---|" * (len(keys) + 3)]
        lines += [f"| {r['run_id']} | " + " | ".join(_md(r[k]) for k in keys) +
                  f" | {r['seed']} | {str(r['error']).replace('|', '/')} |" for r in failed]
    return "\n".join(lines) + "\n"


def series(rows, x: str, y: str, hue: str | None = None) -> list[tuple]:
    """For ``plot-sweep``: per hue value (None without ``hue``), the x values in order
    (numbers sorted, anything else in order of appearance) with the mean, std and n of
    ``y`` over the finished runs at each x (pooled over every other parameter)."""
    # a row without an x value (a planner the swept key did not reach, ``sweep.expand``)
    # has no place on the x axis: left out, and the axis stays numeric
    ok = [r for r in rows if r["status"] == "ok" and r[y] is not None and r[x] is not None]
    xs = list(dict.fromkeys(r[x] for r in ok))
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in xs):
        xs.sort()
    hues = list(dict.fromkeys(r[hue] for r in ok)) if hue else [None]
    out = []
    for h in hues:
        stats_ = [stats(r[y] for r in ok if r[x] == xv and (hue is None or r[hue] == h))
                 for xv in xs]
        keep = [k for k, s in enumerate(stats_) if s["n"]]
        out.append((h, [xs[k] for k in keep], [stats_[k]["mean"] for k in keep],
                    [stats_[k]["std"] for k in keep], [stats_[k]["n"] for k in keep]))
    return out

