"""The commands of ``fahpnav``: one ``cmd_*`` function per subcommand, each taking the
parsed arguments and returning the exit code. They call the library and print; every user
error is a ``UsageError`` (or a library ``ValueError``) that ``main`` prints as one line."""

from __future__ import annotations

import json
import sys
import warnings

from ..core import ahp as fahp
from .errors import UsageError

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
    from ..experiments.reproduce import reproduce

    if args.seeds <= 0:
        raise UsageError(f"--seeds must be >= 1, got {args.seeds}")
    _prepare_out(args.out)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    profile = getattr(args, "profile", None)
    if profile is not None and profile not in ("fahpnav", "paper"):
        raise UsageError(f"--profile: unknown profile {profile!r}; choose fahpnav or paper")
    print(reproduce(args.out, seeds=args.seeds, workers=args.workers, profile=profile))
    print(f"\nreport: {args.out}/report.md and report.html (figures embedded), every number: "
          f"{args.out}/results.json")
    return 0


# --------------------------------------------------------------------------- scenarios


def cmd_scenarios(args) -> int:
    from ..io.scenarios import bundled

    items = bundled()
    width = max(len(k) for k in items)
    for name, desc in items.items():
        print(f"{name:<{width}}  {desc}")
    return 0


def cmd_validate(args) -> int:
    from ..io.scenarios import load_scenario

    s = load_scenario(args.scenario)
    print(f"{args.scenario}: ok - {s.n} robot(s), {len(s.world.obstacles)} obstacle(s), "
          f"planner {s.planner}, noise {s.noise:g}")
    return 0


#: Options that set a planner parameter: option -> key under planner:.
PLANNER_OPTIONS = {"rule": "rule", "preference": "preference", "method": "method",
                   "profile": "profile"}


def scenario_from_args(args):
    """The scenario of ``args.scenario`` with the command's options applied: ``--planner``
    (the file's planner parameters that the new planner takes carry over), ``--rule``,
    ``--preference``, ``--method``, ``--profile``, ``--noise`` and each ``--set KEY=VALUE``
    (any scenario key by its dotted name). A parameter the planner does not take is an
    error naming it."""
    from ..experiments.sweep import parse_set
    from ..io.scenarios import apply_override, load_scenario, parse_scenario
    from ..planners.registry import PLANNERS, planner_keys

    s = load_scenario(args.scenario)
    d = s.to_dict()
    name = getattr(args, "planner", None)
    if name and name != s.planner:
        if name not in PLANNERS:
            raise UsageError(f"--planner: unknown planner {name!r}; choose one of "
                             f"{', '.join(PLANNERS)}")
        keys = planner_keys(name)
        d["planner"] = {"name": name, **{k: v for k, v in d["planner"].items() if k in keys}}
    given = []
    for opt, key in PLANNER_OPTIONS.items():
        value = getattr(args, opt, None)
        if value is not None:
            d.get("fahp", {}).pop(key, None)  # the option replaces the file's fahp: key
            d = apply_override(d, f"planner.{key}", value)
            given.append(f"--{opt}")
    if getattr(args, "noise", None) is not None:
        d["noise"]["sigma"] = args.noise
    for text in getattr(args, "set", None) or []:
        try:
            key, values = parse_set(text)
        except ValueError as exc:
            raise UsageError(str(exc).replace("give planners with --planners",
                                              "give the planner with --planner")) from None
        if len(values) != 1:
            raise UsageError(f"--set {key}: one value here (sweep takes several)")
        if key.startswith("planner."):
            d.get("fahp", {}).pop(key.split(".", 1)[1], None)
        d = apply_override(d, key, values[0])
        given.append(f"--set {key}")
    return parse_scenario(d, s.name + (f" with {', '.join(given)}" if given else ""))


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


def print_run_table(res, timing) -> None:
    from ..experiments.run import result_dict

    d = result_dict(res, timing)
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
    inc = ("- (nobody arrived)" if sm["mean_increase_pct"] is None
           else f"{sm['mean_increase_pct']:.2f}%")
    print(f"arrived {sm['arrived']}/{sm['robots']}, collisions {sm['collisions']} robot pairs "
          f"+ {sm['obstacle_collisions']} with obstacles, mean increase over the straight line "
          f"of the robots that arrived {inc}{over}, makespan "
          f"{'-' if sm['makespan'] is None else format(sm['makespan'], '.2f')}, "
          f"stuck {sm['stuck'] or 'none'}, {sm['steps']} steps in {sm['wall_s']:.2f} s")


def cmd_run(args) -> int:
    from ..experiments.run import result_dict, timed_run, write_run

    s = scenario_from_args(args)
    if args.gif and not args.out:
        raise UsageError("--gif needs --out")
    out = _prepare_out(args.out) if args.out else None
    res, timing = timed_run(s, seed=args.seed, alone=args.alone)
    if out is not None:
        write_run(res, out, gif=args.gif, timing=timing)
    if args.json:
        print(json.dumps(result_dict(res, timing), allow_nan=False))
    else:
        print_run_table(res, timing)
        if out is not None:
            print(f"wrote {out}/result.json, trajectories.csv, trajectory.png"
                  + (", run.gif" if args.gif else ""))
    return 0


def cmd_compare(args) -> int:
    from ..experiments.compare import compare, markdown_table, parse_planners, write_compare

    names = parse_planners(args.planners)
    if args.seeds <= 0:
        raise UsageError(f"--seeds must be >= 1, got {args.seeds}")
    s = scenario_from_args(args)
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
            from ..viz.animation import save_gif

            for name, res in c.exact.items():
                save_gif(res, out / f"{name}.gif")
                gifs.append(f"{name}.gif")
    print(markdown_table(c))
    if out is not None:
        print(f"\nwrote {out}/compare.json, compare.md, compare.png"
              + "".join(f", {g}" for g in gifs))
    return 0


def cmd_generate(args) -> int:
    from ..io.files import atomic_write
    from ..io.scenarios import scenario_yaml
    from ..sim import generate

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
    from ..experiments.compare import parse_planners
    from ..experiments.sweep import SweepError, expand, parse_set, run_sweep
    from ..io.scenarios import scenario_mapping

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    if args.address and args.executor != "ray":
        raise UsageError("--address goes with --executor ray")
    sets = [parse_set(text) for text in args.set]
    if args.profile is not None:  # sugar for --set planner.profile=P (several: P1,P2)
        sets.append(parse_set(f"planner.profile={args.profile}"))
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
        from ..io.sweep_store import read_rows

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

    from ..experiments.metrics import METRICS, series
    from ..io.sweep_store import SweepError, read_rows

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
    from ..viz.sweep import plot_sweep
    from ..viz.trajectories import save_figure

    point: dict = {}  # the values of every other parameter behind each plotted point
    for r in rows:
        for k in ["scenario", "planner", *params]:
            point.setdefault((r[args.x], r[args.hue] if args.hue else None, k), set()).add(r[k])
    pooled = list(dict.fromkeys(k for (_, _, k), vals in point.items() if len(vals) > 1))
    out = Path(args.out) if args.out else Path(args.dir) / f"{args.y}-vs-{args.x}.png"
    save_figure(plot_sweep(data, args.x, args.y, args.hue, pooled), out)
    print(f"wrote {out}")
    return 0


def cmd_ablate(args) -> int:
    from ..experiments import ablate
    from ..experiments.sweep import SweepError
    from ..io.files import atomic_write
    from ..viz.ablation import plot_effects
    from ..viz.trajectories import save_figure

    if args.seeds < 1:
        raise UsageError(f"--seeds: expected an integer >= 1, got {args.seeds}")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    profiles = ("fahpnav", "paper") if args.profile is None else (args.profile,)
    if args.profile not in (None, "fahpnav", "paper"):
        raise UsageError(f"--profile: unknown profile {args.profile!r}; choose fahpnav or "
                         "paper (remove-one from ours, add-one to the paper's)")
    out = _prepare_out(args.out)
    try:
        rows = ablate.run_ablation(args.scenario, out, seeds=args.seeds, profiles=profiles,
                                   workers=args.workers, resume=args.resume)
    except SweepError as exc:
        raise UsageError(str(exc).replace("sweep", "ablation")) from None
    summary = ablate.summarise(rows, profiles)
    md = ablate.markdown(summary, args.seeds)
    with atomic_write(out / "ablation.md") as fh:
        fh.write("# fahpnav ablation\n\n" + md + "\n![effects](ablation.png)\n")
    with atomic_write(out / "ablation.csv") as fh:
        fh.write(ablate.to_csv(summary))
    save_figure(plot_effects(ablate.effects(summary)), out / "ablation.png")
    print(md)
    print(f"wrote {out}/ablation.md, ablation.csv, ablation.png; every run in {out}/runs")
    return 0
