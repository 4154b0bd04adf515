"""A sweep's results on disk, durable run by run, and the aggregate tables.

Layout of the output directory::

    sweep.json           what was asked: the grid's run ids in order, the parameter columns
                         and the metric columns with their kinds, the fahpnav version
                         (``--resume`` refuses a sweep of another version); written
                         durably, once the executor is up
    parts/<run_id>.parquet   one row, written the moment its run finishes
    runs.parquet         every row, in grid order, once the sweep is complete

Durability: a part is written to a temporary file, fsynced, renamed into place and its
directory fsynced (``io.atomic_write(durable=True)``), so it exists whole or not at all, and
once it exists it survives a crash. A run is finished exactly when its id has a part or a row
in runs.parquet: ``--resume`` runs the others, never a finished one. Completion writes
runs.parquet atomically and only then removes the parts; a crash between the two leaves a
row in both, identical, read once (readers take runs.parquet plus the parts, by run id).
Only the sweep's own process writes (workers return rows to it), so one writer, no locks.
"""

from __future__ import annotations

import contextlib
import json
import shutil
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from .._version import __version__
from ..core.errors import ExternalError, InputError
from .files import atomic_write

__all__ = ["SweepStore", "SweepError", "SweepStopped", "param_kinds", "read_rows"]


class SweepError(InputError):
    """A sweep that cannot start or go on because of what was asked (an output directory
    holding something else, another sweep or version to resume, no Ray, an unreachable
    cluster): one line for the CLI, exit code 2."""


class SweepStopped(ExternalError):
    """A sweep stopped by an outside failure (a worker process killed, a Ray task lost):
    the finished runs are kept; one line for the CLI, exit code 1."""

#: The layout of sweep.json and the rows (2: the metric columns are in the manifest).
FORMAT = 2
#: What a sweep writes besides sweep.json and parts/ (removed when ``--force`` starts anew).
OWN_FILES = ("runs.parquet", "aggregate.csv", "aggregate.md")

_ARROW = {"int": pa.int64(), "float": pa.float64(), "bool": pa.bool_(), "str": pa.string(),
          "json": pa.string()}


def _kind(values) -> str:
    """The column type of a parameter's values; None (a planner the key does not reach,
    ``sweep.expand``) is a missing cell of any type."""
    values = [v for v in values if v is not None]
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


def _schema(params, columns: dict) -> pa.Schema:
    fields = [("run_id", pa.string()), ("scenario", pa.string()), ("planner", pa.string()),
              ("seed", pa.int64())]
    fields += [(k, _ARROW[kind]) for k, kind in params]
    fields += [("status", pa.string()), ("error", pa.string())]
    fields += [(k, _ARROW[kind]) for k, kind in columns.items()]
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
        self.columns = dict(manifest["columns"])
        self.schema = _schema(self.params, self.columns)
        self.parts = out / "parts"
        self.fresh = False  # a new sweep (``plan``): nothing of it on disk yet

    @classmethod
    def plan(cls, out, specs, columns: dict, *, resume: bool, describe: dict | None = None,
             force: bool = False) -> SweepStore:
        """The store of a new sweep in an empty (or, ``force``, any) ``out``, or
        (``resume``) of the same sweep already there, by the same fahpnav version; checked,
        nothing written yet (``lay_out`` does that, once the executor is up).
        ``columns``: the metric columns of a row and their kinds (int, float, bool, str)."""
        out = Path(out)
        manifest = {"format": FORMAT, "fahpnav": __version__, **(describe or {}),
                    "params": param_kinds(specs), "columns": dict(columns),
                    "runs": [s.run_id for s in specs]}
        resumed = False
        if out.exists() and not out.is_dir():
            raise SweepError(f"--out {out}: is a file, not a directory")
        if out.is_dir() and any(out.iterdir()) and not force:
            if not resume:
                raise SweepError(f"--out {out}: output directory is not empty: add --resume "
                                 "to continue the sweep in it, --force to start a new one, "
                                 "or choose an empty one")
            try:
                old = json.loads((out / "sweep.json").read_text())
            except (OSError, ValueError):
                raise SweepError(f"--resume: {out} holds no sweep (no readable sweep.json)") \
                    from None
            if old.get("format") != FORMAT:
                raise SweepError(f"--resume: {out} holds a sweep of another format "
                                 f"({old.get('format')!r}); choose an empty directory")
            if old.get("fahpnav") != __version__:
                raise SweepError(f"--resume: {out} holds a sweep of fahpnav "
                                 f"{old.get('fahpnav') or '(version not recorded)'}, this is "
                                 f"{__version__}: its rows could differ; start anew with "
                                 "--force or in another directory")
            if old.get("runs") != manifest["runs"] or old.get("params") != manifest["params"] \
                    or old.get("columns") != manifest["columns"]:
                raise SweepError(f"--resume: {out} holds another sweep (other scenarios, "
                                 "planners, --set values or seeds)")
            manifest, resumed = old, True
        store = cls(out, manifest)
        store.fresh = not resumed
        return store

    def lay_out(self) -> SweepStore:
        """Create the directory: a new sweep's sweep.json (durably) and parts/, the
        previous sweep's files removed first (``force``); a resumed sweep's half-written
        parts removed."""
        if self.fresh:
            for name in (*OWN_FILES, "sweep.json", *self._plots()):
                with contextlib.suppress(FileNotFoundError):
                    (self.out / name).unlink()
            shutil.rmtree(self.parts, ignore_errors=True)
            self.out.mkdir(parents=True, exist_ok=True)
            with atomic_write(self.out / "sweep.json", durable=True) as fh:
                json.dump(self.manifest, fh, indent=2, allow_nan=False)
                fh.write("\n")
        self.parts.mkdir(exist_ok=True)
        for tmp in self.parts.glob(".*.tmp"):  # a write cut short: its run is not finished
            tmp.unlink()
        self.fresh = False
        return self

    def _plots(self) -> list[str]:
        """The figures ``plot-sweep`` drew here of the previous sweep under its default
        names (``Y-vs-X[-by-HUE].png``, Y a metric column): stale beside a new sweep's
        rows, they stayed (a new user's trial); a figure of another name is the user's."""
        if not self.out.is_dir():
            return []
        metrics = set(self.manifest.get("columns", {}))
        return [p.name for p in self.out.glob("*-vs-*.png")
                if p.name.split("-vs-", 1)[0] in metrics]

    @classmethod
    def open(cls, out, specs, columns: dict, *, resume: bool, describe: dict | None = None,
             force: bool = False) -> SweepStore:
        """``plan`` then ``lay_out``."""
        return cls.plan(out, specs, columns, resume=resume, describe=describe,
                        force=force).lay_out()

    def done_ids(self) -> set[str]:
        if self.fresh:
            return set()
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
        byid: dict[str, dict] = {}
        for f in files:
            for r in pq.read_table(f).to_pylist():
                byid.setdefault(r["run_id"], r)
        order = {rid: k for k, rid in enumerate(self.manifest["runs"])}
        return sorted(byid.values(), key=lambda r: order.get(r["run_id"], len(order)))

    def finish(self) -> list[dict]:
        """Compact the parts into runs.parquet (in grid order); return the rows."""
        rows = self.rows()
        if len(rows) != len(self.manifest["runs"]):
            raise SweepError(f"{self.out}: {len(rows)} of {len(self.manifest['runs'])} runs "
                             "recorded; continue with --resume")
        with atomic_write(self.out / "runs.parquet", "wb", durable=True) as fh:
            pq.write_table(pa.Table.from_pylist(rows, schema=self.schema), fh)
        for p in self.parts.glob("*.parquet"):
            p.unlink()
        self.parts.rmdir()
        return rows



def read_rows(out) -> tuple[list[dict], list[str]]:
    """The rows of the sweep in ``out`` (complete or not) and its parameter names."""
    out = Path(out)
    try:
        manifest = json.loads((out / "sweep.json").read_text())
    except (OSError, ValueError):
        raise SweepError(f"{out}: not a sweep directory (no readable sweep.json)") from None
    if manifest.get("format") != FORMAT:
        raise SweepError(f"{out}: a sweep of another format ({manifest.get('format')!r}, this "
                         f"fahpnav reads {FORMAT}): rerun it")
    store = SweepStore(out, manifest)
    return store.rows(), [k for k, _ in store.params]
