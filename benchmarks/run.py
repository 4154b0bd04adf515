"""The benchmark harness (``make bench``): prints a table and writes ``docs/benchmarks.md``.

Sections: the machine; FAHP decision cost per robot-step in isolation; whole-step cost and
peak memory for N robots on generated random-swap and warehouse scenes, ours (fahp-cgt) and
ORCA (pyrvo) on the same scenes in the same run; a full warehouse run; the whole
reproduction (``fahpnav reproduce --seeds 1``); the game solver (``bench_game.py``,
regenerated); and a profile of our step. Medians everywhere; progress on stderr.

Each (scene, N, planner) cell runs in a subprocess of its own (a clean peak RSS, no
interference between cells) that reports one line per decision cycle; a cell that
outlasts ``--budget`` seconds is stopped and reported from the cycles it finished.
``python benchmarks/run.py --quick`` is a smoke run (small N, docs left alone).
"""

from __future__ import annotations

import argparse
import contextlib
import cProfile
import datetime
import io
import json
import math
import os
import platform
import pstats
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
try:
    import fahpnav  # noqa: F401
except ImportError:  # running from a clone without an install
    sys.path.insert(0, str(HERE.parent / "src"))

import bench_game  # noqa: E402

from fahpnav.io.files import atomic_write  # noqa: E402
from fahpnav.planners import make_planner  # noqa: E402
from fahpnav.sim import (  # noqa: E402
    Simulation,
    State,
    generate,  # noqa: E402
    simulate,
)
from fahpnav.sim.scenario import from_dict  # noqa: E402

DOC = HERE.parent / "docs" / "benchmarks.md"
SIZES = (10, 100, 1000, 5000)
QUICK_SIZES = (10, 100)
SCENES = ("random-swap", "warehouse")
PLANNERS = ("fahp-cgt", "orca")
OBSTACLES_PER_ROBOT = 0.2  # random-swap scenes: M = N / 5 obstacles
SCALE_COLUMNS = ("scene", "N", "obstacles", "planner", "cycles", "us/robot-step",
                 "planner us/robot-step", "ours/ORCA", "peak RSS MB", "largest game",
                 "note")
#: The issue's targets (#6), quoted in the summary.
TARGET_STEP_US, TARGET_GAME_MS, TARGET_REPRODUCE_S = 10.0, 2.0, 10.0


def say(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def machine() -> dict:
    import scipy

    cpu = "unknown CPU"
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    try:
        from importlib.metadata import version

        rvo = version("pyrvo")
    except Exception:  # noqa: BLE001 - any failure: not installed
        rvo = "not installed"
    return {"platform": platform.platform(), "cpu": cpu, "cores": os.cpu_count(),
            "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "pyrvo": rvo}


def cell(v) -> str:
    """A table cell: floats to 3 significant digits or whole numbers, thousands with commas."""
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:,.0f}" if abs(v) >= 100 else f"{v:.3g}" if abs(v) < 1 else f"{v:.1f}"
    return f"{v:,}" if isinstance(v, int) else str(v)


def markdown_table(columns, rows) -> str:
    """A Markdown table: numbers right-aligned, one row per dict (missing cells empty)."""
    numeric = [any(isinstance(r.get(c), int | float) for r in rows)
               and all(isinstance(r.get(c), int | float) or r.get(c) is None for r in rows)
               for c in columns]
    out = ["| " + " | ".join(columns) + " |",
           "|" + "|".join("---:" if n else "---" for n in numeric) + "|"]
    out += ["| " + " | ".join(cell(r.get(c)) for c in columns) + " |" for r in rows]
    return "\n".join(out)


# --------------------------------------------------------------------------- scenes


def make_scene(kind: str, n: int, seed: int = 0) -> dict:
    if kind == "random-swap":
        return generate.random_swap(n, obstacles=round(OBSTACLES_PER_ROBOT * n), seed=seed)
    return generate.warehouse(n, seed=seed)


class Timed:
    """A planner wrapper that times each ``plan`` call and counts the active robots."""

    def __init__(self, planner, on_plan=None):
        self.inner, self.on_plan = planner, on_plan
        self.name = planner.name

    def reset(self, scenario):
        self.inner.reset(scenario)

    def plan(self, state, rng):
        t = time.perf_counter()
        out = self.inner.plan(state, rng)
        if self.on_plan is not None:
            self.on_plan(state, time.perf_counter() - t)
        return out

    def __getattr__(self, name):  # stats, game_log, ...
        return getattr(self.inner, name)


def _rss_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def child(spec: dict) -> None:
    """One cell, in its own process: a JSON line per decision cycle, then a summary line."""
    t0 = time.perf_counter()
    d = make_scene(spec["scene"], spec["n"], spec.get("seed", 0))
    t1 = time.perf_counter()
    s = from_dict(d)
    t2 = time.perf_counter()
    if spec.get("cycles"):
        s = s.with_(time_limit=spec["cycles"] * s.dt)  # exactly that many decision cycles
    emit = lambda obj: print(json.dumps(obj), flush=True)  # noqa: E731
    emit({"generate_s": t1 - t0, "load_s": t2 - t1, "rss_mb": _rss_mb(),
          "obstacles": len(s.world.obstacles)})
    last = {"t": None, "plan": 0.0, "active": 0}

    def on_plan(state, plan_s):
        last["plan"], last["active"] = plan_s, int(state.active.sum())
        if last["t"] is None:
            last["t"] = time.perf_counter() - plan_s

    def progress(k, _total):
        now = time.perf_counter()
        emit({"k": k, "step_s": now - last["t"], "plan_s": last["plan"],
              "active": last["active"], "rss_mb": _rss_mb()})
        last["t"] = now

    sim = Simulation(s, Timed(make_planner(spec["planner"]), on_plan))
    res = sim.run(0, progress)
    sm = res.summary()
    emit({"done": True, "steps": res.steps, "wall_s": sim.timing.wall_s, "rss_mb": _rss_mb(),
          "arrived": sm["arrived"], "stuck": len(sm["stuck"]),
          "timed_out": len(sm["timed_out"]), "collisions": sm["collisions"],
          "obstacle_collisions": sm["obstacle_collisions"],
          "largest_game": res.extras.get("largest_game"),
          "inexact_games": res.extras.get("inexact_games"),
          "games": res.extras.get("games")})


def run_cell(spec: dict, budget: float) -> dict:
    """Run ``child(spec)`` in a subprocess, stopped after ``budget`` s; what it reported."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", json.dumps(spec)]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    stopped = False
    try:
        out, err = p.communicate(timeout=budget)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        stopped = True
    lines = [json.loads(x) for x in out.splitlines() if x.startswith("{")]
    if not lines:
        raise RuntimeError(f"benchmark cell {spec} failed: {err.strip()[-500:]}")
    head, steps = lines[0], [x for x in lines if "k" in x]
    done = next((x for x in lines if x.get("done")), None)
    if done is None and not stopped:
        raise RuntimeError(f"benchmark cell {spec} failed: {err.strip()[-500:]}")
    per = [x["step_s"] / max(1, x["active"]) for x in steps]
    plan = [x["plan_s"] / max(1, x["active"]) for x in steps]
    rss = max([head["rss_mb"]] + [x["rss_mb"] for x in steps] + ([done["rss_mb"]] if done
                                                                  else []))
    return {**spec, "head": head, "done": done, "stopped": stopped, "cycles_done": len(steps),
            "us": 1e6 * float(np.median(per)) if per else None,
            "plan_us": 1e6 * float(np.median(plan)) if plan else None,
            "step_s": float(np.median([x["step_s"] for x in steps])) if steps else None,
            "rss_mb": rss}


# --------------------------------------------------------------------------- sections


def bench_fahp(calls: int, repeats: int) -> list[dict]:
    """``FahpPlanner.plan`` for one robot alone: open space, and the Sim I obstacles."""
    from fahpnav.io.scenarios import load_scenario

    rows = []
    for label, s in (("open space (circle, 1 robot)", from_dict(generate.circle(1))),
                     ("Sim I obstacles (sim1-dist)", load_scenario("sim1-dist")),
                     ("warehouse shelves (1 robot)", from_dict(generate.warehouse(1)))):
        for name in ("fahp", "fahp-cgt"):
            p = make_planner(name)
            p.reset(s)
            state = State(0.0, 0, s.starts(), np.array([r.heading for r in s.robots]),
                          np.ones(s.n, dtype=bool), s.starts(), 0.03)
            rng = np.random.default_rng(0)
            times = []
            for _ in range(repeats):
                t = time.perf_counter()
                for _ in range(calls):
                    p.plan(state, rng)
                times.append((time.perf_counter() - t) / calls)
            rows.append({"scene": label, "planner": name, "obstacles": len(s.world.obstacles),
                         "us/robot-step": 1e6 * float(np.median(times)),
                         "min us": 1e6 * min(times)})
            say(f"fahp: {label}, {name}: {rows[-1]['us/robot-step']:.0f} us")
    return rows


def bench_scale(sizes, cycles: int, budget: float) -> list[dict]:
    rows = []
    for kind in SCENES:
        for n in sizes:
            cells = {}
            for planner in PLANNERS:
                say(f"scale: {kind} N={n} {planner} ({cycles} cycles, budget {budget:g} s) ...")
                t = time.perf_counter()
                c = run_cell({"scene": kind, "n": n, "planner": planner, "cycles": cycles},
                             budget)
                cells[planner] = c
                say(f"  {c['cycles_done']} cycles in {time.perf_counter() - t:.1f} s, "
                    f"{_fmt(c['us'])} us/robot-step"
                    + (" (stopped at the budget)" if c["stopped"] else ""))
            ours, orca = cells["fahp-cgt"], cells["orca"]
            for planner, c in cells.items():
                note = []
                if c["stopped"]:
                    note.append(f"stopped after {budget:g} s: {c['cycles_done']} of {cycles} "
                                f"cycles" + ("" if c["cycles_done"] else
                                             f", so > {1e6 * budget / n:,.0f} us/robot-step"))
                done = c["done"] or {}
                if done.get("collisions") or done.get("obstacle_collisions"):
                    note.append(f"{done['collisions']} colliding pairs, "
                                f"{done['obstacle_collisions']} obstacle hits")
                if done.get("inexact_games"):
                    note.append(f"{done['inexact_games']} inexact games")
                rows.append({
                    "scene": kind, "N": n, "obstacles": c["head"]["obstacles"],
                    "planner": planner, "cycles": c["cycles_done"], "us/robot-step": c["us"],
                    "planner us/robot-step": c["plan_us"],
                    "ours/ORCA": (ours["us"] / orca["us"]) if planner == "fahp-cgt"
                    and ours["us"] and orca["us"] else None,
                    "peak RSS MB": c["rss_mb"],
                    "largest game": done.get("largest_game"),
                    "note": "; ".join(note) or None,
                    "generate_s": c["head"]["generate_s"], "load_s": c["head"]["load_s"]})
    return rows


def _fmt(x) -> str:
    return "-" if x is None else f"{x:,.1f}"


def bench_full(n: int, budget: float, cycles_hint: float | None) -> dict:
    """A whole warehouse run of fahp-cgt; if the cycles it may need exceed the budget at the
    measured cycle time, it is cut to what fits (reported as partial)."""
    s = from_dict(make_scene("warehouse", n))
    limit = int(math.ceil(s.time_limit / s.dt))
    cycles = None
    if cycles_hint:
        cycles = max(2, min(limit, int(0.9 * budget / cycles_hint)))
    say(f"full: warehouse N={n}, fahp-cgt, up to {cycles or limit} of {limit} cycles ...")
    t = time.perf_counter()
    spec = {"scene": "warehouse", "n": n, "planner": "fahp-cgt"}
    if cycles and cycles < limit:
        spec["cycles"] = cycles
    c = run_cell(spec, budget)
    c["wall"] = time.perf_counter() - t
    c["limit"] = limit
    say(f"  {c['cycles_done']} cycles in {c['wall']:.0f} s")
    return c


def bench_reproduce(budget: float) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        say("reproduce: fahpnav reproduce --seeds 1 ...")
        t = time.perf_counter()
        try:
            p = subprocess.run([sys.executable, "-m", "fahpnav.cli", "reproduce", "--seeds",
                                "1", "--out", tmp], capture_output=True, text=True,
                               timeout=budget)
            ok = p.returncode == 0
        except subprocess.TimeoutExpired:
            ok = False
        wall = time.perf_counter() - t
    say(f"  {wall:.1f} s" + ("" if ok else " (failed or stopped)"))
    return {"wall_s": wall, "ok": ok}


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


def game_median(text: str, instance: str, rule: str = "utilitarian") -> float | None:
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) > 3 and cells[0] == instance and cells[2] == rule:
            return float(cells[3])
    return None


def profile_step(kind: str, n: int, cycles: int, top: int = 10) -> str:
    """cProfile of fahp-cgt on a generated scene for a few cycles: top functions by
    cumulative time (in this process)."""
    say(f"profile: {kind} N={n}, fahp-cgt, {cycles} cycles ...")
    s = from_dict(make_scene(kind, n))
    s = s.with_(time_limit=cycles * s.dt)
    prof = cProfile.Profile()
    prof.enable()
    simulate(s, make_planner("fahp-cgt"), seed=0)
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
    out = ["# Benchmarks", "",
           f"Generated by `python benchmarks/run.py` (`make bench`) on "
           f"{datetime.date.today().isoformat()}. Machine: {m['platform']}; {m['cpu']}, "
           f"{m['cores']} cores; Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, "
           f"pyrvo {m['pyrvo']}. A shared machine: every figure is a median, and timings "
           f"move by tens of percent from run to run. No test asserts a timing.", ""]
    if "summary" in sections:
        out += ["## Targets (issue #6)", "", sections["summary"], ""]
    if "fahp" in sections:
        out += ["## FAHP decision cost, one robot alone", "",
                f"`planner.plan` for a single robot with no neighbours (LiDAR scan, candidate "
                f"scoring, choice; no game can form), {opts['calls']} calls per repeat, median "
                f"of {opts['repeats']} repeats; noise sigma 0.03 as in the bundled scenes.", "",
                sections["fahp"], ""]
    if "scale" in sections:
        out += ["## Whole-step cost and memory by fleet size", "",
                f"Generated scenes (`fahpnav generate`, seed 0): *random-swap* with M = N/5 "
                f"obstacles, *warehouse* (N shelves); fahp-cgt and ORCA (pyrvo) on the same "
                f"scene in the same run, each cell in a subprocess of its own, "
                f"{opts['cycles']} decision cycles from the start, noise 0.03. "
                f"*us/robot-step*: median over cycles of the cycle's wall time (planner plus the "
                f"simulator's continuous collision checks) divided by the robots still "
                f"driving; *planner*: the `plan` call alone; *ours/ORCA*: the ratio of the "
                f"whole-step costs; *peak RSS*: the cell's process (Python, scene and run). "
                f"A cell is stopped after {opts['budget']:g} s and reported from the cycles it "
                f"finished.", "", sections["scale"], ""]
        if sections.get("gen"):
            out += ["Generating and loading the scenes (s, one process):", "",
                    sections["gen"], ""]
    if "full" in sections:
        out += ["## A whole warehouse run", "", sections["full"], ""]
    if "reproduce" in sections:
        out += ["## Reproduction", "", sections["reproduce"], ""]
    if "profile" in sections:
        out += ["## Where our step's time goes", "", sections["profile"], ""]
    if "game" in sections:
        out += [sections["game"].rstrip("\n"), ""]
    return "\n".join(out).rstrip("\n") + "\n"


def full_text(c: dict) -> str:
    done = c["done"] or {}
    n, cyc = c["n"], c["cycles_done"]
    head = (f"fahp-cgt on the generated {n}-robot warehouse (`fahpnav generate warehouse "
            f"--robots {n} --seed 0`), noise 0.03, seed 0.")
    if not done:
        return head + (f" **Partial**: stopped at the {c.get('budget', 0):g} s budget after "
                       f"{cyc} decision cycles of the {c['limit']} the time limit allows.")
    partial = done["steps"] < c["limit"] and (done["arrived"] + done["stuck"] < n)
    rows = [{"robots": n, "cycles": done["steps"], "arrived": done["arrived"],
             "stuck": done["stuck"], "still driving": done["timed_out"],
             "colliding pairs": done["collisions"],
             "obstacle hits": done["obstacle_collisions"], "wall s": c["wall"],
             "largest game": done.get("largest_game"),
             "inexact games": done.get("inexact_games")}]
    note = (f" **Partial**: at the measured cycle time the whole run (up to {c['limit']} "
            f"cycles) does not fit the budget, so it stopped after {done['steps']} cycles; "
            f"'still driving' robots had not arrived by then." if partial else "")
    return head + note + "\n\n" + markdown_table(list(rows[0]), rows)


def summary_text(scale_rows, game_text, repro, full) -> str:
    rows = []
    ours = {r["N"]: r for r in scale_rows if r["scene"] == "random-swap"
            and r["planner"] == "fahp-cgt"}
    orca = {r["N"]: r for r in scale_rows if r["scene"] == "random-swap"
            and r["planner"] == "orca"}
    if 1000 in ours and ours[1000]["us/robot-step"]:
        v, o = ours[1000], orca.get(1000, {})
        rows.append({"target": f"step cost at N = 1,000, random-swap <= {TARGET_STEP_US:g} us "
                               f"per robot-step",
                     "measured": f"{cell(v['us/robot-step'])} us whole step (ORCA "
                                 f"{cell(o.get('us/robot-step'))}); planner alone "
                                 f"{cell(v['planner us/robot-step'])} us (ORCA "
                                 f"{cell(o.get('planner us/robot-step'))})",
                     "met": "yes" if v["us/robot-step"] <= TARGET_STEP_US else
                     f"no ({v['us/robot-step'] / TARGET_STEP_US:,.0f}x over)"})
    ns = sorted(n for n in ours if ours[n]["us/robot-step"])
    if len(ns) > 1:
        a, b = ns[-2], ns[-1]
        g = ours[b]["us/robot-step"] / ours[a]["us/robot-step"]
        rows.append({"target": f"per robot-step cost no worse than flat (total linear in N) "
                               f"up to {b:,} (issue: 5,000), random-swap",
                     "measured": f"x{g:.1f} from N = {a:,} to {b:,}",
                     "met": "yes" if g <= 1.5 else "no"})
    am = game_median(game_text or "", "all-meet 12")
    if am is not None:
        rows.append({"target": f"12-robot all-meet game median <= {TARGET_GAME_MS:g} ms",
                     "measured": f"{am:.2f} ms", "met": "yes" if am <= TARGET_GAME_MS else "no"})
    if repro:
        w = repro["wall_s"]
        rows.append({"target": f"`fahpnav reproduce --seeds 1` <= {TARGET_REPRODUCE_S:g} s",
                     "measured": f"{w:.1f} s" + ("" if repro["ok"] else " (failed)"),
                     "met": "yes" if repro["ok"] and w <= TARGET_REPRODUCE_S else "no"})
    if full:
        d = full["done"] or {}
        complete = bool(d) and d["arrived"] + d["stuck"] == full["n"]
        rows.append({"target": f"{full['n']:,}-robot warehouse: 0 collisions, every robot "
                               f"arrived or stuck (goal: none stuck)",
                     "measured": (f"{d['collisions']} collisions, {d['arrived']} arrived, "
                                  f"{d['stuck']} stuck, {d['timed_out']} still driving"
                                  if d else "no result within the budget"),
                     "met": "yes" if complete and not d["collisions"] else
                     ("no (partial run)" if not complete else "no")})
    return markdown_table(("target", "measured", "met"), rows)


# --------------------------------------------------------------------------- main


def parse_sizes(text: str) -> tuple[int, ...]:
    try:
        sizes = tuple(int(x.replace("_", "")) for x in text.split(",") if x.strip())
    except ValueError:
        raise SystemExit(f"run.py: error: --sizes: expected integers like 10,100, got "
                         f"{text!r}") from None
    if not sizes or min(sizes) < 1:
        raise SystemExit(f"run.py: error: --sizes: need integers >= 1, got {text!r}")
    return sizes


SECTIONS = ("fahp", "scale", "full", "reproduce", "profile", "game")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="smoke run: N = 10, 100, few cycles and instances, docs untouched")
    ap.add_argument("--sizes", help="fleet sizes, e.g. 10,100,1000,5000 (the default)")
    ap.add_argument("--cycles", type=int, help="decision cycles per scale cell (default 20)")
    ap.add_argument("--budget", type=float, default=300.0,
                    help="seconds per scale cell before it is stopped (default 300)")
    ap.add_argument("--full-robots", type=int, help="robots of the whole warehouse run "
                    "(default 1000; 30 with --quick)")
    ap.add_argument("--full-budget", type=float, default=600.0,
                    help="seconds for the whole warehouse run (default 600)")
    ap.add_argument("--skip", default="", help=f"comma-separated sections to leave out: "
                    f"{', '.join(SECTIONS)}")
    ap.add_argument("--out", help=f"Markdown file to write (default {DOC.relative_to(HERE.parent)}"
                    f"; with --quick nothing is written unless --out is given)")
    ap.add_argument("--no-write", action="store_true", help="print only")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        child(json.loads(args.child))
        return 0
    skip = {x.strip() for x in args.skip.split(",") if x.strip()}
    if skip - set(SECTIONS):
        raise SystemExit(f"run.py: error: --skip: unknown section(s) "
                         f"{', '.join(sorted(skip - set(SECTIONS)))}; choose from "
                         f"{', '.join(SECTIONS)}")
    sizes = parse_sizes(args.sizes) if args.sizes else (QUICK_SIZES if args.quick else SIZES)
    cycles = args.cycles or (5 if args.quick else 20)
    opts = {"calls": 20 if args.quick else 200, "repeats": 3 if args.quick else 7,
            "cycles": cycles, "budget": args.budget}
    m = machine()
    say("machine: " + ", ".join(f"{k} {v}" for k, v in m.items()))
    sec: dict[str, str] = {}
    scale_rows, game_text, repro, full = [], None, None, None
    if "fahp" not in skip:
        sec["fahp"] = markdown_table(("scene", "planner", "obstacles", "us/robot-step",
                                      "min us"), bench_fahp(opts["calls"], opts["repeats"]))
    if "scale" not in skip:
        scale_rows = bench_scale(sizes, cycles, args.budget)
        sec["scale"] = markdown_table(SCALE_COLUMNS, scale_rows)
        gen = [{"scene": r["scene"], "N": r["N"], "generate s": r["generate_s"],
                "load s": r["load_s"]} for r in scale_rows if r["planner"] == "orca"]
        sec["gen"] = markdown_table(("scene", "N", "generate s", "load s"), gen)
    if "full" not in skip:
        n = args.full_robots or (30 if args.quick else 1000)
        hint = next((r for r in scale_rows if r["scene"] == "warehouse" and r["N"] == n
                     and r["planner"] == "fahp-cgt"), None)
        step = hint and hint["us/robot-step"] and hint["us/robot-step"] * 1e-6 * n
        full = bench_full(n, args.full_budget, step)
        full["budget"] = args.full_budget
        sec["full"] = full_text(full)
    if "reproduce" not in skip:
        repro = bench_reproduce(600.0)
        sec["reproduce"] = (f"`fahpnav reproduce --seeds 1` (every paper scenario with each "
                            f"rule, FAHP alone and ORCA; the exact run and one noise seed "
                            f"each), one run, wall time: **{repro['wall_s']:.1f} s**"
                            + ("" if repro["ok"] else " (failed or stopped)") + ".")
    if "profile" not in skip:
        n = 100 if args.quick else 1000
        pc = 2 if args.quick else 3
        sec["profile"] = (f"cProfile of fahp-cgt on the generated {n}-robot random-swap scene, "
                          f"{pc} decision cycles; our functions (and scipy's) by cumulative "
                          f"time:\n\n" + profile_step("random-swap", n, pc))
    if "game" not in skip:
        game_text = bench_games(5 if args.quick else 50, alternatives=not args.quick)
        sec["game"] = game_text
    sec["summary"] = summary_text(scale_rows, game_text, repro, full)
    text = render(m, sec, opts)
    print(text)
    out = args.out or (None if args.quick else DOC)
    if out and not args.no_write:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        with atomic_write(out) as fh:
            fh.write(text)
        say(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
