"""The compiled FAHP scoring (``fahpnav.planners.scoring``) against the numpy formulas it
replaced (``numpy_scoring.py``), per call at the paper's sizes (14 candidates, 13 rays), the
results checked equal; and the two paths of ``candidates.disks_clear`` (every pair, or the
near pairs two k-d trees find) by the number of (robot, disk) pairs, which is where
``candidates.ALL_PAIRS`` comes from.

    python benchmarks/bench_scoring.py
"""

from __future__ import annotations

import sys
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import numpy_scoring  # noqa: E402
from common import markdown_table  # noqa: E402

from fahpnav.core.spatial import near_pairs  # noqa: E402
from fahpnav.planners import candidates, scoring  # noqa: E402


def _best_us(fn, *args, number: int = 300, repeat: int = 5) -> float:
    return 1e6 * min(timeit.repeat(lambda: fn(*args), number=number, repeat=repeat)) / number


def _near(origin, points, r, centers, dr, reach):
    i, j = near_pairs(origin, centers, reach)
    return scoring.disks_blocked_pairs(origin, points, r, centers, dr, 1.05, i, j)


def bench_benefits() -> list[dict]:
    rng = np.random.default_rng(0)
    rows = []
    for n in (1, 4, 12):
        est = rng.uniform(0, 20, (n, 2))
        goals = est + rng.normal(0, 5, (n, 2))
        headings = rng.uniform(-np.pi, np.pi, n)
        steps = np.full(n, 0.5)
        angles = headings[:, None] + np.linspace(-np.pi / 2, np.pi / 2, 13)
        pts, _ = candidates.candidate_points(est, headings, goals, steps, angles, 0.05)
        readings = np.where(rng.random((n, 13)) < 0.5, rng.uniform(0.2, 3, (n, 13)), np.inf)
        radii, ranges = np.full(n, 0.3), np.full(n, 3.0)
        feas = rng.random(pts.shape[:2]) < 0.8
        args = (est, pts, goals, headings, readings, angles, radii, ranges, steps, feas, 0.05)
        got_want = zip(candidates.benefits(*args), numpy_scoring.numpy_benefits(*args),
                       strict=True)
        for got, want in got_want:
            if not np.array_equal(got, want):
                raise SystemExit("bench_scoring.py: the compiled benefits differ from numpy's")
        a, b = _best_us(numpy_scoring.numpy_benefits, *args), _best_us(candidates.benefits, *args)
        rows.append({"robots": n, "numpy us": a, "compiled us": b, "ratio": f"x{a / b:.1f}"})
    return rows


def bench_disks() -> list[dict]:
    rng = np.random.default_rng(0)
    rows = []
    for n, m in ((1, 1), (1, 12), (12, 12), (16, 16), (20, 50), (32, 64), (100, 100)):
        side = np.sqrt(n + m) * 3  # about the density of the paper's scenes
        origin = rng.uniform(0, side, (n, 2))
        ang = rng.uniform(-np.pi, np.pi, (n, 14))
        points = origin[:, None, :] + 0.5 * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
        centers = rng.uniform(0, side, (m, 2))
        r, dr, skip = np.full(n, 0.5), np.full(m, 0.5), np.full(n, -1)
        every = (scoring.disks_blocked_all, origin, points, r, centers, dr, 1.05, skip)
        near = (_near, origin, points, r, centers, dr, 0.5 + 1.05 * 1.0)  # near_pairs' reach
        if not np.array_equal(every[0](*every[1:]), near[0](*near[1:])):
            raise SystemExit("bench_scoring.py: the two paths of disks_clear differ")
        rows.append({"robots": n, "disks": m, "pairs": n * m, "every pair us": _best_us(*every),
                     "k-d tree us": _best_us(*near),
                     "disks_clear takes": "every pair" if n * m <= candidates.ALL_PAIRS
                     else "k-d tree"})
    return rows


def main() -> int:
    print(markdown_table(("robots", "numpy us", "compiled us", "ratio"), bench_benefits()))
    print()
    print(markdown_table(("robots", "disks", "pairs", "every pair us", "k-d tree us",
                          "disks_clear takes"), bench_disks()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
