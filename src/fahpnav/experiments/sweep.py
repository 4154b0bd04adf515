"""Parameter sweeps: the cartesian product of scenarios x planners x ``--set`` values x seeds.

Pure parts: ``parse_set`` reads one ``--set key=v1,v2`` argument, ``apply_override`` puts a
dotted name into a scenario mapping as written, ``expand`` builds the grid (every point
validated by ``fahpnav.io.parse_scenario`` before anything runs, every run named by its
identity hash); ``fahpnav.experiments.metrics.row`` turns one run into one row. Edges:
``execute`` (one run, in a worker: a run that raises becomes a failed row with its error),
the executors (in-process, a local process pool, or Ray) and ``run_sweep``, which hands
every finished row to ``fahpnav.io.sweep_store`` as it arrives and writes the aggregates
(``fahpnav.experiments.metrics``) at the end.

Runs are deterministic: a run's row depends only on its scenario, planner, parameters and
seed (the simulator draws all noise from ``numpy.random.default_rng(seed)``), so any executor
and any worker count give the same rows; only the timing columns differ.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import re
import time
from dataclasses import dataclass

from ..core.errors import InputError
from ..io.files import atomic_write
from ..io.scenarios import apply_override, parse_scenario
from ..io.sweep_store import SweepError, SweepStore
from ..planners.registry import PLANNERS, planner_keys
from ..sim.scenario import to_dict
from .executors import make_executor
from .metrics import METRICS, TIMING, aggregate, aggregate_csv, aggregate_markdown, row
from .progress import Bar
from .run import timed_run

__all__ = ["RunSpec", "SweepError", "parse_set", "apply_override", "expand", "run_id",
           "execute", "run_sweep", "METRICS", "TIMING", "FIXED", "OUTPUTS"]

#: Row columns before the parameters (the metric columns come after them).
FIXED = ("run_id", "scenario", "planner", "seed")
#: What a finished sweep writes besides sweep.json.
OUTPUTS = ("runs.parquet", "aggregate.csv", "aggregate.md")
_KEY = re.compile(r"[A-Za-z_]\w*(\.\w+)*")


@dataclass(frozen=True, eq=False)
class RunSpec:
    run_id: str
    scenario: str                            # the reference as given: bundled name or path
    planner: str
    params: tuple[tuple[str, object], ...]   # (dotted key, value) in --set order
    seed: int
    content: dict                            # the validated scenario (to_dict): what runs


# --------------------------------------------------------------------------- the grid


def _split_top(text: str) -> list[str]:
    """Split on commas outside brackets and quotes: ``[1,2],'a,b',3`` -> three values."""
    out: list[str] = []
    cur: list[str] = []
    depth, quote = 0, None
    for ch in text:
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            out.append("".join(cur).strip())
            cur = []
            continue
        cur.append(ch)
    if quote or depth:
        raise InputError(f"unbalanced {'quote' if quote else 'brackets'} in {text!r}")
    return out + ["".join(cur).strip()]


def _value(token: str):
    for conv in (int, float):
        try:
            return conv(token)
        except ValueError:
            pass
    import yaml

    try:
        value = yaml.safe_load(token)
        json.dumps(value)
    except yaml.YAMLError:
        raise InputError(f"cannot read the value {token!r}") from None
    except TypeError:  # YAML's dates and the like: the text as written
        return token
    return value


def parse_set(text: str) -> tuple[str, list]:
    """``"fahp.spread=0.5,1,2"`` -> ``("fahp.spread", [0.5, 1, 2])``. Values are numbers,
    words, or YAML (``[[1,2,4],...]``, ``'1,2,4;1/2,1,1;1/4,1,1'``); commas inside brackets
    or quotes do not split, nor do they in a bare preference matrix as rows (a
    ``*.preference`` value with ``;`` and no quotes or brackets:
    ``fahp.preference=1,2,4;1/2,1,1;1/4,1,1`` is one value)."""
    key, sep, rest = str(text).partition("=")
    key = key.strip()
    if not sep or not key:
        raise InputError(f"--set {text!r}: expected key=value[,value...]")
    if not _KEY.fullmatch(key):
        raise InputError(f"--set {key!r}: expected a dotted name such as planner.rule")
    if key in FIXED or key in METRICS or key in TIMING or key == "planner.name":
        raise InputError(f"--set {key}: not a scenario parameter here"
                         + ("; give planners with --planners" if key.startswith("planner")
                            else ""))
    if key.endswith(".preference") and ";" in rest and not any(c in rest for c in "'\"[{"):
        # a matrix as rows, --preference's form ('1,2,4;1/2,1,1;1/4,1,1'): one value,
        # not seven (a new user's trial); several matrices are quoted each
        tokens = [rest.strip()]
    else:
        try:
            tokens = _split_top(rest)
        except ValueError as exc:
            raise InputError(f"--set {key}: {exc}") from None
    if any(t == "" for t in tokens):
        raise InputError(f"--set {key}: empty value in {rest!r}")
    try:
        values = [_value(t) for t in tokens]
    except ValueError as exc:
        raise InputError(f"--set {key}: {exc}") from None
    seen = [json.dumps(float(v) if isinstance(v, int | float) and not isinstance(v, bool)
                       else v, sort_keys=True) for v in values]  # 1 and 1.0 are one value
    dup = next((t for t, s in zip(tokens, seen, strict=True) if seen.count(s) > 1), None)
    if dup is not None:
        raise InputError(f"--set {key}: the value {dup} is listed twice")
    return key, values


def run_id(scenario: str, content: dict, planner: str, params, seed: int) -> str:
    """A run's identity: the hash of its scenario (name and validated content), planner,
    parameters and seed. Same inputs, same id, on any machine."""
    blob = json.dumps({"scenario": scenario, "content": content, "planner": planner,
                       "params": [[k, v] for k, v in params], "seed": int(seed)},
                      sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _takes(planner: str, key: str) -> bool:
    """Whether the dotted ``key`` reaches ``planner``: a ``planner.K`` or ``fahp.K`` key
    only if the planner has a parameter K; any other key reaches every planner."""
    section, _, rest = key.partition(".")
    if section not in ("planner", "fahp") or planner not in PLANNERS:
        return True
    return rest.split(".")[0] in planner_keys(planner)


def expand(bases, sets, seeds: int, planners=None) -> list[RunSpec]:
    """The grid, in order scenario > planner > --set values (in the order given) > seed.

    ``bases``: (reference, mapping as written); ``sets``: (key, values) from ``parse_set``;
    ``planners``: names, or None for each scenario's own; seeds run 0..seeds-1. A
    ``planner.K`` or ``fahp.K`` key goes to the planners that take K when another planner
    of the sweep does not (``fahp.spread`` with ``--planners fahp-cgt,orca``, or over
    scenario files of different planners): the others
    run once, their rows holding None for it. Every point is validated here, so a bad
    name or value stops the sweep before any run.
    """
    if int(seeds) < 1:
        raise InputError(f"--seeds: expected an integer >= 1, got {seeds}")
    keys = [k for k, _ in sets]
    dup = next((k for k in keys if keys.count(k) > 1), None)
    if dup:
        raise InputError(f"--set {dup} is given twice; list all its values in one --set")
    runs = []
    points = [(ref, mapping if planner is None else apply_override(mapping, "planner.name",
                                                                   planner))
              for ref, mapping in bases for planner in planners or [None]]
    names = [parse_scenario(b, ref).planner for ref, b in points]
    for (ref, base), name in zip(points, names, strict=True):
        # a planner's or FAHP's key another planner of the sweep takes and this one has
        # not: not applied to it, its rows say None, and its runs are not repeated once
        # per value (README, "Running sweeps")
        given = [not any(_takes(o, k) for o in names) or _takes(name, k) for k in keys]
        axes = [v if g else [None] for (_, v), g in zip(sets, given, strict=True)]
        for combo in itertools.product(*axes):
            params = tuple(zip(keys, combo, strict=True))
            d = base
            for (k, v), g in zip(params, given, strict=True):
                d = apply_override(d, k, v) if g else d
            where = ref + (" with " + ", ".join(f"{k}={v}" for k, v in params)
                           if params else "")
            s = parse_scenario(d, where)
            content = to_dict(s)
            runs += [RunSpec(run_id(ref, content, s.planner, params, k), ref, s.planner,
                             params, k, content) for k in range(int(seeds))]
    ids = [r.run_id for r in runs]
    if len(set(ids)) < len(ids):
        raise InputError("the same run appears twice in the grid (a scenario or planner "
                         "listed twice?)")
    return runs


# --------------------------------------------------------------------------- one run


def execute(spec: RunSpec) -> dict:
    """Run one grid point (in a worker). A run that raises is a row with status 'failed'
    and its error; it never stops the sweep."""
    out = {"run_id": spec.run_id, "scenario": spec.scenario, "planner": spec.planner,
           "seed": spec.seed, **dict(spec.params), "status": "ok", "error": None}
    t0 = time.perf_counter()
    try:
        out.update(row(*timed_run(parse_scenario(spec.content, spec.scenario),
                                   seed=spec.seed)))
    except Exception as exc:  # noqa: BLE001 - recorded as a failed run; the others go on
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        out.update(status="failed", error=type(exc).__name__ + (f": {msg}" if msg else ""),
                   wall_s=time.perf_counter() - t0)
    return out


# --------------------------------------------------------------------------- executing


def run_sweep(specs, out, *, executor: str = "local", workers: int | None = None,
              address: str | None = None, resume: bool = False, progress: bool = True,
              describe: dict | None = None, force: bool = False,
              label: str = "sweep") -> dict:
    """Run every spec not yet recorded in ``out``; return counts and where the files are.

    Each finished row is stored durably before the next one is awaited (``SweepStore``),
    so a sweep stopped any way resumes with ``resume=True`` and runs nothing twice. At the
    end the rows are compacted, in grid order, and aggregated. ``out`` is checked first and
    laid out only once the executor is up: an executor that cannot start (no Ray, an
    unreachable cluster) leaves nothing behind. ``force``: start anew in a non-empty
    ``out`` (the previous sweep's files are removed). ``label``: the progress bar's.
    """
    store = SweepStore.plan(out, specs, METRICS | TIMING, resume=resume, describe=describe,
                            force=force)
    done = store.done_ids()
    todo = [s for s in specs if s.run_id not in done]
    t0 = time.monotonic()
    if todo:
        with make_executor(executor, workers, address) as pool, \
                Bar(len(specs), label, progress, done=len(specs) - len(todo)) as bar:
            store.lay_out()
            keys = [k for k, _ in specs[0].params]  # each run's point of the grid: the bar
            for r in pool.map_unordered(execute, todo):  # repeated "sim2-4 fahp-cgt seed 0"
                store.append(r)
                bar.step(" ".join([r["scenario"], r["planner"], *(f"{k}={r[k]}" for k in keys
                                                                  if r[k] is not None),
                                   f"seed {r['seed']}"]))
    else:
        store.lay_out()
    rows = store.finish()
    write_aggregates(store, rows)
    return {"runs": len(specs), "ran": len(todo), "skipped": len(specs) - len(todo),
            "failed": sum(r["status"] != "ok" for r in rows),
            "seconds": time.monotonic() - t0, "out": str(out), "files": list(OUTPUTS)}


def write_aggregates(store: SweepStore, rows: list[dict]) -> None:
    """aggregate.csv and aggregate.md beside the rows: one record per parameter combination
    and metric (``metrics.aggregate``)."""
    keys = ["scenario", "planner", *[k for k, _ in store.params]]
    agg = aggregate(rows, keys)
    with atomic_write(store.out / "aggregate.csv") as fh:
        fh.write(aggregate_csv(agg, keys))
    with atomic_write(store.out / "aggregate.md") as fh:
        fh.write(aggregate_markdown(agg, keys, rows))
