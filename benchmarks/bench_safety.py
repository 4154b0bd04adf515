"""The safety record's check of one cycle by fleet size: the robot pairs by the compiled
all-pairs loop (``sim.pair_kernels.pairs_all``) against a k-d tree's pairs and the same
compiled test of each (``pairs_given``), on the same cycles (robots of radius R = 10 on a
grid 2.2 R or 8 R apart, random steps, one chord): where ``pair_kernels.ALL_PAIRS`` comes
from.

    python benchmarks/bench_safety.py
"""

from __future__ import annotations

import sys
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from common import markdown_table  # noqa: E402

from fahpnav.sim.safety import SafetyMonitor  # noqa: E402
from fahpnav.sim.scenario import from_dict  # noqa: E402


def _scene(n: int, gap: float):
    side = int(np.ceil(np.sqrt(n)))
    grid = [[50 + gap * (i % side), 50 + gap * (i // side)] for i in range(n)]
    top = 100 + gap * side
    return from_dict({"world": {"bounds": [0, 0, top, top]}, "robot": {"radius": 10},
                      "robots": [{"start": p, "goal": [top - p[0], top - p[1]]}
                                 for p in grid]})


def main() -> int:
    rows = []
    for n, gap in [(n, gap) for gap in (22.0, 80.0) for n in (4, 12, 32, 64, 128, 256, 1024)]:
        s = _scene(n, gap)
        rng = np.random.default_rng(n)
        pos = s.starts()
        path = np.stack([pos, pos + rng.normal(0, 2, pos.shape)])
        active = np.ones(n, bool)
        us = {}
        for way, limit in (("loop", n), ("tree", 0)):
            mon = SafetyMonitor(s)
            mon.all_pairs = limit
            mon.check_path(0, path, active)  # compiled on first use
            best = min(timeit.repeat(lambda mon=mon, path=path, active=active:
                                     mon.check_path(0, path, active), number=200, repeat=5))
            us[way] = 1e6 * best / 200
        rows.append({"robots": n, "spacing (R)": gap / 10, "all pairs us": us["loop"],
                     "k-d tree us": us["tree"], "ratio": us["loop"] / us["tree"]})
    print(markdown_table(list(rows[0]), rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
