"""The benchmark harness (``make bench``): prints a table and writes ``docs/benchmarks.md``.

Sections: the machine; **whole runs** (start to the last arrival, stuck or time limit) of
fahp-cgt and ORCA (pyrvo) on the same generated random-swap and warehouse scenes, N = 100,
200 and 1,000, three seeds each: success rate, path increase over the robots that arrived,
makespan, and the whole-run cost per robot-step; a scale row at N = 5,000; FAHP's decision
cost for one robot alone; the compiled world queries; the compiled game search on the games
of whole runs (``bench_recorded.py``); the reproduction (``fahpnav reproduce --seeds 1``) and ``make
demo``; the game solver (``bench_game.py``); a profile of a whole run. Costs are medians over
the seeds, ratios against ORCA measured in the same run; quality figures are means.

Each (scene, N, seed, planner) cell runs in a subprocess of its own (a clean peak RSS, no
interference between cells) that reports one line per decision cycle; a cell that outlasts
``--budget`` seconds is stopped and reported as *partial* from the cycles it finished (its
robots still driving count as not arrived). ``python benchmarks/run.py --quick`` is a smoke
run (small N, docs left alone). No test asserts a timing.
"""

from __future__ import annotations

import argparse
import contextlib
import cProfile
import datetime
import io
import pstats
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_game  # noqa: E402
import bench_recorded  # noqa: E402
from bench_decision import (  # noqa: E402
    BATCH_COLUMNS,
    BATCH_GAP_R,
    BATCH_SIZES,
    FAHP_COLUMNS,
    bench_batch,
    bench_fahp,
)
from bench_kernels import bench_kernels  # noqa: E402
from common import (  # noqa: E402
    fmt,
    machine,
    make_scene,
    markdown_table,
    mean,
    median,
    run_cell,
    say,
)
from docmerge import merge_document  # noqa: E402
from targets import SCENES, TARGETS_HEADING, game_median, summary_text  # noqa: E402

from fahpnav.io.files import atomic_write  # noqa: E402
from fahpnav.planners import planner_for  # noqa: E402
from fahpnav.sim import simulate  # noqa: E402
from fahpnav.sim.scenario import from_dict  # noqa: E402

__all__ = ["markdown_table", "summary_text", "game_median", "WHOLE_COLUMNS"]

DOC = HERE.parent / "docs" / "benchmarks.md"
SIZES = (100, 200, 1000)
QUICK_SIZES = (20, 50)
SEEDS = (0, 1, 2)
SCALE_N = 5000
#: The whole runs' planners: ours, ORCA (the targets' reference) and HRVO (navground's;
#: the README's third column). The scale row (N = 5,000) runs the first two only: HRVO's
#: per-robot Python glue (about 250 us a robot-step) would take over an hour there.
PLANNERS = ("fahp-cgt", "orca", "hrvo")
SCALE_PLANNERS = PLANNERS[:2]
#: The whole-runs table's rows are told apart by these columns (docmerge.merge_rows).
WHOLE_KEY = 3
WHOLE_COLUMNS = ("scene", "N", "planner", "seeds", "arrived %", "stuck", "collisions",
                 "obstacle hits", "increase % (arrived)", "makespan s", "cycles",
                 "us/robot-step", "planner us/robot-step", "ours/ORCA", "peak RSS MB",
                 "note")


# --------------------------------------------------------------------------- scenes


# --------------------------------------------------------------------------- sections


def bench_whole(kinds, sizes, seeds, budget: float, planners=PLANNERS) -> list[dict]:
    """Whole runs of ``planners`` on each (scene, N, seed); one row per (scene, N,
    planner): quality as means over the seeds, costs as medians, ours / ORCA the ratio of
    the median whole-run costs (when both ran)."""
    rows = []
    for kind in kinds:
        for n in sizes:
            cells = {}
            for planner in planners:
                cells[planner] = []
                for seed in seeds:
                    say(f"whole: {kind} N={n} seed {seed} {planner} (budget {budget:g} s) ...")
                    c = run_cell({"scene": kind, "n": n, "seed": seed, "planner": planner},
                                 budget)
                    cells[planner].append(c)
                    d = c["done"] or {}
                    say(f"  {c['cycles_done']} cycles in {c['wall']:.1f} s, "
                        f"{fmt(c['us'])} us/robot-step, arrived {d.get('arrived', '?')}/{n}"
                        + (" (stopped at the budget: partial)" if c["stopped"] else ""))
            cost = {p: median([c["us"] for c in cs]) for p, cs in cells.items()}
            for planner, cs in cells.items():
                # a run stopped at the budget reports no arrivals or collisions: the counts
                # are over the finished runs, empty when none finished (never invented zeros)
                done = [c["done"] for c in cs if c["done"]]
                arrived = [d.get("arrived", 0) for d in done]
                notes = []
                partial = sum(c["stopped"] for c in cs)
                if partial:
                    notes.append(f"{partial} of {len(cs)} runs stopped at the {budget:g} s "
                                 "budget (partial: its arrivals and collisions are not "
                                 "recorded; counts over the finished runs)")

                def total(key, done=done):
                    return sum(d.get(key, 0) for d in done) if done else None
                inexact = sum(d.get("inexact_games") or 0 for d in done)
                stops = sum(d.get("inexact_solves") or 0 for d in done)
                if inexact or stops:
                    notes.append(f"{inexact} inexact games ({stops} solves not exact, "
                                 "those of games that grew included)")
                rows.append({
                    "scene": kind, "N": n, "planner": planner, "seeds": len(cs),
                    "arrived %": 100.0 * float(np.mean(arrived)) / n if done else None,
                    "stuck": total("stuck"), "partial": partial,
                    "collisions": total("collisions"),
                    "obstacle hits": total("obstacle_collisions"),
                    "increase % (arrived)": mean([d.get("increase") for d in done]),
                    "makespan s": mean([d.get("makespan") for d in done]),
                    "cycles": median([c["cycles_done"] for c in cs]),
                    "us/robot-step": cost[planner],
                    "planner us/robot-step": median([c["plan_us"] for c in cs]),
                    "ours/ORCA": (cost["fahp-cgt"] / cost["orca"]) if planner == "fahp-cgt"
                    and cost.get("fahp-cgt") and cost.get("orca") else None,
                    "peak RSS MB": max(c["rss_mb"] for c in cs),
                    "note": "; ".join(notes) or None,
                    "generate_s": cs[0]["head"]["generate_s"],
                    "load_s": cs[0]["head"]["load_s"]})
    return rows


def bench_command(label: str, args: list[str], budget: float, runs: int = 3) -> dict:
    """``fahpnav ARGS --out TMP`` ``runs`` times, each in a fresh process: the median wall
    time (``wall_s``) and every run's (``walls``); ``ok`` if every run exited 0 within the
    ``budget`` (s, per run). ``make demo`` runs ``demo --seeds 3``."""
    walls, ok = [], True
    for k in range(runs):
        with tempfile.TemporaryDirectory() as tmp:
            say(f"{label} ({k + 1}/{runs}): fahpnav {' '.join(args)} ...")
            t = time.perf_counter()
            try:
                p = subprocess.run([sys.executable, "-m", "fahpnav.cli", *args, "--out",
                                    tmp + "/out"], capture_output=True, text=True,
                                   timeout=budget)
                ok &= p.returncode == 0
            except subprocess.TimeoutExpired:
                ok = False
            walls.append(time.perf_counter() - t)
        say(f"  {walls[-1]:.1f} s" + ("" if ok else " (failed or stopped)"))
        if not ok:
            break
    return {"wall_s": float(np.median(walls)), "walls": walls, "ok": ok}


def bench_games(count: int, alternatives: bool) -> str:
    say(f"game solver: {count} instances a row (bench_game.py) ...")
    with contextlib.redirect_stdout(sys.stderr):  # its rows are progress here
        rows = bench_game.bench_solver(count)
        alt = bench_game.bench_alternatives(count) if alternatives else []
    text = bench_game.NOTES.format(count=count, machine=bench_game.machine(),
                                   table="\n".join(rows))
    if alt:
        text += bench_game.ALT_NOTES.format(table="\n".join(alt))
    return text


def profile_run(kind: str, n: int, top: int = 12) -> str:
    """cProfile of a whole fahp-cgt run on a generated scene (in this process): our
    functions (and scipy's) by cumulative time."""
    say(f"profile: {kind} N={n}, fahp-cgt, whole run ...")
    s = from_dict(make_scene(kind, n))
    prof = cProfile.Profile()
    prof.enable()
    simulate(s, planner_for(s), seed=0)
    prof.disable()
    buf = io.StringIO()
    st = pstats.Stats(prof, stream=buf).sort_stats("cumulative")
    total = st.total_tt
    rows = []
    for (file, line, func), (_cc, nc, _tt, ct, _callers) in st.stats.items():
        if "fahpnav" in file or "scipy" in file:
            where = file.split("site-packages/")[-1].split("src/")[-1]
            rows.append({"function": f"`{where}:{line}({func})`", "calls": nc,
                         "cumulative s": ct, "share": f"{100 * ct / total:.0f}%"})
    rows.sort(key=lambda r: -r["cumulative s"])
    return markdown_table(("function", "calls", "cumulative s", "share"), rows[:top])


# --------------------------------------------------------------------------- the document


def render(m: dict, sections: dict, opts: dict) -> str:
    narrowed = " ".join(f"`--{k} {v}`" if v is not True else f"`--{k}`"
                        for k, v in opts.get("given", {}).items())
    skipped = (f" (that run: {narrowed}; what it left out is from earlier runs, its rows "
               f"marked so)" if narrowed else "")
    out = ["# Benchmarks", "",
           f"Generated by `python benchmarks/run.py` (`make bench`) on "
           f"{datetime.date.today().isoformat()}{skipped}. Machine: {m['platform']}; "
           f"{m['cpu']}, "
           f"{m['cores']} cores; Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, "
           f"pyrvo {m['pyrvo']}. A shared machine: costs are medians, and timings move by "
           f"tens of percent from run to run. No test asserts a timing. A section "
           f"this run did not produce (skipped, or written by hand after an earlier run) "
           f"is kept as it was, and a target it did not measure again is marked as an "
           f"earlier run's (`benchmarks/docmerge.py`).", ""]
    if "summary" in sections:
        out += [TARGETS_HEADING, "", sections["summary"], ""]
    if "whole" in sections:
        out += ["## Whole runs", "",
                f"Generated scenes (`fahpnav generate`, the scene's seed = the noise seed "
                f"{', '.join(map(str, opts['seeds']))}): *random-swap* with M = N/5 obstacles, "
                f"*warehouse* (N shelves); noise 3% (the files' default); fahp-cgt "
                f"(default profile), ORCA (pyrvo) and HRVO (navground; the routes of "
                f"`fahpnav.planners.route` for all three) on the same files, each run in a "
                f"subprocess of its own, from the start to the last arrival, stuck robot or "
                f"the time limit. *arrived %*: mean over the seeds; *stuck*, *collisions* "
                f"(colliding pairs), *obstacle hits*: summed over the seeds; *increase %*: "
                f"mean path increase over the straight line of the robots that arrived; "
                f"*makespan*: the last arrival, runs where all arrived; *us/robot-step*: the "
                f"whole run's step time (planner plus the simulator's continuous collision "
                f"checks) over the robot-steps of the robots still driving, median over the "
                f"seeds; *planner*: the `plan` calls alone; *ours/ORCA*: the ratio of the "
                f"medians. A run is stopped after {opts['budget']:g} s and reported as "
                f"partial.", "", sections["whole"], ""]
        if sections.get("gen"):
            out += ["Generating and loading the scenes (s, one process):", "",
                    sections["gen"], ""]
    if "fahp" in sections:
        out += ["## FAHP decision cost, one robot alone", "",
                f"`planner.plan` for a single robot with no neighbours (LiDAR scan, candidate "
                f"scoring, choice; no game can form; `benchmarks/bench_decision.py`), noise "
                f"sigma 0.03 as in the bundled scenes. *us/robot-step*, *min us*: the robot "
                f"held in place, the same decision {opts['calls']} times a repeat, median and "
                f"least of {opts['repeats']} repeats (held, it counts as stalled: from its "
                f"20th call it queries its route, from its 40th fahp-cgt tests whether it "
                f"gives way). *trip*: every decision of a whole run of the robot alone, start "
                f"to goal (seed 0), the median and the mean.", "",
                sections["fahp"], ""]
        if sections.get("batch"):
            out += [f"The same decision for many robots in one call (`plan` is vectorised "
                    f"over the robots): robots {BATCH_GAP_R:g} R apart in an empty world, "
                    f"out of each other's sensing, so no game forms; per call and per robot "
                    f"(median of {opts['repeats']} repeats). One robot alone pays the "
                    f"call's fixed cost, which a crowd shares:", "", sections["batch"], ""]
    if "kernels" in sections:
        out += ["## Compiled world queries", "",
                "The static world's clearances and ray casts are compiled loops "
                "(`fahpnav.core.kernels`, numba), the values of the numpy formulas they "
                "replaced bit for bit (`benchmarks/numpy_world.py`; tests/test_kernels.py). "
                "Per call, "
                "every pair, at the sizes of the paper's scenes (one or four robots: a "
                "position, 14 candidate moves, 13 rays each), median of "
                f"{opts['kernel_repeats']} repeats (`python benchmarks/bench_kernels.py`):", "",
                sections["kernels"], ""]
    if "recorded" in sections:
        out += ["## The compiled game search", "",
                "Every game a whole fahp-cgt run (seed 0) hands to the solver, recorded, then "
                "solved again twice in one process, alternating: with the default limits "
                "(the compiled search, `fahpnav.core.game.dfs`) and with `dfs_node_limit=0` "
                "(reduction and the Python searches, as before it). Times are the whole "
                "`solve` call, summed over the games (`python benchmarks/bench_recorded.py`):",
                "", sections["recorded"], ""]
    if "reproduce" in sections:
        out += ["## Reproduction and demo", "", sections["reproduce"], ""]
    if "profile" in sections:
        out += ["## Where a whole run's time goes", "", sections["profile"], ""]
    if "game" in sections:
        out += [sections["game"].rstrip("\n"), ""]
    return "\n".join(out).rstrip("\n") + "\n"


# --------------------------------------------------------------------------- main


def fail(msg: str):
    """Bad input: one line on stderr naming the problem, exit code 2 (argparse's)."""
    print(f"run.py: error: {msg}", file=sys.stderr)
    raise SystemExit(2)


def parse_sizes(text: str, least: int = 1, what: str = "--sizes") -> tuple[int, ...]:
    try:
        sizes = tuple(int(x.replace("_", "")) for x in text.split(",") if x.strip())
    except ValueError:
        fail(f"{what}: expected integers like 10,100, got {text!r}")
    if not sizes or min(sizes) < least:
        fail(f"{what}: need integers >= {least}, got {text!r}")
    return sizes


SECTIONS = ("whole", "fahp", "kernels", "recorded", "reproduce", "profile", "game")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="smoke run: N = 20, 50, one seed, few instances, docs untouched")
    ap.add_argument("--sizes", help="fleet sizes of the whole runs, e.g. 100,200,1000 "
                    "(the default)")
    ap.add_argument("--seeds", help="seeds of the whole runs (default 0,1,2)")
    ap.add_argument("--scenes", help=f"scene kinds of the whole runs (default "
                    f"{','.join(SCENES)})")
    ap.add_argument("--planners", help=f"planners of the whole runs (default "
                    f"{','.join(PLANNERS)}); rows of others already in the file are kept")
    ap.add_argument("--scale", type=int, default=SCALE_N, help="one more whole run per scene "
                    "and planner at this N, seed 0 (default 5000; 0: none)")
    ap.add_argument("--budget", type=float, default=1800.0,
                    help="seconds per whole run before it is stopped (default 1800)")
    ap.add_argument("--skip", default="", help=f"comma-separated sections to leave out: "
                    f"{', '.join(SECTIONS)}")
    ap.add_argument("--out", help=f"Markdown file to write (default {DOC.relative_to(HERE.parent)}"
                    f"; with --quick nothing is written unless --out is given)")
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args(argv)
    skip = {x.strip() for x in args.skip.split(",") if x.strip()}
    planners = tuple(x.strip() for x in (args.planners or ",".join(PLANNERS)).split(",")
                     if x.strip())
    from fahpnav.planners import PLANNERS as KNOWN

    scenes = tuple(x.strip() for x in (args.scenes or ",".join(SCENES)).split(",") if x.strip())
    if not scenes or set(scenes) - set(SCENES):
        fail(f"--scenes: unknown scene(s) "
             f"{', '.join(sorted(set(scenes) - set(SCENES))) or '(none given)'}; "
             f"choose from {', '.join(SCENES)}")
    if not planners or set(planners) - set(KNOWN):
        fail(f"--planners: unknown planner(s) "
             f"{', '.join(sorted(set(planners) - set(KNOWN))) or '(none given)'}; "
             f"choose from {', '.join(sorted(KNOWN))}")
    if skip - set(SECTIONS):
        fail(f"--skip: unknown section(s) {', '.join(sorted(skip - set(SECTIONS)))}; "
             f"choose from {', '.join(SECTIONS)}")
    sizes = parse_sizes(args.sizes) if args.sizes else (QUICK_SIZES if args.quick else SIZES)
    seeds = parse_sizes(args.seeds, 0, "--seeds") if args.seeds else ((0,) if args.quick else SEEDS)
    opts = {"calls": 20 if args.quick else 200, "repeats": 3 if args.quick else 7,
            "kernel_repeats": 3 if args.quick else 5,
            "budget": args.budget, "seeds": seeds}
    # the options that narrowed this run (named in the file's first line): the sections,
    # rows and settings that came from it, against those kept from earlier runs
    narrowing = ("skip", "planners", "scenes", "sizes", "seeds", "scale", "budget", "quick")
    opts["given"] = {k: (",".join(sorted(skip)) if k == "skip" else getattr(args, k))
                     for k in narrowing if getattr(args, k) != ap.get_default(k)}
    m = machine()
    say("machine: " + ", ".join(f"{k} {v}" for k, v in m.items()))
    sec: dict[str, str] = {}
    whole, game_text, repro, demo = [], None, None, None
    if "whole" not in skip:
        whole = bench_whole(scenes, sizes, seeds, args.budget, planners)
        scale = [p for p in planners if p in SCALE_PLANNERS]
        if args.scale and not args.quick and scale:
            whole += bench_whole(scenes, (args.scale,), (0,), args.budget, scale)
        sec["whole"] = markdown_table(WHOLE_COLUMNS, whole)
        first = {}  # one row per scene and N: its first planner's (every run generates it)
        for r in whole:
            first.setdefault((r["scene"], r["N"]), r)
        gen = [{"scene": r["scene"], "N": r["N"], "generate s": r["generate_s"],
                "load s": r["load_s"]} for r in first.values()]
        sec["gen"] = markdown_table(("scene", "N", "generate s", "load s"), gen)
    fahp, batch = [], []
    if "fahp" not in skip:
        fahp = bench_fahp(opts["calls"], opts["repeats"])
        sec["fahp"] = markdown_table(FAHP_COLUMNS, fahp)
        batch = bench_batch(10 * opts["calls"], opts["repeats"],
                            BATCH_SIZES[:2] if args.quick else BATCH_SIZES)
        sec["batch"] = markdown_table(BATCH_COLUMNS, batch)
    if "kernels" not in skip:
        sec["kernels"] = bench_kernels(opts["calls"], opts["kernel_repeats"])
    if "recorded" not in skip:
        # the whole runs' sizes if given, else two (a crowd, and the issue's 1,000 robots)
        sec["recorded"] = bench_recorded.section(
            parse_sizes(args.sizes) if args.sizes else QUICK_SIZES if args.quick else (200, 1000))
    if "reproduce" not in skip:
        repro = bench_command("reproduce", ["reproduce", "--seeds", "1"], 1200.0,
                              1 if args.quick else 3)
        demo = None if args.quick else bench_command("demo", ["demo", "--seeds", "3"],
                                                          1200.0)
        def spread(r):
            w = r["walls"]
            return "one run" if len(w) == 1 else \
                f"median of {len(w)} runs, {min(w):.1f}-{max(w):.1f} s"
        sec["reproduce"] = (f"`fahpnav reproduce --seeds 1` (every paper scenario, every "
                            f"column; the exact run and one noise seed each), wall time: "
                            f"**{repro['wall_s']:.1f} s** ({spread(repro)})"
                            + ("" if repro["ok"] else " (failed or stopped)") + "."
                            + ("" if demo is None else
                               f" `fahpnav demo --seeds 3` (what `make demo` runs, the install "
                               f"aside): **{demo['wall_s']:.1f} s** ({spread(demo)})."))
    if "profile" not in skip:
        n = 50 if args.quick else 200
        sec["profile"] = (f"cProfile of a whole fahp-cgt run on the generated {n}-robot "
                          f"random-swap scene (seed 0); our functions (and scipy's) by "
                          f"cumulative time:\n\n" + profile_run("random-swap", n))
    if "game" not in skip:
        game_text = bench_games(5 if args.quick else 50, alternatives=not args.quick)
        sec["game"] = game_text
    sec["summary"] = summary_text(whole, game_text, repro, demo, fahp, batch)
    text = render(m, sec, opts)
    print(text)
    out = args.out or (None if args.quick else DOC)
    if out and not args.no_write:
        # what this run did not produce stays (docmerge: hand sections, skipped ones)
        old = Path(out).read_text() if Path(out).exists() else None
        text = merge_document(text, old, {TARGETS_HEADING: [(1, 1)],
                                           "## Whole runs": [(WHOLE_KEY, -1), (2, -1)]})
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        with atomic_write(out) as fh:
            fh.write(text)
        say(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
