"""The argument parser of ``fahpnav``: one ``_add_*`` function per subcommand, each with a
description, its defaults (shown by the formatter) and its units. Lengths are in scenario
units: px for the 20 px robots of Sim I-II style scenes, m for the 1.1 m robots of the
warehouse (``fahpnav.viz.units``); times in seconds."""

from __future__ import annotations

import argparse
import re

from .._version import __version__
from ..core import ahp as fahp
from . import commands as c
from . import sweeps as sw
from .errors import UsageError
from .options import (
    MAX_NOISE,
    kinematics_model,
    kinematics_models,
    noise_sigma,
    non_negative_float,
    non_negative_int,
    positive_float,
    positive_int,
)

__all__ = ["build_parser"]

_ARG = re.compile(r"^argument ([^:/ ]+)(?:/[^:]+)?: ")


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        # no prefixes of options: `compare --seed 1` ran `--seeds 1`, and `sweep --seed 2`
        # seeds 0 and 1, without a word (a new user's trial); a mistyped option is refused
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message: str):  # one line naming the option, no usage dump
        raise UsageError(_ARG.sub(r"\1: ", message))


class _Help(argparse.RawDescriptionHelpFormatter):
    """Descriptions as written; each option's default appended where it has a real one
    (not for flags and options whose absence means 'the scenario's own')."""

    def _get_help_string(self, action):
        text = action.help or ""
        d = action.default
        if "default" in text or d is None or d is False or d == [] or \
                d is argparse.SUPPRESS or not action.option_strings:
            return text
        return f"{text} (default: %(default)s)"


def _sub(sub, name: str, help_: str, description: str):
    return sub.add_parser(name, help=help_, description=description, formatter_class=_Help,
                          parents=[_common()])


def _common() -> argparse.ArgumentParser:
    """--debug, --quiet and --version, accepted after the subcommand too."""
    p = argparse.ArgumentParser(add_help=False, allow_abbrev=False)
    p.add_argument("--version", action="version", version=f"fahpnav {__version__}",
                   help="print the version and exit")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                   help="on an error, also print the traceback")
    p.add_argument("--quiet", action="store_true", default=argparse.SUPPRESS,
                   help="no progress bars or progress lines on stderr")
    return p


def _out(p, what: str, default=None, file: bool = False) -> None:
    p.add_argument("--out", default=default, help=what)
    p.add_argument("--force", action="store_true",
                   help=("replace the file if it exists" if file else
                         "write into --out even if it is not empty (files of the same name "
                         "are replaced)"))


def _video(p, what: str) -> None:
    p.add_argument("--video", nargs="?", const="mp4", choices=("mp4", "gif"),
                   help=f"also an animation of {what} (needs --out): mp4 (the default when "
                   "the option is given alone: a tenth of the GIF's size, measured on sim2-12; "
                   "needs the extra [video]) or gif")
    p.add_argument("--gif", action="store_true", help="the same as --video gif")


def _add_weights(sub) -> None:
    w = _sub(sub, "weights", "objective weights of a preference matrix",
             "The weights of the three objectives (distance to target, collision safety, "
             "rotation) of a 3x3\npairwise preference matrix (the planners take only 3x3; "
             "here any n x n, its\nobjectives numbered), with lambda_max, CI and CR. "
             "A matrix that is not reciprocal,\nor whose CR is not below 0.1, is refused.")
    src = w.add_mutually_exclusive_group(required=True)
    src.add_argument("--preset", help=f"one of {', '.join(fahp.PRESETS)} (the paper's)")
    src.add_argument("--matrix", help='rows by ";", cells by ",", e.g. "1,2,4;1/2,1,1;1/4,1,1"')
    w.add_argument("--method", default="crisp", help=f"one of {', '.join(fahp.METHODS)}; "
                   "crisp by measurement (README)")
    w.add_argument("--spread", type=non_negative_float, default=1.0,
                   help="fuzzy spread d >= 0 (Table 1; no unit)")
    w.add_argument("--json", action="store_true", help="print one JSON object")
    w.set_defaults(func=c.cmd_weights)


def _add_scenarios(sub) -> None:
    sc = _sub(sub, "scenarios", "list the bundled scenarios",
              "The bundled scenarios: name, robots, units (px or m), world size and the "
              "first line of\nthe description.")
    sc.set_defaults(func=c.cmd_scenarios)


def _add_planners(sub) -> None:
    pl = _sub(sub, "planners", "list the planners, or one planner's parameters",
              "Without NAME: every planner, how many parameters it has and whether it is "
              "installed.\nWith NAME: each parameter (a scenario's `planner:` key, or --set "
              "planner.KEY=VALUE),\nits default, its value under `profile: paper`, and what "
              "it does, with the measurement\nbehind a tuned default.")
    pl.add_argument("name", nargs="?", metavar="NAME", help="a planner, e.g. fahp-cgt")
    pl.add_argument("--json", action="store_true", help="print JSON")
    pl.set_defaults(func=c.cmd_planners)


def _kinematics(p) -> None:
    p.add_argument("--kinematics", type=kinematics_model, help="every robot's motion "
                   "model: holonomic (the paper's) or unicycle (turn rate and accelerations "
                   "limited, src/fahpnav/sim/kinematics.py; the file's limits kept)")


def _kinematics_both(p) -> None:
    p.add_argument("--kinematics", type=kinematics_models, default="holonomic",
                   help="the robots' motion model: holonomic (the paper's; default), "
                   "unicycle, or both (one table each)")


def _add_validate(sub) -> None:
    v = _sub(sub, "validate", "check a scenario file",
             "Every check that `run` makes before it starts: the YAML (no duplicate keys, "
             "no aliases,\nat most 50 MB), the schema, the placement of starts and goals, "
             "the planner's parameters,\nand the planner started on the scenario. Prints "
             "one line: ok, or the problem.")
    v.add_argument("scenario", help="a scenario file or bundled name")
    v.set_defaults(func=c.cmd_validate)


def _add_run(sub) -> None:
    r = _sub(sub, "run", "simulate one scenario",
             "Simulate one scenario and print a table per robot (times in s, lengths in "
             "the scenario's\nunits). With --out: result.json, trajectories.csv, "
             "trajectory.png (and an animation).\nA long run shows its cycles on stderr.")
    r.add_argument("scenario", help="a scenario file or bundled name")
    r.add_argument("--planner", help="fahp-cgt, fahp, orca, hrvo, ... (default: the "
                   "scenario's)")
    r.add_argument("--rule", help="arbitration rule: utilitarian, nash-bargaining, nash-loss")
    r.add_argument("--preference", help='dist, safety or a matrix "1,2,4;1/2,1,1;1/4,1,1"')
    r.add_argument("--method", help=f"weighting method: {', '.join(fahp.METHODS)}")
    r.add_argument("--profile", help="planner profile: fahpnav or paper (the method as "
                   "printed, docs/paper-profile.md)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="any scenario parameter by its dotted name, e.g. planner.horizon=6 "
                   "(repeatable)")
    r.add_argument("--seed", type=non_negative_int, default=0, help="seed of the noise")
    r.add_argument("--noise", type=noise_sigma, help=f"noise sigma in [0, {MAX_NOISE:g}] "
                   "(a fraction: range x (1 + N(0, s^2)), position + N(0, (s step)^2)); 0 "
                   "gives the exact run (default: the scenario's)")
    _kinematics(r)
    r.add_argument("--alone", action="store_true",
                   help="also run each robot alone and report the increase over it")
    _out(r, "write result.json, trajectories.csv, trajectory.png in this directory")
    _video(r, "the run (run.mp4 or run.gif)")
    r.add_argument("--json", action="store_true", help="print the result as JSON")
    r.set_defaults(func=c.cmd_run)


def _add_compare(sub) -> None:
    cp = _sub(sub, "compare", "planners side by side on one scenario",
              "Each planner's exact run (noise 0) and --seeds noise runs on one scenario, "
              "common random\nnumbers; a Markdown table (times in s). With --out: "
              "compare.json, compare.md, compare.png.")
    cp.add_argument("scenario", help="a scenario file or bundled name")
    cp.add_argument("--planners", default="fahp-cgt,orca,fahp",
                    help="comma-separated planner names")
    cp.add_argument("--seeds", type=positive_int, default=5,
                    help="noise seeds per planner, besides the exact run")
    cp.add_argument("--profile", help="planner profile for every planner that has one: "
                    "fahpnav (default) or paper")
    cp.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario parameter by its dotted name (repeatable); planner "
                    "parameters reach every planner that takes them")
    _kinematics(cp)
    _out(cp, "write compare.json, compare.md, compare.png in this directory")
    _video(cp, "each planner's exact run (PLANNER.mp4 or .gif)")
    cp.set_defaults(func=c.cmd_compare)


def _add_reproduce(sub) -> None:
    rp = _sub(sub, "reproduce", "every paper scenario, ours vs the paper vs baselines",
              "Every paper scenario with every planner column (exact run + --seeds noise "
              "runs each, all\ncores): report.md, report.html (figures embedded), "
              "results.json and one figure per scenario.")
    rp.add_argument("--seeds", type=positive_int, default=5, help="noise seeds per scenario")
    _out(rp, "output directory", default="out/reproduce")
    rp.add_argument("--workers", type=positive_int, help="processes (default: one per core)")
    rp.add_argument("--profile", help="run every column under this planner profile "
                    "(fahpnav or paper; default: each column's own)")
    _kinematics_both(rp)
    rp.set_defaults(func=c.cmd_reproduce)


def _add_generate(sub) -> None:
    g = _sub(sub, "generate", "write a scenario file of any size",
             "A scenario file of any size (standard output without --out); the same "
             "arguments give the\nsame file, byte for byte. Sizes in robot radii R "
             "(src/fahpnav/sim/generate.py).")
    kinds = g.add_subparsers(dest="kind", required=True, parser_class=_Parser)
    for kind, text, rule in (
            ("circle", "robots on a ring swap with the antipode",
             "N robots evenly on a ring, each driving to the antipode; the ring is at least "
             "the Sim II ring,\nwith 3 robot diameters of arc between neighbours."),
            ("random-swap", "random trips in a box with random obstacles",
             "Random trips in a square box of 144 R^2 per robot and 400 R^2 per obstacle; "
             "obstacles\n(circles and rects, 1-3 R) leave room for two robots to pass; each "
             "trip is at least\na third of the side."),
            ("warehouse", "shelf-to-shelf tasks in a grid of shelves",
             "Shelf-to-shelf tasks: 8 R x 4 R shelves, about one per robot (the grid filled\n"
             "out), aisles 8 R wide, two pick slots per shelf face; each task goes from a\n"
             "slot to a slot of another shelf.")):
        k = kinds.add_parser(kind, help=text, description=rule + " Lengths in robot radii "
                             "R.", formatter_class=_Help, parents=[_common()])
        k.add_argument("--robots", type=positive_int, required=True,
                       help="number of robots N >= 1")
        k.add_argument("--radius", type=positive_float, help="robot radius R in scenario "
                       "units (default " + ("1.1 m, as sim3-*)" if kind == "warehouse"
                                            else "20 px, as sim2-*)"))
        if kind != "circle":
            k.add_argument("--seed", type=non_negative_int, default=0, help="random seed")
        if kind == "random-swap":
            k.add_argument("--obstacles", type=non_negative_int, default=0,
                           help="number of random obstacles M >= 0")
        _out(k, "write the scenario to this file (default: standard output)", file=True)
        k.set_defaults(func=c.cmd_generate)
    for kind, text, rule in (
            ("doorway", "a swap between two rooms through a door one robot wide",
             "Two rooms 18 R x 24 R joined by a door 4 R wide in a wall 2 R thick (two "
             "robots abreast\nneed 4.2 R); half the robots start in each room and drive to "
             "the mirror place in the\nother."),
            ("corridor", "robots from both ends of a corridor one robot wide",
             "Two rooms 18 R x 24 R joined by a corridor 3 R wide and 12 R long (two robots "
             "cannot pass\nin it); half the robots start in each room: one side must wait "
             "its turn."),
            ("pocket", "one robot, its goal behind a U-shaped pocket",
             "One robot whose straight line to its goal ends in a U-shaped pocket open "
             "toward it (inside\n6 R x 6 R): the local minimum of a straight-line distance "
             "objective.")):
        k = kinds.add_parser(kind, help=text, description=rule + " Lengths in robot radii "
                             "R.", formatter_class=_Help, parents=[_common()])
        if kind != "pocket":
            k.add_argument("--robots", type=positive_int, default=4,
                           help="number of robots, 1-14")
        k.add_argument("--radius", type=positive_float, help="robot radius R in scenario "
                       "units (default 20 px, as sim2-*)")
        _out(k, "write the scenario to this file (default: standard output)", file=True)
        k.set_defaults(func=c.cmd_generate)


def _add_sweep(sub) -> None:
    s = _sub(sub, "sweep", "scenarios x planners x parameter values x seeds, locally or "
             "on a Ray cluster",
             "The cartesian product of scenarios x planners x --set values x seeds; every "
             "run stored\ndurably as it finishes (--resume continues). Writes "
             "runs.parquet, aggregate.csv, aggregate.md.")
    s.add_argument("scenario", nargs="+", help="scenario files or bundled names")
    s.add_argument("--planners", help="comma-separated planner names (default: each "
                   "scenario's own)")
    s.add_argument("--seeds", type=positive_int, default=1,
                   help="noise seeds 0..K-1 per grid point")
    s.add_argument("--set", action="append", default=[], metavar="KEY=V1,V2",
                   help="a scenario parameter by its dotted name and the values to sweep, "
                   "e.g. planner.rule=nash-loss,utilitarian or fahp.method=crisp,buckley "
                   "(repeatable; a planner.K or fahp.K key goes only to the planners that "
                   "take K, the others run once)")
    s.add_argument("--profile", help="planner profile(s): fahpnav, paper or fahpnav,paper "
                   "(= --set planner.profile=...)")
    s.add_argument("--workers", type=positive_int, help="local: processes (default: one "
                   "per core); ray: CPUs of the local instance it starts")
    s.add_argument("--executor", choices=("local", "ray"), default="local",
                   help="local process pool or Ray")
    s.add_argument("--address", help="with --executor ray: the cluster to join, HOST:PORT "
                   "or auto (the one this machine belongs to); refused within 10 s if it "
                   "cannot be reached (default: start a local instance)")
    s.add_argument("--resume", action="store_true",
                   help="continue the sweep already in --out: runs only what is not recorded")
    s.add_argument("--out", required=True, help="output directory")
    s.add_argument("--force", action="store_true", help="start a new sweep in a non-empty "
                   "--out (the previous sweep's files are removed)")
    s.set_defaults(func=sw.cmd_sweep)


def _add_plot_sweep(sub) -> None:
    ps = _sub(sub, "plot-sweep", "a metric against a parameter from a sweep",
              "One metric of a sweep against one parameter: the mean with std error bars, "
              "one line per\n--hue value.")
    ps.add_argument("dir", help="a sweep's output directory")
    ps.add_argument("--x", required=True, help="a parameter (or scenario, planner, robots)")
    ps.add_argument("--y", required=True, help="a metric, e.g. mean_increase_pct")
    ps.add_argument("--hue", help="one line per value of this parameter")
    _out(ps, "the PNG to write (default DIR/Y-vs-X.png, DIR/Y-vs-X-by-HUE.png with --hue)",
         file=True)
    ps.set_defaults(func=sw.cmd_plot_sweep)


def _add_demo(sub) -> None:
    d = _sub(sub, "demo", "the main job of `make demo`",
             "The weights of the paper's matrices, then `reproduce` (what `make demo` runs: "
             "about 15-25 s on\ntwo cores, 35 s the first time, when numba compiles "
             "its kernels).")
    _out(d, "output directory", default="out/demo")
    d.add_argument("--seeds", type=positive_int, default=3,
                   help="noise seeds per scenario (default: 3, as `make demo`)")
    d.add_argument("--workers", type=positive_int, help="processes (default: one per core)")
    _kinematics_both(d)
    d.set_defaults(func=c.cmd_demo)


def _add_ablate(sub) -> None:
    a = _sub(sub, "ablate", "each addition of ours alone, with 95%% intervals",
             "Each addition of ours alone: remove-one from ours, add-one to the paper's "
             "method, over\nseeds, with 95% intervals. Writes ablation.md, ablation.csv, "
             "ablation.png; the runs\nin --out/runs (a sweep: --resume continues it).")
    a.add_argument("scenario", nargs="+", help="scenario files or bundled names")
    a.add_argument("--profile", help="only one family: fahpnav (remove-one) or paper "
                   "(add-one); default both")
    a.add_argument("--seeds", type=positive_int, default=10, help="noise seeds per variant")
    a.add_argument("--workers", type=positive_int, help="processes (default: one per core)")
    a.add_argument("--resume", action="store_true", help="finish the ablation already in "
                   "--out")
    a.add_argument("--out", default="out/ablate", help="output directory")
    a.add_argument("--force", action="store_true", help="start a new ablation in a "
                   "non-empty --out (the previous runs are removed)")
    a.set_defaults(func=sw.cmd_ablate)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="fahpnav", formatter_class=_Help, description=(
        "Multi-robot navigation with fuzzy AHP and cooperative game theory (Sensors 2020, "
        "20(10), 2827).\nExit codes: 0 done, 2 bad input (one line naming it), 1 an "
        "outside failure or a bug,\n130 interrupted."))
    p.add_argument("--version", action="version", version=f"fahpnav {__version__}")
    p.add_argument("--debug", action="store_true", help="on an error, also print the "
                   "traceback")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser,
                           metavar="COMMAND")
    for add in (_add_weights, _add_scenarios, _add_planners, _add_validate, _add_run, _add_compare,
                _add_reproduce, _add_generate, _add_sweep, _add_ablate, _add_plot_sweep,
                _add_demo):
        add(sub)
    return p
