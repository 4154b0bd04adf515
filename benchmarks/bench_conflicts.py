"""The compiled conflict tables against the numpy formulas they replaced
(``numpy_conflicts.py``), on the calls of a whole fahp-cgt run: every ``clipped_conflicts``
call of the run is timed both ways on the same inputs, and the two tables are checked equal.

    python benchmarks/bench_conflicts.py [--scene random-swap] [--robots 200]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import numpy_conflicts  # noqa: E402
from run import from_dict, make_scene, planner_for, simulate  # noqa: E402

import fahpnav.core.game as game  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="random-swap", choices=("random-swap", "warehouse"))
    ap.add_argument("--robots", type=int, default=200)
    args = ap.parse_args(argv)
    s = from_dict(make_scene(args.scene, args.robots))
    compiled = game.clipped_conflicts
    tally = {"calls": 0, "entries": 0, "compiled": 0.0, "numpy": 0.0}

    def both(*a):
        t0 = time.perf_counter()
        got = compiled(*a)
        t1 = time.perf_counter()
        ref = numpy_conflicts.numpy_clipped(*(np.asarray(x, float) for x in a))
        t2 = time.perf_counter()
        if not np.array_equal(got, ref):
            raise SystemExit("bench_conflicts.py: the compiled table differs from numpy's")
        tally["calls"] += 1
        tally["entries"] += got.size
        tally["compiled"] += t1 - t0
        tally["numpy"] += t2 - t1
        return got

    game.clipped_conflicts = both  # this process only: the run's own calls, timed twice
    t = time.perf_counter()
    simulate(s, planner_for(s), seed=0)
    wall = time.perf_counter() - t
    print(f"{args.scene}, {args.robots} robots, seed 0: {tally['calls']:,} calls, "
          f"{tally['entries']:,} table entries, identical; numpy {tally['numpy']:.2f} s, "
          f"compiled {tally['compiled']:.2f} s (x{tally['numpy'] / tally['compiled']:.1f}); "
          f"the run (both) {wall:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
