"""Command-line interface: ``fahpnav <command>``.

Every user error ends in one line on stderr naming the problem and exit code 2, never a
traceback and never a half-written output.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings

from . import fahp

EXIT_USAGE = 2


class UsageError(Exception):
    """A user error: printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, no usage dump
        raise UsageError(message)


# --------------------------------------------------------------------------- weights


def _matrix_from_args(preset: str | None, matrix: str | None):
    if matrix is not None:
        if matrix in fahp.PRESETS:
            return fahp.validate_matrix(fahp.PRESETS[matrix])
        return fahp.parse_matrix(matrix)
    if preset not in fahp.PRESETS:
        raise UsageError(f"unknown preset {preset!r}; choose one of {', '.join(fahp.PRESETS)}")
    return fahp.validate_matrix(fahp.PRESETS[preset])


def weights_table(result: fahp.WeightResult, names=None) -> str:
    n = len(result.weights)
    names = names or (OBJECTIVES if n == 3 else [f"objective {i + 1}" for i in range(n)])
    lines = [f"method {result.method}, spread {result.spread:g}"]
    lines += [f"  {name:<18} {w:.4f}" for name, w in zip(names, result.weights, strict=True)]
    lines.append(f"  lambda_max {result.lambda_max:.4f}   CI {result.ci:.4f}   "
                 f"CR {result.cr:.4f} (limit {fahp.CR_LIMIT})")
    lines += [f"  warning: {w}" for w in result.warnings]
    return "\n".join(lines)


OBJECTIVES = ["distance to target", "collision safety", "rotation"]


def cmd_weights(args) -> int:
    matrix = _matrix_from_args(args.preset, args.matrix)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fahp.ZeroWeightWarning)  # reported in the output
        result = fahp.weights(matrix, args.method, args.spread)
    if args.json:
        print(json.dumps(result.to_dict()))
    else:
        print(weights_table(result))
    return 0


def cmd_demo(args) -> int:
    print("FAHP objective weights of the paper's preference matrices "
          "(distance, safety, rotation)\n")
    header = f"{'preset':<8} {'method':<8} {'spread':>6}  {'weights':<26} {'CR':>7}  note"
    print(header)
    print("-" * len(header))
    for preset in fahp.PRESETS:
        for method in fahp.METHODS:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", fahp.ZeroWeightWarning)
                r = fahp.weights(fahp.PRESETS[preset], method, 1.0)
            w = "[" + ", ".join(f"{x:.4f}" for x in r.weights) + "]"
            note = "zero weight" if r.warnings else ""
            print(f"{preset:<8} {method:<8} {1.0:>6g}  {w:<26} {r.cr:>7.4f}  {note}")
    print()
    return cmd_reproduce(args)


def cmd_reproduce(args) -> int:
    from .report import reproduce

    if args.seeds <= 0:
        raise UsageError(f"--seeds must be >= 1, got {args.seeds}")
    _prepare_out(args.out)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    print(reproduce(args.out, seeds=args.seeds, workers=args.workers))
    print(f"\nreport: {args.out}/report.md and report.html (figures embedded), every number: "
          f"{args.out}/results.json")
    return 0


# --------------------------------------------------------------------------- scenarios


def cmd_scenarios(args) -> int:
    from .io import bundled

    items = bundled()
    width = max(len(k) for k in items)
    for name, desc in items.items():
        print(f"{name:<{width}}  {desc}")
    return 0


def cmd_validate(args) -> int:
    from .io import load_scenario

    s = load_scenario(args.scenario)
    print(f"{args.scenario}: ok - {s.n} robot(s), {len(s.world.obstacles)} obstacle(s), "
          f"planner {s.planner}, noise {s.noise:g}")
    return 0


def _apply_overrides(s, args):
    from .scenario import from_dict, to_dict

    d = to_dict(s)
    if getattr(args, "planner", None):
        d["planner"]["name"] = args.planner
    if getattr(args, "rule", None):
        d["planner"]["rule"] = args.rule
    if getattr(args, "preference", None):
        d["fahp"]["preference"] = args.preference
    if getattr(args, "method", None):
        d["fahp"]["method"] = args.method
    if getattr(args, "noise", None) is not None:
        d["noise"]["sigma"] = args.noise
    return from_dict(d, s.name)


def _prepare_out(path):
    from pathlib import Path

    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"cannot create output directory {path}: {exc.strerror}") from None
    import os

    if not os.access(out, os.W_OK):
        raise UsageError(f"output directory {path} is not writable")
    return out


def print_run_table(res) -> None:
    from .runner import result_dict

    d = result_dict(res)
    rows = d["robots"]
    alone = "alone_path_length" in rows[0]
    print(f"{res.scenario.name} - planner {res.planner}, seed {res.seed}, noise {res.noise:g}")
    print(f"{'id':>3} {'arrived':>7} {'time':>7} {'path':>9} {'straight':>9} {'incr%':>7} "
          + (f"{'alone':>9} {'vs alone%':>9} " if alone else "")
          + f"{'clear':>7} {'sep':>8} {'safety':>6}")
    for r in rows:
        t = "-" if r["arrival_time"] is None else f"{r['arrival_time']:.2f}"
        sep = "-" if r["min_separation"] is None else f"{r['min_separation']:.2f}"
        clr = "-" if r["min_clearance"] is None else f"{r['min_clearance']:.2f}"
        flag = "yes" if r["arrived"] else ("stuck" if r["stuck"] else "no")
        extra = ""
        if alone:
            a, inc = r["alone_path_length"], r["increase_over_alone_pct"]
            extra = (f"{'-' if a is None else format(a, '.2f'):>9} "
                     f"{'-' if inc is None else format(inc, '.2f'):>9} ")
        print(f"{r['id']:>3} {flag:>7} {t:>7} {r['path_length']:>9.2f} "
              f"{r['straight_line']:>9.2f} {r['increase_pct']:>7.2f} {extra}{clr:>7} {sep:>8} "
              f"{r['safety_score']:>6.1f}")
    sm = d["summary"]
    over = ""
    if sm.get("mean_increase_over_alone_pct") is not None:
        over = f" ({sm['mean_increase_over_alone_pct']:.2f}% over driving alone)"
    print(f"arrived {sm['arrived']}/{sm['robots']}, collisions {sm['collisions']} robot pairs "
          f"+ {sm['obstacle_collisions']} with obstacles, mean increase over the straight line "
          f"{sm['mean_increase_pct']:.2f}%{over}, makespan "
          f"{'-' if sm['makespan'] is None else format(sm['makespan'], '.2f')}, "
          f"stuck {sm['stuck'] or 'none'}, {sm['steps']} steps in {sm['wall_s']:.2f} s")


def cmd_run(args) -> int:
    from .io import load_scenario
    from .runner import run_scenario, write_run

    s = _apply_overrides(load_scenario(args.scenario), args)
    if args.gif and not args.out:
        raise UsageError("--gif needs --out")
    out = _prepare_out(args.out) if args.out else None
    res = run_scenario(s, seed=args.seed, alone=args.alone)
    if out is not None:
        write_run(res, out, gif=args.gif)
    if args.json:
        from .runner import result_dict

        print(json.dumps(result_dict(res), allow_nan=False))
    else:
        print_run_table(res)
        if out is not None:
            print(f"wrote {out}/result.json, trajectories.csv, trajectory.png"
                  + (", run.gif" if args.gif else ""))
    return 0


def cmd_compare(args) -> int:
    from .compare import compare, markdown_table, parse_planners, write_compare
    from .io import load_scenario

    names = parse_planners(args.planners)
    if args.seeds <= 0:
        raise UsageError(f"--seeds must be >= 1, got {args.seeds}")
    s = load_scenario(args.scenario)
    out = _prepare_out(args.out) if args.out else None

    def progress(done, total, name):
        sys.stderr.write(f"\rcompare {s.name}: {done}/{total} runs ({name})" + " " * 8)
        if done == total:
            sys.stderr.write("\n")
        sys.stderr.flush()

    if args.gif and out is None:
        raise UsageError("--gif needs --out")
    c = compare(s, names, seeds=args.seeds, progress=progress)
    gifs = []
    if out is not None:
        write_compare(c, out)
        if args.gif:
            from .plotting import save_gif

            for name, res in c.exact.items():
                save_gif(res, out / f"{name}.gif")
                gifs.append(f"{name}.gif")
    print(markdown_table(c))
    if out is not None:
        print(f"\nwrote {out}/compare.json, compare.md, compare.png"
              + "".join(f", {g}" for g in gifs))
    return 0


def cmd_generate(args) -> int:
    from . import generate
    from .io import atomic_write, scenario_yaml

    kw = {"robots": args.robots}
    if args.radius is not None:
        kw["radius"] = args.radius
    if args.kind != "circle":
        kw["seed"] = args.seed
    if args.kind == "random-swap":
        kw["obstacles"] = args.obstacles
    d = generate.KINDS[args.kind](**kw)
    command = " ".join(["fahpnav generate", args.kind]
                       + [f"--{k} {v:g}" if isinstance(v, float) else f"--{k} {v}"
                          for k, v in kw.items()])
    text = scenario_yaml(d, header=f"{command}  (this command writes this file again)")
    if args.out is None:
        sys.stdout.write(text)
        return 0
    try:
        with atomic_write(args.out) as fh:
            fh.write(text)
    except OSError as exc:
        raise UsageError(f"cannot write {args.out}: {exc.strerror}") from None
    print(f"wrote {args.out}: {len(d['robots'])} robot(s), "
          f"{len(d['world']['obstacles'])} obstacle(s)")
    return 0


# --------------------------------------------------------------------------- sweeps


def cmd_sweep(args) -> int:
    from .compare import parse_planners
    from .io import scenario_mapping
    from .sweep import SweepError, expand, parse_set, run_sweep

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    if args.address and args.executor != "ray":
        raise UsageError("--address goes with --executor ray")
    sets = [parse_set(text) for text in args.set]
    planners = parse_planners(args.planners) if args.planners else None
    specs = expand([(ref, scenario_mapping(ref)[0]) for ref in args.scenario], sets, args.seeds,
                   planners)
    describe = {"scenarios": args.scenario, "planners": planners, "seeds": args.seeds,
                "set": [[k, v] for k, v in sets]}
    try:
        res = run_sweep(specs, args.out, executor=args.executor, workers=args.workers,
                        address=args.address, resume=args.resume, describe=describe)
    except SweepError as exc:
        raise UsageError(str(exc)) from None
    except KeyboardInterrupt:
        from .sweep_store import read_rows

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


def cmd_plot_sweep(args) -> int:
    from pathlib import Path

    from .sweep import METRICS, SweepError
    from .sweep_store import read_rows, series

    try:
        rows, params = read_rows(args.dir)
    except SweepError as exc:
        raise UsageError(str(exc)) from None
    if not rows:
        raise UsageError(f"{args.dir}: no finished run yet")
    columns = ["scenario", "planner", "seed", *params, *METRICS]
    for opt, name in (("--x", args.x), ("--hue", args.hue), ("--y", args.y)):
        if name is not None and name not in columns:
            raise UsageError(f"{opt} {name!r}: not a column of this sweep; choose one of "
                             f"{', '.join(columns)}")
    if args.y not in METRICS:
        raise UsageError(f"--y {args.y!r}: a metric, one of {', '.join(METRICS)}")
    data = series(rows, args.x, args.y, args.hue)
    if not any(xs for _, xs, *_ in data):
        raise UsageError(f"--y {args.y}: no finished run gives a value")
    from .plotting import plot_sweep, save_figure

    point = {}  # the values of every other parameter behind each plotted point
    for r in rows:
        for k in ["scenario", "planner", *params]:
            point.setdefault((r[args.x], r[args.hue] if args.hue else None, k), set()).add(r[k])
    pooled = list(dict.fromkeys(k for (_, _, k), vals in point.items() if len(vals) > 1))
    out = Path(args.out) if args.out else Path(args.dir) / f"{args.y}-vs-{args.x}.png"
    save_figure(plot_sweep(data, args.x, args.y, args.hue, pooled), out)
    print(f"wrote {out}")
    return 0


# --------------------------------------------------------------------------- parser


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="fahpnav", description="Multi-robot navigation with fuzzy AHP and "
                "cooperative game theory (Sensors 2020, 20(10), 2827).")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    w = sub.add_parser("weights", help="objective weights of a preference matrix")
    src = w.add_mutually_exclusive_group(required=True)
    src.add_argument("--preset", help=f"one of {', '.join(fahp.PRESETS)}")
    src.add_argument("--matrix", help='rows by ";", cells by ",", e.g. "1,2,4;1/2,1,1;1/4,1,1"')
    w.add_argument("--method", default="crisp", help=f"one of {', '.join(fahp.METHODS)} "
                   "(default crisp, by measurement: see README)")
    w.add_argument("--spread", type=float, default=1.0, help="fuzzy spread d >= 0 (default 1)")
    w.add_argument("--json", action="store_true", help="print one JSON object")
    w.set_defaults(func=cmd_weights)

    sc = sub.add_parser("scenarios", help="list the bundled scenarios")
    sc.set_defaults(func=cmd_scenarios)

    v = sub.add_parser("validate", help="check a scenario file")
    v.add_argument("scenario", help="a scenario file or bundled name")
    v.set_defaults(func=cmd_validate)

    r = sub.add_parser("run", help="simulate one scenario")
    r.add_argument("scenario", help="a scenario file or bundled name")
    r.add_argument("--planner", help="fahp-cgt (default of the file), fahp, orca")
    r.add_argument("--rule", help="arbitration rule: utilitarian, nash-bargaining, nash-loss")
    r.add_argument("--preference", help='dist, safety or a matrix "1,2,4;1/2,1,1;1/4,1,1"')
    r.add_argument("--method", help=f"weighting method: {', '.join(fahp.METHODS)}")
    r.add_argument("--seed", type=int, default=0, help="seed of the noise (default 0)")
    r.add_argument("--noise", type=float, help="noise sigma; 0 gives the exact run")
    r.add_argument("--alone", action="store_true",
                   help="also run each robot alone and report the increase over it")
    r.add_argument("--out", help="write result.json, trajectories.csv, trajectory.png here")
    r.add_argument("--gif", action="store_true", help="also write run.gif (needs --out)")
    r.add_argument("--json", action="store_true", help="print the result as JSON")
    r.set_defaults(func=cmd_run)

    cp = sub.add_parser("compare", help="planners side by side on one scenario")
    cp.add_argument("scenario", help="a scenario file or bundled name")
    cp.add_argument("--planners", default="fahp-cgt,orca,fahp",
                    help="comma-separated planner names (default fahp-cgt,orca,fahp)")
    cp.add_argument("--seeds", type=int, default=5,
                    help="noise seeds per planner, besides the exact run (default 5)")
    cp.add_argument("--out", help="write compare.json, compare.md, compare.png here")
    cp.add_argument("--gif", action="store_true",
                    help="also an animation of each planner's exact run (needs --out)")
    cp.set_defaults(func=cmd_compare)

    rp = sub.add_parser("reproduce", help="every paper scenario, ours vs the paper vs baselines")
    rp.add_argument("--seeds", type=int, default=5, help="noise seeds per scenario (default 5)")
    rp.add_argument("--out", default="out/reproduce", help="output directory")
    rp.add_argument("--workers", type=int, help="processes (default: one per core)")
    rp.set_defaults(func=cmd_reproduce)

    g = sub.add_parser("generate", help="write a scenario file of any size")
    kinds = g.add_subparsers(dest="kind", required=True, parser_class=_Parser)
    for kind, text in (("circle", "robots on a ring swap with the antipode"),
                       ("random-swap", "random trips in a box with random obstacles"),
                       ("warehouse", "shelf-to-shelf tasks in a grid of shelves")):
        k = kinds.add_parser(kind, help=text)
        k.add_argument("--robots", type=int, required=True, help="number of robots N >= 1")
        k.add_argument("--radius", type=float, help="robot radius R (default "
                       + ("1.1, as sim3-*)" if kind == "warehouse" else "20, as sim2-*)"))
        if kind != "circle":
            k.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
        if kind == "random-swap":
            k.add_argument("--obstacles", type=int, default=0,
                           help="number of random obstacles M >= 0 (default 0)")
        k.add_argument("--out", help="write the scenario here (default: standard output)")
        k.set_defaults(func=cmd_generate)

    sw = sub.add_parser("sweep", help="scenarios x planners x parameter values x seeds, "
                        "locally or on a Ray cluster")
    sw.add_argument("scenario", nargs="+", help="scenario files or bundled names")
    sw.add_argument("--planners", help="comma-separated planner names (default: each "
                    "scenario's own)")
    sw.add_argument("--seeds", type=int, default=1, help="noise seeds 0..K-1 per grid point "
                    "(default 1)")
    sw.add_argument("--set", action="append", default=[], metavar="KEY=V1,V2",
                    help="a scenario parameter by its dotted name and the values to sweep, "
                    "e.g. planner.rule=nash-loss,utilitarian or fahp.spread=0.5,1,2 "
                    "(repeatable)")
    sw.add_argument("--workers", type=int, help="local: processes (default: one per core); "
                    "ray: CPUs of the local instance it starts")
    sw.add_argument("--executor", choices=("local", "ray"), default="local",
                    help="local process pool (default) or Ray")
    sw.add_argument("--address", help="with --executor ray: the cluster to join (auto: the "
                    "one this machine belongs to); default: start a local instance")
    sw.add_argument("--resume", action="store_true",
                    help="continue the sweep already in --out: runs only what is not recorded")
    sw.add_argument("--out", required=True, help="output directory (runs.parquet, "
                    "aggregate.csv, aggregate.md)")
    sw.set_defaults(func=cmd_sweep)

    ps = sub.add_parser("plot-sweep", help="a metric against a parameter from a sweep")
    ps.add_argument("dir", help="a sweep's output directory")
    ps.add_argument("--x", required=True, help="a parameter (or scenario, planner, robots)")
    ps.add_argument("--y", required=True, help="a metric, e.g. mean_increase_pct")
    ps.add_argument("--hue", help="one line per value of this parameter")
    ps.add_argument("--out", help="the PNG to write (default DIR/Y-vs-X.png)")
    ps.set_defaults(func=cmd_plot_sweep)

    d = sub.add_parser("demo", help="the main job of `make demo`")
    d.add_argument("--out", default="out/demo", help="output directory")
    d.add_argument("--seeds", type=int, default=5, help="noise seeds per scenario (default 5)")
    d.add_argument("--workers", type=int, help="processes (default: one per core)")
    d.set_defaults(func=cmd_demo)
    return p


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except (UsageError, ValueError, OSError) as exc:
        print(f"fahpnav: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("fahpnav: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
