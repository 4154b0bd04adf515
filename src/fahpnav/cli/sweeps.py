"""The commands over many runs: ``sweep``, ``plot-sweep`` and ``ablate``."""

from __future__ import annotations

import sys
from pathlib import Path

from .errors import UsageError
from .options import note_units
from .outputs import OutDir, OutFile

__all__ = ["cmd_sweep", "cmd_plot_sweep", "cmd_ablate"]


def _has_runs(path: Path) -> bool:
    """A sweep directory that holds a finished run (kept on failure, for --resume)."""
    return any((path / "parts").glob("*.parquet")) or (path / "runs.parquet").is_file()


def _streams_once(refs) -> None:
    """Refuse one stream (standard input, a pipe) named twice, under one name or two (`-`
    and /dev/stdin): the second read found nothing and said "-: expected a mapping at the
    top level" (a new user's trial)."""
    import os

    from ..io.scenarios import is_stream

    seen: dict = {}
    for k, ref in enumerate(refs):
        if not is_stream(ref):
            continue
        try:
            st = os.fstat(0) if ref == "-" else os.stat(ref)
        except OSError:  # closed standard input: reading it says so
            continue
        first = refs[seen.setdefault((st.st_dev, st.st_ino), k)]
        if seen[st.st_dev, st.st_ino] != k:
            same = f"{ref!r} is given twice" if first == ref else \
                f"{first!r} and {ref!r} are the same stream"
            raise UsageError(f"scenario {same}: standard input or a pipe can be read once")


def cmd_sweep(args) -> int:
    from ..experiments.compare import parse_planners
    from ..experiments.sweep import expand, parse_set, run_sweep
    from ..io.scenarios import scenario_mapping

    _streams_once(args.scenario)
    if args.address and args.executor != "ray":
        raise UsageError("--address goes with --executor ray")
    if args.resume and args.force:
        raise UsageError("--resume and --force: choose one (continue, or start anew)")
    out = OutDir(args.out, force=args.force, resume=args.resume, resumable=True)
    sets = [parse_set(text) for text in args.set]
    if args.profile is not None:  # sugar for --set planner.profile=P (several: P1,P2)
        sets.append(parse_set(f"planner.profile={args.profile}"))
    planners = parse_planners(args.planners) if args.planners else None
    specs = expand([(ref, scenario_mapping(ref)[0]) for ref in args.scenario], sets, args.seeds,
                   planners)
    note_units([r.planner for r in specs], [k for k, _ in sets])
    describe = {"scenarios": args.scenario, "planners": planners, "seeds": args.seeds,
                "set": [[k, v] for k, v in sets]}
    where = Path(args.out)
    if args.resume and not (where.is_dir() and any(where.iterdir())):
        # started, not refused: one command line that starts or continues a sweep is the
        # way to re-run it after any stop; said, so that a mistyped --out shows
        print(f"fahpnav: note: --resume: nothing to resume in {args.out}; starting the "
              "sweep there", file=sys.stderr)
    try:
        with out.guard(keep=_has_runs):
            res = run_sweep(specs, args.out, executor=args.executor, workers=args.workers,
                            address=args.address, resume=args.resume, describe=describe,
                            progress=not args.quiet, force=args.force)
    except KeyboardInterrupt:
        from ..io.sweep_store import SweepError, read_rows

        try:
            done = len(read_rows(args.out)[0])
        except SweepError:  # stopped before the sweep's directory was laid out
            done = 0
        print(f"fahpnav: sweep interrupted with {done} of {len(specs)} runs recorded in "
              f"{args.out}; continue with --resume", file=sys.stderr)
        raise
    print(f"{res['runs']} runs ({res['ran']} now, {res['skipped']} recorded before, "
          f"{res['failed']} failed) in {res['seconds']:.1f} s on the {args.executor} executor")
    print(f"wrote {', '.join(f'{args.out}/{f}' for f in res['files'])}")
    return 0


def _length_unit(rows) -> str | None:
    """px or m when every scenario of the rows has that unit (``viz.units``), else None."""
    from ..io.scenarios import is_stream, load_scenario
    from ..viz.style import units

    found = set()
    for ref in {r["scenario"] for r in rows}:
        if is_stream(ref):
            return None  # standard input or a pipe, read once by the sweep: not again here
        try:
            found.add(units(load_scenario(ref)))
        except (ValueError, OSError):  # moved or changed since: no unit claimed
            return None
    return found.pop() if len(found) == 1 else None


def cmd_plot_sweep(args) -> int:
    from ..experiments.metrics import METRICS, series
    from ..io.sweep_store import read_rows

    rows, params = read_rows(args.dir)
    if not rows:
        raise UsageError(f"{args.dir}: no finished run yet")
    columns = ["scenario", "planner", "seed", *params, *METRICS]
    for opt, name in (("--x", args.x), ("--hue", args.hue), ("--y", args.y)):
        if name is not None and name not in columns:
            raise UsageError(f"{opt} {name!r}: not a column of this sweep; choose one of "
                             f"{', '.join(columns)}")
    if args.y not in METRICS:
        raise UsageError(f"--y {args.y!r}: a metric, one of {', '.join(METRICS)}")
    if args.out and Path(args.out).suffix.lower() != ".png":
        raise UsageError(f"--out {args.out}: the figure is a PNG; give a name ending in .png")
    # the hue in the default name: two plots of one x and y by different hues are two files
    stem = f"{args.y}-vs-{args.x}" + (f"-by-{args.hue}" if args.hue else "")
    out = Path(args.out) if args.out else Path(args.dir) / f"{stem}.png"
    OutFile(out, force=args.force, option="--out" if args.out else "the default --out")
    data = series(rows, args.x, args.y, args.hue)
    if not any(xs for _, xs, *_ in data):
        raise UsageError(f"--y {args.y}: no finished run gives a value")
    if args.hue:  # the runs of planners the key did not reach (sweep.expand): say whose
        who = ", ".join(sorted({r["planner"] for r in rows if r[args.hue] is None}))
        data = [(f"none ({who})" if h is None else h, *rest) for h, *rest in data]
    from ..viz.sweep import plot_sweep
    from ..viz.trajectories import save_figure

    point: dict = {}  # the values of every other parameter behind each plotted point
    for r in rows:
        for k in ["scenario", "planner", *params]:
            point.setdefault((r[args.x], r[args.hue] if args.hue else None, k), set()).add(r[k])
    pooled = list(dict.fromkeys(k for (_, _, k), vals in point.items() if len(vals) > 1))
    # the runs of planners the x key did not reach have no place on the x axis: say whose
    absent = sorted({r["planner"] for r in rows if r[args.x] is None})
    note = f"not shown: {', '.join(absent)} (no {args.x})" if absent else None
    save_figure(plot_sweep(data, args.x, args.y, args.hue, pooled, length=_length_unit(rows),
                           note=note), out)
    print(f"wrote {out}")
    return 0


def cmd_ablate(args) -> int:
    from ..experiments import ablate
    from ..io.files import atomic_write
    from ..viz.ablation import EFFECT_LABELS, plot_effects
    from ..viz.trajectories import save_figure

    _streams_once(args.scenario)
    profiles = ("fahpnav", "paper") if args.profile is None else (args.profile,)
    if args.profile not in (None, "fahpnav", "paper"):
        raise UsageError(f"--profile: unknown profile {args.profile!r}; choose fahpnav or "
                         "paper (remove-one from ours, add-one to the paper's)")
    if args.resume and args.force:
        raise UsageError("--resume and --force: choose one (continue, or start anew)")
    out = OutDir(args.out, force=args.force, resume=args.resume, resumable=True)
    with out.guard(keep=lambda p: _has_runs(p / "runs")):
        rows = ablate.run_ablation(args.scenario, out.path, seeds=args.seeds,
                                   profiles=profiles, workers=args.workers,
                                   resume=args.resume, force=args.force,
                                   progress=not args.quiet)
        summary = ablate.summarise(rows, profiles)
        md = ablate.markdown(summary, args.seeds)
        with atomic_write(out.path / "ablation.md") as fh:
            fh.write("# fahpnav ablation\n\n" + md + "\n![effects](ablation.png)\n")
        with atomic_write(out.path / "ablation.csv") as fh:
            fh.write(ablate.to_csv(summary))
        save_figure(plot_effects({m: ablate.effects(summary, m) for m, _ in EFFECT_LABELS}),
                    out.path / "ablation.png")
    print(md)
    print(f"wrote {out.path}/ablation.md, ablation.csv, ablation.png; every run in "
          f"{out.path}/runs")
    return 0
