"""The argument parser of ``fahpnav``: one ``_add_*`` function per subcommand."""

from __future__ import annotations

import argparse

from ..core import ahp as fahp
from . import commands as c
from .errors import UsageError

__all__ = ["build_parser"]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, no usage dump
        raise UsageError(message)


def _add_weights(sub) -> None:
    w = sub.add_parser("weights", help="objective weights of a preference matrix")
    src = w.add_mutually_exclusive_group(required=True)
    src.add_argument("--preset", help=f"one of {', '.join(fahp.PRESETS)}")
    src.add_argument("--matrix", help='rows by ";", cells by ",", e.g. "1,2,4;1/2,1,1;1/4,1,1"')
    w.add_argument("--method", default="crisp", help=f"one of {', '.join(fahp.METHODS)} "
                   "(default crisp, by measurement: see README)")
    w.add_argument("--spread", type=float, default=1.0, help="fuzzy spread d >= 0 (default 1)")
    w.add_argument("--json", action="store_true", help="print one JSON object")
    w.set_defaults(func=c.cmd_weights)


def _add_scenarios(sub) -> None:
    sc = sub.add_parser("scenarios", help="list the bundled scenarios")
    sc.set_defaults(func=c.cmd_scenarios)


def _add_validate(sub) -> None:
    v = sub.add_parser("validate", help="check a scenario file")
    v.add_argument("scenario", help="a scenario file or bundled name")
    v.set_defaults(func=c.cmd_validate)


def _add_run(sub) -> None:
    r = sub.add_parser("run", help="simulate one scenario")
    r.add_argument("scenario", help="a scenario file or bundled name")
    r.add_argument("--planner", help="fahp-cgt (default of the file), fahp, orca")
    r.add_argument("--rule", help="arbitration rule: utilitarian, nash-bargaining, nash-loss")
    r.add_argument("--preference", help='dist, safety or a matrix "1,2,4;1/2,1,1;1/4,1,1"')
    r.add_argument("--method", help=f"weighting method: {', '.join(fahp.METHODS)}")
    r.add_argument("--profile", help="planner profile: fahpnav (default) or paper (the "
                   "method as printed, docs/paper-profile.md)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="any scenario parameter by its dotted name, e.g. planner.horizon=6 "
                   "(repeatable)")
    r.add_argument("--seed", type=int, default=0, help="seed of the noise (default 0)")
    r.add_argument("--noise", type=float, help="noise sigma; 0 gives the exact run")
    r.add_argument("--alone", action="store_true",
                   help="also run each robot alone and report the increase over it")
    r.add_argument("--out", help="write result.json, trajectories.csv, trajectory.png here")
    r.add_argument("--gif", action="store_true", help="also write run.gif (needs --out)")
    r.add_argument("--json", action="store_true", help="print the result as JSON")
    r.set_defaults(func=c.cmd_run)


def _add_compare(sub) -> None:
    cp = sub.add_parser("compare", help="planners side by side on one scenario")
    cp.add_argument("scenario", help="a scenario file or bundled name")
    cp.add_argument("--planners", default="fahp-cgt,orca,fahp",
                    help="comma-separated planner names (default fahp-cgt,orca,fahp)")
    cp.add_argument("--seeds", type=int, default=5,
                    help="noise seeds per planner, besides the exact run (default 5)")
    cp.add_argument("--profile", help="planner profile for every planner that has one: "
                    "fahpnav (default) or paper")
    cp.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario parameter by its dotted name (repeatable); planner "
                    "parameters reach every planner that takes them")
    cp.add_argument("--out", help="write compare.json, compare.md, compare.png here")
    cp.add_argument("--gif", action="store_true",
                    help="also an animation of each planner's exact run (needs --out)")
    cp.set_defaults(func=c.cmd_compare)


def _add_reproduce(sub) -> None:
    rp = sub.add_parser("reproduce", help="every paper scenario, ours vs the paper vs baselines")
    rp.add_argument("--seeds", type=int, default=5, help="noise seeds per scenario (default 5)")
    rp.add_argument("--out", default="out/reproduce", help="output directory")
    rp.add_argument("--workers", type=int, help="processes (default: one per core)")
    rp.add_argument("--profile", help="run every column under this planner profile "
                    "(fahpnav or paper; default: each column's own)")
    rp.set_defaults(func=c.cmd_reproduce)


def _add_generate(sub) -> None:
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
        k.set_defaults(func=c.cmd_generate)


def _add_sweep(sub) -> None:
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
    sw.add_argument("--profile", help="planner profile(s): fahpnav, paper or fahpnav,paper "
                    "(= --set planner.profile=...)")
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
    sw.set_defaults(func=c.cmd_sweep)


def _add_plot_sweep(sub) -> None:
    ps = sub.add_parser("plot-sweep", help="a metric against a parameter from a sweep")
    ps.add_argument("dir", help="a sweep's output directory")
    ps.add_argument("--x", required=True, help="a parameter (or scenario, planner, robots)")
    ps.add_argument("--y", required=True, help="a metric, e.g. mean_increase_pct")
    ps.add_argument("--hue", help="one line per value of this parameter")
    ps.add_argument("--out", help="the PNG to write (default DIR/Y-vs-X.png)")
    ps.set_defaults(func=c.cmd_plot_sweep)


def _add_demo(sub) -> None:
    d = sub.add_parser("demo", help="the main job of `make demo`")
    d.add_argument("--out", default="out/demo", help="output directory")
    d.add_argument("--seeds", type=int, default=5, help="noise seeds per scenario (default 5)")
    d.add_argument("--workers", type=int, help="processes (default: one per core)")
    d.set_defaults(func=c.cmd_demo)


def _add_ablate(sub) -> None:
    a = sub.add_parser("ablate", help="each addition of ours alone: remove-one from ours, "
                       "add-one to the paper's method, over seeds, with 95% intervals")
    a.add_argument("scenario", nargs="+", help="scenario files or bundled names")
    a.add_argument("--profile", help="only one family: fahpnav (remove-one) or paper "
                   "(add-one); default both")
    a.add_argument("--seeds", type=int, default=10, help="noise seeds per variant "
                   "(default 10)")
    a.add_argument("--workers", type=int, help="processes (default: one per core)")
    a.add_argument("--resume", action="store_true", help="finish the ablation already in "
                   "--out")
    a.add_argument("--out", default="out/ablate", help="output directory (default "
                   "out/ablate)")
    a.set_defaults(func=c.cmd_ablate)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="fahpnav", description="Multi-robot navigation with fuzzy AHP and "
                "cooperative game theory (Sensors 2020, 20(10), 2827).")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _add_weights(sub)
    _add_scenarios(sub)
    _add_validate(sub)
    _add_run(sub)
    _add_compare(sub)
    _add_reproduce(sub)
    _add_generate(sub)
    _add_sweep(sub)
    _add_ablate(sub)
    _add_plot_sweep(sub)
    _add_demo(sub)
    return p
