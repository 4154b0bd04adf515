"""The compiled game search on the games of a whole run: ``dfs_sum`` against another search
of the same games, alternating passes in one process.

A whole fahp-cgt run on a generated scene (seed 0) with every ``dfs_sum`` call recorded
(its inputs; the run is the planner's own), then the recorded games searched again by
``dfs_sum`` and by the other: by default ``dfs_reference.py`` (81e4006's search, before
its bounds were kept incrementally, compiled as a loaded file); with ``--against FILE``,
the ``dfs.py`` of another checkout (e.g. a ``git worktree`` of an earlier commit). Reports
whether every game's choice, status and node count agree, and each search's median time
over the passes.

    python benchmarks/bench_dfs.py [--scene random-swap] [--robots 2000] [--min-robots 12]
        [--passes 5] [--against ../old/src/fahpnav/core/game/dfs.py]

No test asserts a timing.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import types
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from common import machine, make_scene, markdown_table, say  # noqa: E402
from dfs_reference import dfs_sum_reference  # noqa: E402

from fahpnav.core.game import dfs  # noqa: E402
from fahpnav.planners import planner_for  # noqa: E402
from fahpnav.sim import simulate  # noqa: E402
from fahpnav.sim.scenario import from_dict  # noqa: E402


def record(kind: str, n: int, min_robots: int) -> list:
    """The inputs of every ``dfs_sum`` call of a whole run with at least ``min_robots``."""
    games: list = []
    search = dfs.dfs_sum

    def recorded(*args):
        if len(args[1]) >= min_robots:
            games.append(args)
        return search(*args)

    dfs.dfs_sum = recorded  # ``solve`` looks the function up on the module at each game
    try:
        s = from_dict(make_scene(kind, n))
        simulate(s, planner_for(s), seed=0)
    finally:
        dfs.dfs_sum = search
    return games


def load_search(path: Path):
    """``dfs_sum`` of another checkout's ``dfs.py``, compiled here (not cached)."""
    src = path.read_text().replace("from ..kernels import", "from fahpnav.core.kernels import")
    mod = types.ModuleType("dfs_against")
    exec(compile(src, str(path), "exec"), mod.__dict__)  # noqa: S102 - a file the user names
    return mod.dfs_sum


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="random-swap", choices=("random-swap", "warehouse"))
    ap.add_argument("--robots", type=int, default=2000)
    ap.add_argument("--min-robots", type=int, default=12, help="record games this big or bigger")
    ap.add_argument("--passes", type=int, default=5)
    ap.add_argument("--against", type=Path, help="another checkout's dfs.py")
    args = ap.parse_args(argv)
    if args.against is not None and not args.against.is_file():
        ap.error(f"--against {args.against}: no such file")
    other = load_search(args.against) if args.against else dfs_sum_reference
    say(f"recording the games of {args.min_robots}+ robots of a {args.scene} run of "
        f"{args.robots} robots ...")
    games = record(args.scene, args.robots, args.min_robots)
    if not games:
        raise SystemExit("bench_dfs: the run played no game that big")
    say(f"  {len(games)} games; {args.passes} passes each ...")
    differ, nodes = 0, 0
    for g in games:
        a, b = dfs.dfs_sum(*g), other(*g)
        differ += not (a[1:] == b[1:] and np.array_equal(a[0], b[0]))
        nodes += int(a[2])
    times: dict = {"dfs_sum": [], "other": []}
    for p in range(args.passes):
        pair = [("dfs_sum", dfs.dfs_sum), ("other", other)]
        for name, fn in pair if p % 2 == 0 else pair[::-1]:
            t = time.perf_counter()
            for g in games:
                fn(*g)
            times[name].append(time.perf_counter() - t)
    ratios = [a / b for a, b in zip(times["dfs_sum"], times["other"], strict=True)]
    row = {"scene": args.scene, "N": args.robots, "games": len(games),
           "nodes": nodes, "games differing": differ,
           "dfs_sum s": round(statistics.median(times["dfs_sum"]), 3),
           "other s": round(statistics.median(times["other"]), 3),
           "dfs_sum / other": round(statistics.median(ratios), 3),
           "range": f"{min(ratios):.3f}-{max(ratios):.3f}"}
    m = machine()
    print(f"other: {args.against or 'dfs_reference.py'}; {m['cpu']}, {m['cores']} cores, "
          f"Python {m['python']}, numpy {m['numpy']}")
    print(markdown_table(tuple(row), [row]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
