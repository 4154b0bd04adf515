"""Where a crowd's game search goes, by game size: one whole fahp-cgt run of a generated
scene (seed 0), every exact search timed (``fahpnav.core.game.solve``'s ``_search``,
wrapped here for the timing only), and the run's cost per robot-step of the robots still
driving. What "5,000 robots" in docs/benchmarks.md reads the superlinear cost from.

    python benchmarks/game_sizes.py [--scene random-swap] [--robots 1000] [--set KEY=VALUE]

``--set``: a planner parameter for this run (``fahpnav run --set``'s), e.g.
``dfs_node_limit=100000``.
"""

from __future__ import annotations

import argparse
import collections
import importlib
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from common import driving_robot_steps, make_scene, markdown_table  # noqa: E402

from fahpnav.planners import planner_for  # noqa: E402
from fahpnav.planners.config import ConfigError  # noqa: E402
from fahpnav.sim import simulate  # noqa: E402
from fahpnav.sim.scenario import from_dict  # noqa: E402

# the module, not the function fahpnav.core.game exports under the same name
solve_module = importlib.import_module("fahpnav.core.game.solve")

#: Game sizes are reported in bands of these lower edges.
BANDS = (2, 4, 8, 12, 16, 20, 24, 28, 32, 40, 48)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="random-swap", choices=("random-swap", "warehouse"))
    ap.add_argument("--robots", type=int, default=1000)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a planner parameter (an int or float value)")
    args = ap.parse_args(argv)
    params = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep:
            ap.error(f"--set {item!r}: expected KEY=VALUE")
        params[key] = float(value) if "." in value or "e" in value else int(value)
    rec: dict[int, list] = collections.defaultdict(lambda: [0, 0.0, 0])
    search = solve_module._search

    def timed(game, *a, **k):
        t = time.perf_counter()
        out = search(game, *a, **k)
        band = max(b for b in BANDS if b <= game.n)
        r = rec[band]
        r[0], r[1], r[2] = r[0] + 1, r[1] + time.perf_counter() - t, r[2] + out[1]
        return out

    solve_module._search = timed
    s = from_dict(make_scene(args.scene, args.robots))
    try:
        planner = planner_for(s, **params)
    except ConfigError as exc:
        ap.error(f"--set: {exc}")
    t = time.perf_counter()
    res = simulate(s, planner, seed=0)
    wall = time.perf_counter() - t
    robot_steps = driving_robot_steps(res)
    searched = sum(r[1] for r in rec.values())
    print(f"{args.scene}, {args.robots} robots: {wall:.0f} s, {res.steps} cycles, "
          f"{int(res.arrived.sum())} arrived, {len(res.collisions)} colliding pairs; "
          f"{1e6 * wall / robot_steps:.1f} us per robot-step of the robots driving, of which "
          f"the game search {1e6 * searched / robot_steps:.1f} us; "
          f"{res.extras.get('inexact_games')} inexact games "
          f"({res.extras.get('inexact_solves')} solves not exact: budget stops or the anytime "
          "method, in games that then grew too); mean increase over the straight "
          f"line of those arrived {np.nanmean(res.increase_pct[res.arrived]):.2f}%"
          + (f"; {params}" if params else ""))
    rows = []
    for lo in sorted(rec):
        calls, sec, nodes = rec[lo]
        hi = next((b - 1 for b in BANDS if b > lo), None)
        rows.append({"robots in the game": f"{lo}-{hi}" if hi else f"{lo}+", "games": calls,
                     "search s": sec, "ms per game": 1e3 * sec / calls,
                     "nodes per game": nodes / calls,
                     "share of the search": f"{sec / searched:.0%}"})
    print(markdown_table(tuple(rows[0]), rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
