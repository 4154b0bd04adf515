"""Unicycles head-on in one-lane corridors, with and without giving way (docs/crowds.md,
"Unicycles give way"): fahp-cgt on the generated corridors (``passages.corridor``) with
every robot a unicycle, noise 3%, the default ``retreat_after`` against 0 (nobody gives
way), common random numbers; and the scenes where nobody should give way, whose runs
must be the same trajectories either way.

``python benchmarks/unicycle_passages.py [--quick]`` prints the Markdown tables (about 6
minutes on one core; ``--quick``: one seed each). No test asserts a timing.
"""

from __future__ import annotations

import argparse
import hashlib
import sys

from common import markdown_table, say

from fahpnav.io.scenarios import load_scenario
from fahpnav.planners import planner_for
from fahpnav.sim import generate, passages, simulate
from fahpnav.sim.scenario import from_dict

CORRIDORS = ((2, 4), (4, 10), (6, 4), (8, 2))  # (robots, noise seeds 0..k-1)
SIGMA = 0.03


def _run(s, seed, **params):
    r = simulate(s, planner_for(s, "fahp-cgt", **params), seed=seed, noise=SIGMA)
    return r, hashlib.sha1(r.trajectories.tobytes()).hexdigest()


def corridor_rows(quick: bool) -> list[dict]:
    rows = []
    for n, seeds in CORRIDORS:
        s = from_dict(passages.corridor(n)).with_kinematics("unicycle")
        seeds = 1 if quick else seeds
        home = {"off": 0, "on": 0}
        pairs = 0
        for seed in range(seeds):
            off, _ = _run(s, seed, retreat_after=0)
            on, _ = _run(s, seed)
            home["off"] += int(off.arrived.sum())
            home["on"] += int(on.arrived.sum())
            pairs += on.summary()["collisions"] + off.summary()["collisions"]
            say(f"corridor {n} seed {seed}: {off.arrived.sum()} -> {on.arrived.sum()} home")
        rows.append({"corridor": f"{n} robots", "seeds": f"0-{seeds - 1}",
                     "home, no give-way": f"{home['off']} of {n * seeds}",
                     "home, giving way": f"{home['on']} of {n * seeds}",
                     "colliding pairs (both)": pairs})
    return rows


def unchanged_rows(quick: bool) -> list[dict]:
    scenes = [(name, load_scenario(name), 3) for name in
              ("sim2-4", "sim2-8", "sim2-12", "sim3-1", "sim3-2", "sim3-3")]
    scenes += [("doorway 4", from_dict(passages.doorway(4)), 3),
               ("doorway 8", from_dict(passages.doorway(8)), 6),
               ("circle 16", from_dict(generate.circle(16)), 2),
               ("random swap 50", from_dict(generate.random_swap(50, 10, seed=0)), 2),
               ("warehouse 50", from_dict(generate.warehouse(50, seed=0)), 2)]
    rows = []
    for label, s, seeds in scenes:
        s = s.with_kinematics("unicycle")
        seeds = 1 if quick else seeds
        same = home = pairs = 0
        for seed in range(seeds):
            (_, a), (r, b) = _run(s, seed, retreat_after=0), _run(s, seed)
            same += a == b
            home += int(r.arrived.sum())
            pairs += r.summary()["collisions"]
        rows.append({"scene": label, "seeds": seeds, "the same trajectories": same,
                     "home": f"{home} of {s.n * seeds}", "colliding pairs": pairs})
        say(f"{label}: {same} of {seeds} the same")
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one seed per scene")
    a = ap.parse_args(argv)
    print(markdown_table(("corridor", "seeds", "home, no give-way", "home, giving way",
                          "colliding pairs (both)"), corridor_rows(a.quick)))
    print()
    print(markdown_table(("scene", "seeds", "the same trajectories", "home",
                          "colliding pairs"), unchanged_rows(a.quick)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
