"""The compiled world queries (``fahpnav.core.kernels``) against the numpy formulas they
replaced (``numpy_world.py``), per call, on the paper's maps and a small warehouse: the
query sizes of the paper's scenes, where numpy's per-call overhead dominated. Same answers
bit for bit (tests/test_kernels.py); only the time is compared here. ``run.py`` writes the
table into docs/benchmarks.md ("Compiled world queries")."""

from __future__ import annotations

import sys
import time
from functools import partial
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy_world  # noqa: E402
from common import markdown_table  # noqa: E402

from fahpnav.io.scenarios import load_scenario  # noqa: E402
from fahpnav.sim import generate  # noqa: E402
from fahpnav.sim.scenario import from_dict  # noqa: E402

COLUMNS = ("map", "edges + circles", "query", "robots", "numpy us", "kernel us", "numpy/kernel")


def _per_call(fn, calls: int, repeats: int) -> float:
    best = []
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(calls):
            fn()
        best.append((time.perf_counter() - t) / calls)
    return 1e6 * float(np.median(best))


def bench_kernels(calls: int = 200, repeats: int = 5) -> str:
    """Markdown table: per-call microseconds of each query, numpy vs kernel, median of
    ``repeats`` repeats of ``calls`` calls; the queries as a cycle asks them (every robot:
    its position, its 14 candidate moves, its 13 rays)."""
    rows = []
    maps = (("Sim III (sim3-1)", load_scenario("sim3-1")),
            ("Sim I (sim1-dist)", load_scenario("sim1-dist")),
            ("warehouse, 10 shelves", from_dict(generate.warehouse(10))))
    for label, s in maps:
        w, rng = s.world, np.random.default_rng(0)
        for robots in (1, 4):
            p = s.starts()[:1].repeat(robots, 0) + rng.normal(0, 1, (robots, 2))
            a = np.repeat(p, 14, axis=0)
            b = a + rng.normal(0, s.robots[0].radius / 2, a.shape)
            ang = rng.uniform(-np.pi, np.pi, (robots, 13))
            for query, new, old in (
                    ("clearance", partial(w.clearance, p),
                     partial(numpy_world.clearance, w, p)),
                    ("segment clearance (14 moves)", partial(w.segment_clearance, a, b),
                     partial(numpy_world.segment_clearance, w, a, b)),
                    ("ray cast (13 rays)", partial(w.raycast, p, ang),
                     partial(numpy_world.raycast, w, p, ang, np.inf))):
                new()  # compiled (or loaded from the cache) before timing
                tn, to = _per_call(new, calls, repeats), _per_call(old, calls, repeats)
                rows.append({"map": label, "edges + circles": w._n_parts - 1, "query": query,
                             "robots": robots, "numpy us": to, "kernel us": tn,
                             "numpy/kernel": to / tn})
    return markdown_table(COLUMNS, rows)


if __name__ == "__main__":
    print(bench_kernels())
