"""The commands of ``fahpnav``: one ``cmd_*`` function per subcommand, each taking the
parsed arguments and returning the exit code (the sweeps' are in ``sweeps``). They call the
library and print; every user error is an ``InputError`` (``UsageError`` here) that
``main`` prints as one line; outputs follow ``outputs``' one policy."""

from __future__ import annotations

import json
import sys
import warnings
from collections.abc import Callable

from ..core import ahp as fahp
from ..core.errors import did_you_mean
from .errors import UsageError
from .options import check_startup, note_units, scenario_from_args
from .outputs import OutDir, OutFile

# --------------------------------------------------------------------------- planners

#: The extra a planner needs (``pip install 'fahpnav[EXTRA]'``) and the module it brings.
_NEEDS = {"orca": ("orca", "pyrvo"), **{n: ("navground", "navground.core")
                                        for n in ("hrvo", "hl", "social-force",
                                                  "navground-orca")}}


def _installed(module: str) -> bool:
    import importlib.util

    try:
        return importlib.util.find_spec(module) is not None
    except ModuleNotFoundError:  # a missing parent package
        return False


def cmd_planners(args) -> int:
    """The planners, or one planner's parameters with their defaults and the paper's."""
    import textwrap

    from ..planners import PLANNERS
    from ..planners.registry import SUMMARY

    if args.name is None:
        rows = []
        for name, cls in PLANNERS.items():
            extra, module = _NEEDS.get(name, (None, None))
            ok = module is None or _installed(module)
            cfg = getattr(cls, "Config", None)
            doc = SUMMARY.get(name, "")
            rows.append({"name": name, "parameters": len(cfg.keys()) if cfg else 0,
                         "installed": ok, "extra": extra, "description": doc})
        if args.json:
            print(json.dumps(rows, indent=2))
            return 0
        width = max(len(str(r["name"])) for r in rows)
        for r in rows:
            note = "" if r["installed"] else f"  (needs: pip install 'fahpnav[{r['extra']}]')"
            print(f"{r['name']:<{width}}  {r['parameters']:>2} parameters  "
                  f"{r['description']}{note}")
        print("\nfahpnav planners NAME: its parameters (scenario `planner:` keys, or --set "
              "planner.KEY=VALUE)")
        return 0
    if args.name not in PLANNERS:
        raise UsageError(f"planners: unknown planner {args.name!r}; "
                         f"{did_you_mean(args.name, PLANNERS)}choose one of "
                         f"{', '.join(PLANNERS)}")
    cfg = getattr(PLANNERS[args.name], "Config", None)
    keys = [{"key": k, "default": d, "paper": p, "doc": doc}
            for k, d, p, doc in (cfg.describe() if cfg else [])]
    if args.json:
        print(json.dumps(keys, indent=2))
        return 0
    print(f"{args.name}: {len(keys)} parameters (default; profile paper's value; what it "
          f"does)\n")
    for k in keys:
        paper = "" if k["paper"] == "same" else f"; paper: {k['paper']}"
        print(f"{k['key']} = {k['default']}{paper}")
        print(textwrap.fill(k["doc"], width=92, initial_indent="    ",
                            subsequent_indent="    "))
    return 0


# --------------------------------------------------------------------------- weights


def _matrix_from_args(preset: str | None, matrix: str | None):
    if matrix is not None:
        if matrix in fahp.PRESETS:
            return fahp.validate_matrix(fahp.PRESETS[matrix])
        try:
            return fahp.parse_matrix(matrix)
        except fahp.FAHPError as exc:  # name the option the matrix came from
            raise fahp.FAHPError(f"--matrix: {exc}") from None
    if preset not in fahp.PRESETS:
        raise UsageError(f"--preset: unknown preset {preset!r}; choose one of "
                         f"{', '.join(fahp.PRESETS)}")
    return fahp.validate_matrix(fahp.PRESETS[preset])


def weights_table(result: fahp.WeightResult, names=None) -> str:
    n = len(result.weights)
    names = names or (OBJECTIVES if n == 3 else [f"objective {i + 1}" for i in range(n)])
    spread = "no spread" if result.method == "crisp" else f"spread {result.spread:g}"
    lines = [f"method {result.method}, {spread}"]  # crisp has none (it printed 'spread 1')
    lines += [f"  {name:<18} {w:.4f}" for name, w in zip(names, result.weights, strict=True)]
    # CI = (lambda_max - n) / (n - 1) >= 0; a consistent matrix's rounding (-1e-16) is 0,
    # not "-0.0000"
    ci, cr = (0.0 if abs(x) < 5e-5 else x for x in (result.ci, result.cr))
    lines.append(f"  lambda_max {result.lambda_max:.4f}   CI {ci:.4f}   "
                 f"CR {cr:.4f} (limit {fahp.CR_LIMIT})")
    lines += [f"  warning: {w}" for w in result.warnings]
    return "\n".join(lines)


OBJECTIVES = list(fahp.OBJECTIVE_NAMES)


def cmd_weights(args) -> int:
    matrix = _matrix_from_args(args.preset, args.matrix)
    if args.method not in fahp.METHODS:
        raise UsageError(f"--method: unknown weighting method {args.method!r}; choose one of "
                         f"{', '.join(fahp.METHODS)}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fahp.ZeroWeightWarning)  # reported in the output
        try:
            result = fahp.weights(matrix, args.method, args.spread)
        except fahp.FAHPError as exc:  # the CR test: name the option the matrix came from
            raise fahp.FAHPError(f"{'--matrix' if args.matrix else '--preset'}: {exc}") \
                from None
    if args.method == "crisp" and args.spread != 1.0:  # a new user's trial: silently unused
        print("fahpnav: note: --spread has no effect with --method crisp (it shapes the "
              "fuzzy methods buckley and chang)", file=sys.stderr)
    if args.json:
        print(json.dumps(result.to_dict()))
    else:
        print(weights_table(result))
    return 0


def cmd_demo(args) -> int:
    OutDir(args.out, force=args.force)  # refused before anything is printed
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

    profile = getattr(args, "profile", None)
    if profile is not None and profile not in ("fahpnav", "paper"):
        raise UsageError(f"--profile: unknown profile {profile!r}; choose fahpnav or paper")
    out = OutDir(args.out, force=args.force)
    with out.guard():  # reproduce creates the directory only when it writes the report
        print(reproduce(out.path, seeds=args.seeds, workers=args.workers, profile=profile,
                        progress=not args.quiet,
                        kinematics=getattr(args, "kinematics", ("holonomic",))))
    print(f"\nreport: {args.out}/report.md and report.html (figures embedded), every number: "
          f"{args.out}/results.json")
    return 0


# --------------------------------------------------------------------------- scenarios


def cmd_scenarios(args) -> int:
    from ..io.scenarios import bundled, load_scenario
    from ..viz.style import units

    items = bundled()
    rows = []
    for name, desc in items.items():
        s = load_scenario(name)
        x0, y0, x1, y1 = s.world.bounds
        u = units(s)
        rows.append((name, str(s.n), u, f"{x1 - x0:g} x {y1 - y0:g} {u}",
                     f"R {s.robots[0].radius:g} {u}", desc))
    head = ("name", "robots", "units", "world", "radius", "description")
    widths = [max(len(r[k]) for r in [head, *rows]) for k in range(5)]
    for r in [head, *rows]:
        print("  ".join(f"{c:<{w}}" for c, w in zip(r, widths, strict=False)) + "  " + r[5])
    print("\nunits: px for the 20 px robots of Sim I-II style scenes, m for 1.1 m robots "
          "(a robot radius >= 5 is px); times in s")
    return 0


def cmd_validate(args) -> int:
    from ..io.scenarios import load_scenario

    s = load_scenario(args.scenario)
    check_startup(s, str(args.scenario))
    from ..viz.style import units

    print(f"{args.scenario}: ok - {s.n} robot(s), {len(s.world.obstacles)} obstacle(s), "
          f"units {units(s)}, planner {s.planner}, noise {s.noise:g}")
    shut = _shut_in(s)
    if len(shut):  # a plausible file (a test of the stuck rule), but rarely what was meant
        print(f"fahpnav: warning: {args.scenario}: no way round the static map was found for "
              f"robot{'s' * (len(shut) > 1)} {', '.join(map(str, shut))} from start to goal (a "
              f"disk of its radius; the other robots aside): it will end stuck",
              file=sys.stderr)
    outside = _outside(s)
    if outside:  # accepted (harmless), but rarely what was meant: a typo in its position
        print(f"fahpnav: warning: {args.scenario}: obstacle{'s' * (len(outside) > 1)} "
              f"{', '.join(map(str, outside))} of world.obstacles "
              f"{'lie' if len(outside) > 1 else 'lies'} wholly outside the world's bounds: no "
              f"robot can meet {'them' if len(outside) > 1 else 'it'}", file=sys.stderr)
    return 0


def _outside(s) -> list[int]:
    """Indices of ``s``'s obstacles whose bounding box misses the world's bounds."""
    x0, y0, x1, y1 = s.world.bounds
    out = []
    for k, o in enumerate(s.world.obstacles):
        a0, b0, a1, b1 = o.bbox
        if a1 < x0 or a0 > x1 or b1 < y0 or b0 > y1:
            out.append(k)
    return out


def _shut_in(s) -> list[int]:
    """The robots of scenario ``s`` whose goal the route layer finds no way to from their
    start, round the static map, for a disk of their own radius and no margin (a goal
    walled in ran 2,210 m before the stuck rule parked it: a new user's trial). A route
    search per robot: seconds for a 1,000-robot warehouse."""
    import numpy as np

    from ..planners.route import Roadmap, Routes

    radii, out = s.radii(), []
    for r in np.unique(radii):
        who = np.flatnonzero(radii == r)
        routes = Routes(Roadmap.shared(s.world, float(r), 0.0), s.goals()[who],
                        s.starts()[who])
        routes.waypoints(s.starts()[who])
        out += who[routes.blind].tolist()
    return sorted(out)


def _video_format(args) -> str | None:
    """The animation asked for (``--video [mp4|gif]``, ``--gif``), checked before any run:
    it needs ``--out``, and MP4 needs imageio-ffmpeg."""
    fmt = args.video or ("gif" if args.gif else None)
    if args.video and args.gif and args.video != "gif":
        raise UsageError("--gif and --video mp4: choose one")
    if fmt is None:
        return None
    opt = "--gif" if args.gif else "--video"
    if not args.out:
        raise UsageError(f"{opt} needs --out")
    from ..viz.animation import VideoError, require_format

    try:
        require_format(fmt)
    except VideoError as exc:
        raise UsageError(f"{opt} {fmt}: {exc}") from None
    return fmt


def print_run_table(res, timing) -> None:
    from ..experiments.run import result_dict
    from ..viz.style import units

    d = result_dict(res, timing)
    rows = d["robots"]
    u = units(res.scenario)
    alone = "alone_path_length" in rows[0]
    print(f"{res.scenario.name} - planner {res.planner}, seed {res.seed}, noise {res.noise:g}"
          f"; lengths in {u}, times in s")
    print(f"{'id':>3} {'arrived':>7} {'time s':>7} {'path':>9} {'straight':>9} {'incr%':>7} "
          + (f"{'alone':>9} {'vs alone%':>9} " if alone else "")
          + f"{'clear':>7} {'sep':>8} {'safety':>6}")
    short = False
    for r in rows:
        t = "-" if r["arrival_time"] is None else f"{r['arrival_time']:.2f}"
        sep = "-" if r["min_separation"] is None else f"{r['min_separation']:.2f}"
        clr = "-" if r["min_clearance"] is None else f"{r['min_clearance']:.2f}"
        flag = "yes" if r["arrived"] else ("stuck" if r["stuck"] else "no")
        extra = ""
        if alone:
            a, inc = r["alone_path_length"], r["increase_over_alone_pct"]
            extra = (f"{'-' if a is None else format(a, '.2f'):>9} "
                     f"{'-' if inc is None or not r['arrived'] else format(inc, '.2f'):>9} ")
        # a robot that did not arrive has no increase: its path stops short (a new user
        # read "stuck ... -35.69" as a shorter way)
        incr = format(r["increase_pct"], ".2f") if r["arrived"] else "-"
        short |= r["arrived"] and r["increase_pct"] < 0
        print(f"{r['id']:>3} {flag:>7} {t:>7} {r['path_length']:>9.2f} "
              f"{r['straight_line']:>9.2f} {incr:>7} {extra}{clr:>7} {sep:>8} "
              f"{r['safety_score']:>6.1f}")
    if short:
        print(f"(a negative incr%: the robot arrived within the goal tolerance, "
              f"{res.scenario.goal_tolerance:g} {u}, before the goal itself)")
    # the columns a new user could not read (their trial)
    lidar = max(r.lidar.range for r in res.scenario.robots)
    print(f"(clear: least edge-to-edge distance to an obstacle or wall, exact up to the "
          f"LiDAR range ({lidar:g} {u}: beyond, at least that); sep: least centre-to-centre "
          f"distance to another robot, below the two radii an overlap; safety: the mean of "
          f"100 min(1, clearance / 2R) over the cycles)")
    sm = d["summary"]
    over = ""
    if sm.get("mean_increase_over_alone_pct") is not None:
        over = f" ({sm['mean_increase_over_alone_pct']:.2f}% over driving alone)"
    inc = ("- (nobody arrived)" if sm["mean_increase_pct"] is None
           else f"{sm['mean_increase_pct']:.2f}%")
    # the outcome first (a new user read the same line for a success and a failure)
    print(f"{'success' if res.success else 'FAIL'}: arrived {sm['arrived']}/{sm['robots']}, "
          f"collisions {sm['collisions']} robot pairs "
          f"+ {sm['obstacle_collisions']} with obstacles, mean increase over the straight line "
          f"of the robots that arrived {inc}{over}, makespan "
          f"{'-' if sm['makespan'] is None else format(sm['makespan'], '.2f') + ' s'}, "
          f"stuck {sm['stuck'] or 'none'}, "
          + (f"timed out {sm['timed_out']} (time limit {res.scenario.time_limit:g} s), "
             if sm["timed_out"] else "")
          + f"{sm['steps']} steps in {sm['wall_s']:.2f} s")


def cmd_run(args) -> int:
    from ..experiments.run import result_dict, timed_run, write_run

    s = scenario_from_args(args)
    video = _video_format(args)
    out = OutDir(args.out, force=args.force) if args.out else None
    check_startup(s, str(args.scenario))
    res, timing = timed_run(s, seed=args.seed, alone=args.alone, progress=not args.quiet)
    names: list[str] = []
    if out is not None:
        with out.guard():
            names = write_run(res, out.make(), timing=timing, video=video,
                              progress=not args.quiet)
    if args.json:
        print(json.dumps(result_dict(res, timing), allow_nan=False))
    else:
        print_run_table(res, timing)
        if out is not None:
            print(f"wrote {out.path}/{', '.join(names)}")
    _note_stale(out, names)
    return 0


def _note_stale(out, written) -> None:
    note = out.stale(written) if out is not None else None
    if note:
        print(note, file=sys.stderr)


def cmd_compare(args) -> int:
    from ..experiments.compare import compare, markdown_table, parse_planners, write_compare
    from ..experiments.progress import Bar
    from ..experiments.run import write_animation

    names = parse_planners(args.planners)
    _taken_by_some(names, args.set or [])
    extra: dict = {}  # planner parameters the scenario's own planner does not take
    s = scenario_from_args(args, elsewhere=extra)
    _check_configs(s, names, extra)
    if s.noise == 0:  # a new user's trial: "3 noise seed(s) (sigma 0)", +- 0.00 as replicates
        print(f"fahpnav: note: {s.name} has no noise (noise.sigma 0): its --seeds runs repeat "
              "the exact run but for the random draws of planners that perturb their "
              "velocities (ORCA, navground's); --set noise.sigma=0.03 gives the paper's 3%",
              file=sys.stderr)
    video = _video_format(args)
    out = OutDir(args.out, force=args.force) if args.out else None
    with Bar(len(names) * (1 + args.seeds), f"compare {s.name}", not args.quiet) as bar:
        c = compare(s, names, seeds=args.seeds, params=extra,
                    progress=lambda done, total, name: bar.update(done, name))
    written = ["compare.json", "compare.md", "compare.png"]
    if out is not None:
        with out.guard():
            write_compare(c, out.make())
            for name, res in c.exact.items() if video else ():
                written.append(write_animation(res, out.path / f"{name}.{video}",
                                               progress=not args.quiet).name)
    print(markdown_table(c))
    if out is not None:
        print(f"\nwrote {out.path}/{', '.join(written)}")
    _note_stale(out, written)
    return 0


def _check_configs(s, names, extra) -> None:
    """Every compared planner's config, built as ``compare`` builds it: the scenario's
    parameters it takes and ``extra`` (the ``--set`` planner parameters the scenario's own
    planner does not take, ``scenario_from_args``' ``elsewhere``). A value one of them
    refuses (``--set planner.d_min=1``, below two radii for fahp-cgt) is refused here as
    one line, not reported as a failed row after the others ran."""
    from ..planners.config import ConfigError
    from ..planners.registry import planner_for, planner_keys

    for name in names:
        mine = {k: v for k, v in extra.items() if k in planner_keys(name)}
        try:
            base = getattr(planner_for(s, name, **mine), "base", None)
            if base is not None:  # what depends on the scenario (d_min against the radii)
                base.resolve(s)
        except ConfigError as exc:
            raise UsageError(f"{name}: {exc}") from None


def _taken_by_some(names, sets) -> None:
    """A planner parameter (``--set planner.K`` or ``fahp.K``) that none of the planners
    compared takes is refused (``compare`` ran ``--planners orca,hrvo --set
    planner.rule=nash-loss`` as if the rule were not there), as ``sweep`` refuses it; one
    that some take goes to those (``scenario_from_args`` sets it in the scenario when the
    scenario's own planner takes it, else ``compare`` gives it to them alone)."""
    from ..experiments.sweep import parse_set
    from ..planners.registry import key_owners, planner_keys

    keys = [parse_set(text)[0] for text in sets]
    for key in keys:
        if key.split(".")[0] not in ("planner", "fahp") or "." not in key:
            continue
        k = key.split(".")[1]
        if not any(k in planner_keys(n) for n in names):
            owners = key_owners(k)
            raise UsageError(f"--set {key}: none of the planners compared ({', '.join(names)})"
                             f" takes {k!r}" + (f" (a parameter of {', '.join(owners)})" if owners
                                                  else ""))
    note_units(names, keys)


def cmd_generate(args) -> int:
    from ..io.files import atomic_write
    from ..io.scenarios import scenario_yaml
    from ..sim import generate, passages

    target = OutFile(args.out, force=args.force) if args.out is not None else None
    kw = {"robots": args.robots} if args.kind != "pocket" else {}
    if args.radius is not None:
        kw["radius"] = args.radius
    if args.kind in ("random-swap", "warehouse"):
        kw["seed"] = args.seed
    if args.kind == "random-swap":
        kw["obstacles"] = args.obstacles
    kinds: dict[str, Callable[..., dict]] = {**generate.KINDS, **passages.KINDS}
    d = kinds[args.kind](**kw)
    command = " ".join(["fahpnav generate", args.kind]
                       + [f"--{k} {v:g}" if isinstance(v, float) else f"--{k} {v}"
                          for k, v in kw.items()])
    text = scenario_yaml(d, header=f"{command}  (this command writes this file again)")
    if target is None:
        sys.stdout.write(text)
        return 0
    with atomic_write(target.path) as fh:
        fh.write(text)
    print(f"wrote {args.out}: {len(d['robots'])} robot(s), "
          f"{len(d['world']['obstacles'])} obstacle(s)")
    return 0
