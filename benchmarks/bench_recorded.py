"""The game solver on the games of whole runs: the compiled search against the Python ones.

A whole fahp-cgt run on a generated scene, every game it hands to ``solve`` recorded (the
inputs only: the run is the planner's own), then each recorded game solved again in this
process twice, with the default limits (the compiled search, ``fahpnav.core.game.dfs``)
and with ``dfs_node_limit=0`` (reduction and the Python searches, as before it), in
alternating order. Reports how many games each solved exactly, whether their choices
agree wherever both are exact, and the time of each (total and worst game).

Run ``python benchmarks/bench_recorded.py [--sizes 200,1000]``; ``run.py`` runs it as its
"The compiled game search" section. No test asserts a timing.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from dataclasses import replace
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from common import make_scene, markdown_table, say  # noqa: E402

import fahpnav.core.game as fg  # noqa: E402
from fahpnav.planners import planner_for  # noqa: E402
from fahpnav.sim import simulate  # noqa: E402
from fahpnav.sim.scenario import from_dict  # noqa: E402

COLUMNS = ("scene", "N", "games", "robots, largest", "exact: compiled", "exact: Python",
           "same choice where both exact", "compiled s", "Python s", "Python / compiled",
           "worst game ms: compiled", "worst game ms: Python")


@contextlib.contextmanager
def recording(into: list):
    """Record the (game, rule, limits) of every ``fahpnav.core.game.solve`` call (the
    planner calls it through the package, so replacing the package's name sees them all);
    the solver itself is untouched."""
    solve = fg.solve

    def record(game, rule="utilitarian", limits=fg.LIMITS):
        into.append((game, rule, limits))
        return solve(game, rule, limits)

    fg.solve = record
    try:
        yield into
    finally:
        fg.solve = solve


def _timed(game, rule, limits):
    t0 = time.perf_counter()
    sol = fg.solve(game, rule, limits)
    return time.perf_counter() - t0, sol


def bench_recorded(kind: str, n: int, seed: int = 0) -> dict:
    say(f"compiled game search: {kind} N={n}, recording a whole run ...")
    s = from_dict(make_scene(kind, n, seed))
    games: list = []
    with recording(games):
        simulate(s, planner_for(s), seed=seed)
    if not games:
        raise SystemExit(f"bench_recorded: the {kind} run of {n} robots played no game")
    fg.solve(*games[0])  # load the compiled code before timing
    say(f"  {len(games)} games; solving each with both methods ...")
    t_fast = t_slow = 0.0
    worst_fast = worst_slow = 0.0
    exact_fast = exact_slow = same = both = 0
    for k, (g, rule, limits) in enumerate(games):
        slow_limits = replace(limits, dfs_node_limit=0)
        runs = [(limits, True), (slow_limits, False)]
        for lim, fast in runs if k % 2 == 0 else runs[::-1]:
            dt, sol = _timed(g, rule, lim)
            if fast:
                t_fast, worst_fast, a = t_fast + dt, max(worst_fast, dt), sol
            else:
                t_slow, worst_slow, b = t_slow + dt, max(worst_slow, dt), sol
        exact_fast += a.exact
        exact_slow += b.exact
        if a.exact and b.exact:
            both += 1
            same += a.choice == b.choice
    return {"scene": kind, "N": n, "games": len(games),
            "robots, largest": max(g.n for g, _, _ in games),
            "exact: compiled": exact_fast, "exact: Python": exact_slow,
            "same choice where both exact": f"{same:,} of {both:,}",
            "compiled s": round(t_fast, 2), "Python s": round(t_slow, 2),
            "Python / compiled": round(t_slow / t_fast, 2) if t_fast else None,
            "worst game ms: compiled": round(1e3 * worst_fast, 1),
            "worst game ms: Python": round(1e3 * worst_slow, 1)}


def section(sizes=(200, 1000), kinds=("random-swap", "warehouse")) -> str:
    rows = [bench_recorded(kind, n) for kind in kinds for n in sizes]
    return markdown_table(COLUMNS, rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="200,1000", help="fleet sizes (default 200,1000)")
    ap.add_argument("--kinds", default="random-swap,warehouse", help="generated scenes")
    args = ap.parse_args(argv)
    sizes = tuple(int(x) for x in args.sizes.split(","))
    print(section(sizes, tuple(args.kinds.split(","))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
