"""Simulation III on our warehouse layout (docs/warehouse.md): prints the doc's two tables
(the exact run, and 10 noise seeds) and rewrites docs/img/warehouse.png.

Run from the repository root: ``.venv/bin/python benchmarks/warehouse.py``.

"Alone" is Table 8's reference: each robot driving alone with the same planner (the
scenario's, fahp-cgt), the same parameters and the same noise seed
(``fahpnav.experiments.run.alone_paths``, via ``run_scenario(..., alone=True)``).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

import fahpnav
from fahpnav.experiments.run import result_dict, run_scenario

ROOT = Path(__file__).resolve().parents[1]

#: The paper's Table 8: robot -> (path alone, path with the others), m.
PAPER = {1: (58.03, 58.95), 2: (78.00, 78.54), 3: (28.79, 28.94), 4: (28.66, 29.18),
         5: (80.04, 82.16), 6: (32.62, 34.28), 7: (31.05, 31.35), 8: (29.53, 29.63),
         9: (42.06, 42.71)}
FIRST = {1: 1, 2: 3, 3: 6}  # paper number of each scenario's first robot
SEEDS = range(10)
FIGURE = ROOT / "docs" / "img" / "warehouse.png"

EXACT_HEAD = ("| scen. | robot | straight line | ours alone (FAHP-CGT) | paper alone | "
              "ours cooperative | paper cooperative | ours increase % | paper increase % |\n"
              "|---|---|---|---|---|---|---|---|---|")
NOISY_HEAD = ("| scen. | robot | ours alone | ours cooperative | ours increase % | "
              "increase range % |\n|---|---|---|---|---|---|")


def paper_increase(robot: int) -> float:
    alone, coop = PAPER[robot]
    return 100 * (coop - alone) / alone


def check(d: dict, what: str) -> None:
    s = d["summary"]
    if not s["success"] or s["stuck"]:
        raise SystemExit(f"{what}: not every robot arrived collision-free: {s}")
    if any(r["alone_path_length"] is None for r in d["robots"]):
        raise SystemExit(f"{what}: a robot did not arrive alone")


def exact_rows(k: int, d: dict) -> list[str]:
    rows = []
    for j, r in enumerate(d["robots"]):
        p = FIRST[k] + j
        rows.append(f"| {k} | R{p} | {r['straight_line']:.2f} | {r['alone_path_length']:.2f} | "
                    f"{PAPER[p][0]:.2f} | {r['path_length']:.2f} | {PAPER[p][1]:.2f} | "
                    f"{r['increase_over_alone_pct']:+.2f} | {paper_increase(p):+.2f} |")
    ours = np.mean([r["increase_over_alone_pct"] for r in d["robots"]])
    paper = np.mean([paper_increase(FIRST[k] + j) for j in range(len(d["robots"]))])
    rows.append(f"| {k} | mean | | | | | | {ours:+.2f} | {paper:+.2f} |")
    return rows


def noisy_rows(k: int, runs: list[dict]) -> list[str]:
    rows = []
    for j in range(len(runs[0]["robots"])):
        a = [x["robots"][j]["alone_path_length"] for x in runs]
        c = [x["robots"][j]["path_length"] for x in runs]
        inc = [x["robots"][j]["increase_over_alone_pct"] for x in runs]
        rows.append(f"| {k} | R{FIRST[k] + j} | {np.mean(a):.2f} ± {np.std(a):.2f} | "
                    f"{np.mean(c):.2f} ± {np.std(c):.2f} | {np.mean(inc):+.2f} ± "
                    f"{np.std(inc):.2f} | {min(inc):+.2f} .. {max(inc):+.2f} |")
    scen = [np.mean([r["increase_over_alone_pct"] for r in x["robots"]]) for x in runs]
    rows.append(f"| {k} | mean | | | {np.mean(scen):+.2f} ± {np.std(scen):.2f} | "
                f"{min(scen):+.2f} .. {max(scen):+.2f} |")
    return rows


def figure(results: list, exact: list[dict]) -> None:
    """The three exact runs (solid) and each robot alone with the same planner (dashed)."""
    from fahpnav.viz.style import robot_colors
    from fahpnav.viz.trajectories import plot_results, save_figure

    fig = plot_results(results, ncols=1, size=8, titles=[
        f"sim3-{k}: FAHP-CGT with all robots (solid), each robot alone with FAHP-CGT (dashed)"
        for k in (1, 2, 3)])
    for k, ax, res, d in zip((1, 2, 3), fig.axes, results, exact, strict=True):
        s = res.scenario
        colors = robot_colors(s.n)
        for i, r in enumerate(s.robots):
            solo = fahpnav.run(s.with_(robots=(r,), noise=0.0), seed=0)
            length = d["robots"][i]["alone_path_length"]
            if not solo.success or not np.isclose(solo.path_length[0], length):
                raise SystemExit(f"sim3-{k} R{FIRST[k] + i} alone: success {solo.success}, "
                                 f"path {solo.path_length[0]:.3f} (table: {length:.3f})")
            ax.plot(*solo.trajectories[:, 0].T, "--", color=colors[i], lw=0.9)
            ax.annotate(f"R{FIRST[k] + i}", r.start, xytext=(-5, 6), ha="right",
                        textcoords="offset points", color=colors[i], fontsize=9,
                        fontweight="bold")
    save_figure(fig, FIGURE)


def main() -> None:
    t0 = time.perf_counter()
    results, exact, rows, noisy = [], [], [EXACT_HEAD], [NOISY_HEAD]
    for k in (1, 2, 3):
        s = fahpnav.load_scenario(f"sim3-{k}")
        res = run_scenario(s, seed=0, noise=0.0, alone=True)
        d = result_dict(res)
        check(d, f"sim3-{k} exact run")
        results.append(res)
        exact.append(d)
        rows += exact_rows(k, d)
        runs = [result_dict(run_scenario(s, seed=sd, alone=True)) for sd in SEEDS]
        for sd, x in zip(SEEDS, runs, strict=True):
            check(x, f"sim3-{k} seed {sd}")
        noisy += noisy_rows(k, runs)
        print(f"sim3-{k} done ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    print("**Exact run** (seed 0, no noise):\n")
    print("\n".join(rows))
    print(f"\n**With the scenarios' noise** (sigma = 0.03; seeds {SEEDS.start}.."
          f"{SEEDS.stop - 1}):\n")
    print("\n".join(noisy))
    figure(results, exact)
    print(f"\nwrote {FIGURE.relative_to(ROOT)} ({time.perf_counter() - t0:.0f} s in all)",
          file=sys.stderr)


if __name__ == "__main__":
    main()
