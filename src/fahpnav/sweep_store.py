"""A sweep's results on disk, durable run by run, and the aggregate tables.

Layout of the output directory::

    sweep.json           what was asked: the grid's run ids in order, the parameter columns
    parts/<run_id>.parquet   one row, written the moment its run finishes
    runs.parquet         every row, in grid order, once the sweep is complete
    aggregate.csv, aggregate.md   mean, std, min, max per metric per parameter combination

Durability: a part is written to a temporary file, fsynced, renamed into place and its
directory fsynced (``io.atomic_write(durable=True)``), so it exists whole or not at all, and
once it exists it survives a crash. A run is finished exactly when its id has a part or a row
in runs.parquet: ``--resume`` runs the others, never a finished one. Completion writes
runs.parquet atomically and only then removes the parts; a crash between the two leaves a
row in both, identical, read once (readers take runs.parquet plus the parts, by run id).
Only the sweep's own process writes (workers return rows to it), so one writer, no locks.
"""

from __future__ import annotations

import csv
import io as _io
import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from .io import atomic_write, write_json
from .sweep import METRICS, TIMING, SweepError

__all__ = ["SweepStore", "param_kinds", "aggregate", "aggregate_csv", "aggregate_markdown",
           "series", "read_rows"]

_ARROW = {"int": pa.int64(), "float": pa.float64(), "bool": pa.bool_(), "str": pa.string(),
          "json": pa.string()}
#: The aggregated metrics: all but the fleet size, which is the scenario's, not the run's.
AGG_METRICS = tuple(m for m in METRICS if m != "robots")


def _kind(values) -> str:
    if all(isinstance(v, bool) for v in values):
        return "bool"
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return "int"
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
        return "float"
    return "str" if all(isinstance(v, str) for v in values) else "json"


def param_kinds(specs) -> list[list[str]]:
    """[key, kind] per --set parameter: a column type that holds every value given."""
    if not specs:
        return []
    keys = [k for k, _ in specs[0].params]
    return [[k, _kind([dict(s.params)[k] for s in specs])] for k in keys]


def _schema(params) -> pa.Schema:
    fields = [("run_id", pa.string()), ("scenario", pa.string()), ("planner", pa.string()),
              ("seed", pa.int64())]
    fields += [(k, _ARROW[kind]) for k, kind in params]
    fields += [("status", pa.string()), ("error", pa.string())]
    fields += [(k, _ARROW[kind]) for k, kind in (METRICS | TIMING).items()]
    return pa.schema(fields)


def _cell(kind, v):
    if v is None:
        return None
    return json.dumps(v, sort_keys=True) if kind == "json" else float(v) if kind == "float" \
        else v


class SweepStore:
    def __init__(self, out: Path, manifest: dict):
        self.out, self.manifest = out, manifest
        self.params = [tuple(p) for p in manifest["params"]]
        self.schema = _schema(self.params)
        self.parts = out / "parts"

    @classmethod
    def open(cls, out, specs, *, resume: bool, describe: dict | None = None) -> SweepStore:
        """A new sweep in an empty ``out``, or (``resume``) the same sweep already there."""
        out = Path(out)
        manifest = {"format": 1, **(describe or {}), "params": param_kinds(specs),
                    "runs": [s.run_id for s in specs]}
        if out.is_dir() and any(out.iterdir()):
            if not resume:
                raise SweepError(f"output directory {out} is not empty: add --resume to "
                                 "continue the sweep in it, or choose an empty one")
            try:
                old = json.loads((out / "sweep.json").read_text())
            except (OSError, ValueError):
                raise SweepError(f"--resume: {out} holds no sweep (no readable sweep.json)") \
                    from None
            if old.get("runs") != manifest["runs"] or old.get("params") != manifest["params"]:
                raise SweepError(f"--resume: {out} holds another sweep (other scenarios, "
                                 "planners, --set values or seeds)")
            manifest = old
        else:
            out.mkdir(parents=True, exist_ok=True)
            write_json(out / "sweep.json", manifest)
        store = cls(out, manifest)
        store.parts.mkdir(exist_ok=True)
        for tmp in store.parts.glob(".*.tmp"):  # a write cut short: its run is not finished
            tmp.unlink()
        return store

    def done_ids(self) -> set[str]:
        ids = {p.stem for p in self.parts.glob("*.parquet")}
        if (self.out / "runs.parquet").is_file():
            ids |= set(pq.read_table(self.out / "runs.parquet", columns=["run_id"])
                       .column("run_id").to_pylist())
        return ids

    def append(self, row: dict) -> None:
        """Store one finished run durably (see the module docstring)."""
        kinds = dict(self.params)
        cells = {k: (_cell(kinds[k], v) if k in kinds else v) for k, v in row.items()}
        table = pa.Table.from_pylist([cells], schema=self.schema)
        with atomic_write(self.parts / f"{row['run_id']}.parquet", "wb", durable=True) as fh:
            pq.write_table(table, fh)

    def rows(self) -> list[dict]:
        """Every finished row (runs.parquet plus the parts, each id once), in grid order."""
        files = sorted(self.parts.glob("*.parquet"))
        if (self.out / "runs.parquet").is_file():
            files.insert(0, self.out / "runs.parquet")
        byid = {}
        for f in files:
            for r in pq.read_table(f).to_pylist():
                byid.setdefault(r["run_id"], r)
        order = {rid: k for k, rid in enumerate(self.manifest["runs"])}
        return sorted(byid.values(), key=lambda r: order.get(r["run_id"], len(order)))

    def finish(self) -> list[dict]:
        """Compact the parts into runs.parquet, write the aggregates; return the rows."""
        rows = self.rows()
        if len(rows) != len(self.manifest["runs"]):
            raise SweepError(f"{self.out}: {len(rows)} of {len(self.manifest['runs'])} runs "
                             "recorded; continue with --resume")
        with atomic_write(self.out / "runs.parquet", "wb", durable=True) as fh:
            pq.write_table(pa.Table.from_pylist(rows, schema=self.schema), fh)
        for p in self.parts.glob("*.parquet"):
            p.unlink()
        self.parts.rmdir()
        keys = ["scenario", "planner", *[k for k, _ in self.params]]
        agg = aggregate(rows, keys)
        with atomic_write(self.out / "aggregate.csv") as fh:
            fh.write(aggregate_csv(agg, keys))
        with atomic_write(self.out / "aggregate.md") as fh:
            fh.write(aggregate_markdown(agg, keys, rows))
        return rows

    def outputs(self) -> list[str]:
        return ["runs.parquet", "aggregate.csv", "aggregate.md"]


def read_rows(out) -> tuple[list[dict], list[str]]:
    """The rows of the sweep in ``out`` (complete or not) and its parameter names."""
    out = Path(out)
    try:
        manifest = json.loads((out / "sweep.json").read_text())
    except (OSError, ValueError):
        raise SweepError(f"{out}: not a sweep directory (no readable sweep.json)") from None
    store = SweepStore(out, manifest)
    return store.rows(), [k for k, _ in store.params]


# --------------------------------------------------------------------------- aggregates


def _stats(values) -> dict:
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
                        "failed": len(rs) - len(ok), **_stats(r[m] for r in ok)})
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
    ok = [r for r in rows if r["status"] == "ok" and r[y] is not None]
    xs = list(dict.fromkeys(r[x] for r in ok))
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in xs):
        xs.sort()
    hues = list(dict.fromkeys(r[hue] for r in ok)) if hue else [None]
    out = []
    for h in hues:
        stats = [_stats(r[y] for r in ok if r[x] == xv and (hue is None or r[hue] == h))
                 for xv in xs]
        keep = [k for k, s in enumerate(stats) if s["n"]]
        out.append((h, [xs[k] for k in keep], [stats[k]["mean"] for k in keep],
                    [stats[k]["std"] for k in keep], [stats[k]["n"] for k in keep]))
    return out

