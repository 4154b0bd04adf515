"""The route layer's compiled glue against the numpy code it replaced (``numpy_route.py``),
on the calls of whole fahp-cgt runs (each scene's noise, seed 0): every string-pulling
certificate (``route._slack``) and every give-way bookkeeping cycle (``retreat._tick``) of
the run is computed both ways on the same inputs, timed, and checked equal.

    python benchmarks/bench_route_glue.py

Scenes: one robot alone on Sim I's map (sim1-dist), the generated 4-robot corridor (where
robots give way), a generated 200-robot warehouse and random swap (seed 0).
"""

from __future__ import annotations

import sys
import time
import types
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import numpy_route  # noqa: E402
from common import make_scene, markdown_table  # noqa: E402

import fahpnav.planners.retreat as retreat  # noqa: E402
import fahpnav.planners.route as route  # noqa: E402
from fahpnav.io.scenarios import load_scenario  # noqa: E402
from fahpnav.planners import planner_for  # noqa: E402
from fahpnav.sim import passages, simulate  # noqa: E402
from fahpnav.sim.scenario import from_dict  # noqa: E402

#: The give-way state ``_tick`` changes in place, by its argument position.
_STATE = {"path": 0, "k": 1, "closest": 5, "since": 6, "left": 7, "to": 8}


def _timed(tally: dict):
    """Wrappers of ``route._slack`` and ``retreat._tick`` that run both ways, time each
    and stop at a difference."""
    slack, tick = route._slack, retreat._tick

    def both_slack(raster, p, w, need, a, b, sl):
        t0 = time.perf_counter()
        got = slack(raster, p, w, need, a, b, sl)
        t1 = time.perf_counter()
        want = numpy_route.numpy_slack(raster, p, w, need, a, b, sl)
        t2 = time.perf_counter()
        if not np.array_equal(got, want):
            raise SystemExit("bench_route_glue.py: the compiled certificate differs")
        _add(tally, "slack", t1 - t0, t2 - t1)
        return got

    def both_tick(*a):
        ref = types.SimpleNamespace(**{k: a[i].copy() for k, i in _STATE.items()},
                                    radii=a[3], goals=a[4], able=a[11], after=a[12])
        t0 = time.perf_counter()
        got = tick(*a)
        t1 = time.perf_counter()
        want = numpy_route.numpy_tick(ref, a[2], a[10])
        t2 = time.perf_counter()
        same = all(np.array_equal(x, y, equal_nan=True) for x, y in zip(got, want, strict=True))
        if not same or not all(np.array_equal(getattr(ref, k), a[i], equal_nan=True)
                               for k, i in _STATE.items()):
            raise SystemExit("bench_route_glue.py: the compiled give-way bookkeeping differs")
        _add(tally, "tick", t1 - t0, t2 - t1)
        return got

    return both_slack, both_tick


def _add(tally, what, compiled, numpy):
    t = tally.setdefault(what, {"calls": 0, "compiled": 0.0, "numpy": 0.0})
    t["calls"] += 1
    t["compiled"] += compiled
    t["numpy"] += numpy


def main() -> int:
    scenes = [("sim1-dist, 1 robot", load_scenario("sim1-dist")),
              ("corridor, 4 robots", from_dict(passages.corridor(4))),
              ("warehouse, 200 robots", from_dict(make_scene("warehouse", 200))),
              ("random-swap, 200 robots", from_dict(make_scene("random-swap", 200)))]
    rows, compiled = [], (route._slack, retreat._tick)
    for label, s in scenes:
        simulate(s, planner_for(s, "fahp-cgt"), seed=0)  # numba's first calls, outside the tally
        tally: dict = {}
        route._slack, retreat._tick = _timed(tally)  # this process only, both ways
        try:
            t = time.perf_counter()
            simulate(s, planner_for(s, "fahp-cgt"), seed=0)
            wall = time.perf_counter() - t
        finally:
            route._slack, retreat._tick = compiled
        for what, name in (("slack", "route._slack"), ("tick", "retreat._tick")):
            x = tally.get(what, {"calls": 0, "compiled": 0.0, "numpy": 0.0})
            rows.append({"scene": label, "function": name, "calls": x["calls"],
                         "numpy us/call": 1e6 * x["numpy"] / max(x["calls"], 1),
                         "compiled us/call": 1e6 * x["compiled"] / max(x["calls"], 1),
                         "ratio": x["numpy"] / x["compiled"] if x["compiled"] else 0.0,
                         "numpy s": x["numpy"], "run s (both)": wall})
        print(f"{label}: identical at every call", file=sys.stderr)
    print(markdown_table(list(rows[0]), rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
