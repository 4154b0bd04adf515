"""What the benchmark scripts share: the machine, Markdown tables, the generated scenes, and
one whole run in a subprocess of its own (``run_cell``: a clean peak RSS, no interference
between runs, a time budget), which reports one JSON line per decision cycle.

``python benchmarks/common.py SPEC`` runs one cell (``child``); the scripts call it.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
try:
    import fahpnav  # noqa: F401
except ImportError:  # running from a clone without an install
    sys.path.insert(0, str(HERE.parent / "src"))

from fahpnav.planners import planner_for  # noqa: E402
from fahpnav.sim import Simulation, generate, passages  # noqa: E402
from fahpnav.sim.scenario import from_dict  # noqa: E402

OBSTACLES_PER_ROBOT = 0.2  # random-swap scenes: M = N / 5 obstacles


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



# --------------------------------------------------------------------------- scenes and runs


def make_scene(kind: str, n: int, seed: int = 0) -> dict:
    """A generated scene by kind (``fahpnav generate``'s): random-swap (M = N/5 obstacles,
    the seed places them), warehouse (the seed draws the trips), circle, doorway, corridor,
    pocket (one robot; ``n`` unused)."""
    if kind == "random-swap":
        return generate.random_swap(n, obstacles=round(OBSTACLES_PER_ROBOT * n), seed=seed)
    if kind == "warehouse":
        return generate.warehouse(n, seed=seed)
    if kind == "circle":
        return generate.circle(n)
    if kind == "pocket":
        return passages.pocket()
    if kind in ("doorway", "corridor"):
        return getattr(passages, kind)(n)
    raise ValueError(f"unknown scene kind {kind!r}")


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
    if spec.get("kinematics"):
        s = s.with_kinematics(spec["kinematics"])
    if spec.get("cycles"):
        s = s.with_(time_limit=spec["cycles"] * s.dt)  # exactly that many decision cycles
    emit = lambda obj: print(json.dumps(obj), flush=True)  # noqa: E731
    emit({"generate_s": t1 - t0, "load_s": t2 - t1, "rss_mb": _rss_mb(),
          "obstacles": len(s.world.obstacles), "limit": int(math.ceil(s.time_limit / s.dt))})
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

    sim = Simulation(s, Timed(planner_for(s, spec["planner"], **spec.get("params", {})),
                              on_plan))
    res = sim.run(spec.get("seed", 0), progress)
    sm = res.summary()
    emit({"done": True, "steps": res.steps, "wall_s": sim.timing.wall_s, "rss_mb": _rss_mb(),
          "arrived": sm["arrived"], "stuck": len(sm["stuck"]),
          "timed_out": len(sm["timed_out"]), "collisions": sm["collisions"],
          "obstacle_collisions": sm["obstacle_collisions"],
          "increase": sm["mean_increase_pct"], "makespan": sm["makespan"],
          "last_arrival": (float(np.nanmax(res.arrival_time)) if res.arrived.any() else None),
          "largest_game": res.extras.get("largest_game"),
          "inexact_games": res.extras.get("inexact_games"),
          "inexact_solves": res.extras.get("inexact_solves"),
          "anytime_games": res.extras.get("anytime_games"),
          "games": res.extras.get("games"),
          "makespan_ratio": sm.get("makespan_ratio")})


def run_cell(spec: dict, budget: float) -> dict:
    """Run ``child(spec)`` in a subprocess, stopped after ``budget`` s; what it reported.
    Costs: the whole run's step time (planner and simulator) and planner time, each over the
    robot-steps of the robots still driving (``active``), in microseconds."""
    cmd = [sys.executable, str(Path(__file__).resolve()), json.dumps(spec)]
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
    robot_steps = sum(max(1, x["active"]) for x in steps)
    rss = max([head["rss_mb"]] + [x["rss_mb"] for x in steps] + ([done["rss_mb"]] if done
                                                                  else []))
    return {**spec, "head": head, "done": done, "stopped": stopped, "cycles_done": len(steps),
            "us": 1e6 * sum(x["step_s"] for x in steps) / robot_steps if steps else None,
            "plan_us": 1e6 * sum(x["plan_s"] for x in steps) / robot_steps if steps else None,
            "wall": sum(x["step_s"] for x in steps), "rss_mb": rss}


def driving_robot_steps(res) -> float:
    """A whole run's robot-steps of the robots still driving: each robot's cycles to its
    arrival, or all the run's cycles if it never arrived (at least one each)."""
    dt = res.scenario.dt
    driving = np.where(res.arrived, np.ceil(np.nan_to_num(res.arrival_time) / dt), res.steps)
    return float(np.maximum(driving, 1).sum())


def median(xs):
    xs = [x for x in xs if x is not None]
    return float(np.median(xs)) if xs else None


def mean(xs):
    xs = [x for x in xs if x is not None]
    return float(np.mean(xs)) if xs else None


def fmt(x) -> str:
    return "-" if x is None else f"{x:,.1f}"


if __name__ == "__main__":
    child(json.loads(sys.argv[1]))
