"""The safety record's robot-pair test of one cycle by fleet size, on the same cycles (robots
of radius R = 10 on a grid 2.2 R or 8 R apart, random steps, one chord, every robot
driving): the numpy formulas over a k-d tree's pairs (``numpy_safety.py``, the way of
07d24b2), the compiled loop over every pair (``sim.pair_kernels.pairs_all``) and over a k-d
tree's pairs (``pairs_given``, what ``SafetyMonitor`` does beyond ``ALL_PAIRS`` robots).
Best of 5, microseconds per cycle; where ``pair_kernels.ALL_PAIRS`` comes from.

    python benchmarks/bench_safety.py
"""

from __future__ import annotations

import sys
import timeit
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, str(Path(__file__).parent))
from common import markdown_table  # noqa: E402
from numpy_safety import pairs_reference  # noqa: E402

from fahpnav.sim.pair_kernels import pairs_all, pairs_given  # noqa: E402
from fahpnav.sim.safety import COLLISION_TOL  # noqa: E402

R, H, REACH, REACH_TTC = 10.0, 0.1, 2 * 10.0 + 2 * 4.0, 2 * 10.0 + 2 * 40.0 * 5.0


def _tree(path, radii, active, sep):
    pairs = cKDTree(path[0]).query_pairs(max(REACH, REACH_TTC), output_type="ndarray")
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    return pairs_given(path, radii, active, REACH ** 2, H, sep, COLLISION_TOL,
                       pairs[:, 0].copy(), pairs[:, 1].copy())


def _us(fn, *args, number: int) -> float:
    return 1e6 * min(timeit.repeat(lambda: fn(*args), number=number, repeat=5)) / number


def main() -> int:
    rows = []
    for gap in (2.2, 8.0):
        for n in (4, 12, 32, 64, 128, 256, 1024):
            side = int(np.ceil(np.sqrt(n)))
            pos = gap * R * np.stack([np.arange(n) % side, np.arange(n) // side], axis=1)
            rng = np.random.default_rng(n)
            path = np.stack([pos, pos + rng.normal(0, 2, pos.shape)]).astype(float)
            radii, active, sep = np.full(n, R), np.ones(n, bool), np.full(n, np.inf)
            args = (path, radii, active, REACH, REACH_TTC, H, sep)
            big = max(REACH, REACH_TTC)
            compiled = (path, radii, active, big * big, REACH ** 2, H, sep,
                        COLLISION_TOL)
            want = pairs_reference(*args, tree=True)
            assert pairs_all(*compiled) == want == _tree(path, radii, active, sep)
            number = max(1, 20_000 // n)
            numpy_us = _us(pairs_reference, *args, True, number=number)
            rows.append({"spacing (R)": gap, "robots": n, "numpy (07d24b2) us": numpy_us,
                         "compiled, all pairs us": _us(pairs_all, *compiled, number=number),
                         "compiled, k-d tree us": _us(_tree, path, radii, active, sep,
                                                      number=number)})
    for r in rows:
        r["all pairs / numpy"] = r["compiled, all pairs us"] / r["numpy (07d24b2) us"]
        r["k-d tree / numpy"] = r["compiled, k-d tree us"] / r["numpy (07d24b2) us"]
    print(markdown_table(list(rows[0]), rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
