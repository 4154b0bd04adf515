"""Does the implementation scale linearly? One generated scene, then the same scene tiled k
times side by side (walled tiles, far enough apart that no robot senses another tile): the
tiled run has k times the robots, obstacles and trips, each tile's traffic as dense as the
single scene's, so the work per robot-step is the same and any growth of the cost per
robot-step is the implementation's (k-d trees, world queries, the game's bookkeeping), not
the scene's. A bigger generated scene is not that test: its longer trips through a thicker
middle form bigger jams (docs/benchmarks.md, "5,000 robots"), which ORCA's cost shows too.

    python benchmarks/tiled.py [--scene random-swap] [--robots 1000] [--tiles 5]
                               [--planners fahp-cgt,orca] [--noise 0]

Both runs of a planner are made in this process, the single scene first (``--order``),
after a few cycles of the walled tile (numba's caches loaded); the cost is the whole run's
wall time (planner and simulator) over the robot-steps of the robots still driving, as in
``game_sizes.py``, and the planner's share (its ``plan`` calls: ORCA's is pyrvo's
``do_step``). The single scene is one tile, walled the same way (rect walls inside wider
bounds), so that the two runs differ in their number of tiles only. ``--noise``: the
localisation noise sigma; 0 by default, so that every tile starts from the same state and
meets the same traffic (its float rounding differs with the offset, so the tiles do not
stay identical).
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from common import Timed, driving_robot_steps, machine, make_scene, markdown_table  # noqa: E402

from fahpnav.planners import planner_for  # noqa: E402
from fahpnav.sim import Simulation  # noqa: E402
from fahpnav.sim.scenario import from_dict  # noqa: E402

#: Tiles stand this many LiDAR ranges apart, wall to wall: nothing in one is sensed from
#: another (the planners' neighbour searches reach at most a few ranges).
GAP_RANGES = 4.0
#: Cycles of the walled single tile run before the timed runs.
WARM_CYCLES = 20


def tiled(scene: dict, tiles: int, wall: float, gap: float) -> dict:
    """``scene`` (a generated scene's dict) ``tiles`` times along x: each copy's bounds
    become four walls ``wall`` thick (rect obstacles, the same inner faces), copies ``gap``
    apart; the world's bounds enclose them all, ``gap / 2`` out."""
    out = copy.deepcopy(scene)
    x0, y0, x1, y1 = scene["world"]["bounds"]
    pitch = (x1 - x0) + 2 * wall + gap
    obstacles, robots = [], []
    for t in range(tiles):
        dx = t * pitch

        def shift(p, dx=dx):
            return [p[0] + dx, p[1]]

        for ob in scene["world"]["obstacles"]:
            kind, body = next(iter(ob.items()))
            if kind == "rect":
                obstacles.append({"rect": {"min": shift(body["min"]), "max": shift(body["max"])}})
            elif kind == "circle":
                obstacles.append({"circle": {**body, "center": shift(body["center"])}})
            else:
                raise ValueError(f"tiled: obstacle kind {kind!r} not handled")
        a, b = x0 + dx, x1 + dx
        obstacles += [
            {"rect": {"min": [a - wall, y0 - wall], "max": [a, y1 + wall]}},  # west
            {"rect": {"min": [b, y0 - wall], "max": [b + wall, y1 + wall]}},  # east
            {"rect": {"min": [a, y0 - wall], "max": [b, y0]}},  # south
            {"rect": {"min": [a, y1], "max": [b, y1 + wall]}},  # north
        ]
        robots += [{**r, "start": shift(r["start"]), "goal": shift(r["goal"])}
                   for r in scene["robots"]]
    h = gap / 2 + wall
    out["world"] = {**scene["world"], "obstacles": obstacles,
                    "bounds": [x0 - h, y0 - h, x0 + (tiles - 1) * pitch + (x1 - x0) + h,
                               y1 + h]}
    out["robots"] = robots
    out["name"] = f"{scene['name']}-x{tiles}"
    return out


def one_run(s, planner: str, seed: int) -> dict:
    """A whole run; its cost per robot-step of the robots driving, whole and planner's."""
    plan = {"s": 0.0}

    def on_plan(_state, plan_s):
        plan["s"] += plan_s

    sim = Simulation(s, Timed(planner_for(s, planner), on_plan))
    t = time.perf_counter()
    res = sim.run(seed)
    wall = time.perf_counter() - t
    robot_steps = driving_robot_steps(res)
    return {"robots": s.n, "wall s": wall, "cycles": res.steps,
            "arrived %": 100 * float(res.arrived.mean()),
            "collisions": len(res.collisions) + len(res.obstacle_collisions),
            "robot-steps": int(robot_steps),
            "us/robot-step": 1e6 * wall / robot_steps,
            "planner us/robot-step": 1e6 * plan["s"] / robot_steps}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="random-swap", choices=("random-swap", "warehouse"))
    ap.add_argument("--robots", type=int, default=1000, help="robots per tile")
    ap.add_argument("--tiles", type=int, default=5)
    ap.add_argument("--planners", default="fahp-cgt,orca")
    ap.add_argument("--noise", type=float, default=0.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--order", default="single-first", choices=("single-first", "tiled-first"),
                    help="which of the two runs goes first (run both ways to see the order's "
                    "part)")
    args = ap.parse_args(argv)
    if args.robots < 2 or args.tiles < 2:
        ap.error("--robots and --tiles must be at least 2")
    base = make_scene(args.scene, args.robots, args.seed)
    base["noise"] = {"sigma": args.noise}
    plain = from_dict(base)
    R = float(plain.radii().max())
    gap = GAP_RANGES * max(r.lidar.range for r in plain.robots)
    # the single scene walled as each tile is (rects, not the bounds): the same geometry
    single = from_dict(tiled(base, 1, R, gap)).with_(time_limit=plain.time_limit)
    many = from_dict(tiled(base, args.tiles, R, gap)).with_(time_limit=plain.time_limit)
    # the warm-up: a few cycles of the walled tile, so that every kernel either run calls
    # (numba's caches) is loaded before the first timed run
    warm = single.with_(time_limit=WARM_CYCLES * single.dt)
    rows = []
    for planner in args.planners.split(","):
        one_run(warm, planner, args.seed)
        if args.order == "single-first":
            one, tile = one_run(single, planner, args.seed), one_run(many, planner, args.seed)
        else:
            tile, one = one_run(many, planner, args.seed), one_run(single, planner, args.seed)
        for label, r in (("1 tile", one), (f"{args.tiles} tiles", tile)):
            rows.append({"planner": planner, "scene": label, **r})
        rows.append({"planner": planner, "scene": "ratio", "robots": None, **{
            c: f"x{tile[c] / one[c]:.3f}" for c in ("robot-steps", "us/robot-step",
                                                    "planner us/robot-step")}})
    print(f"{args.scene}, {args.robots} robots a tile, {args.tiles} tiles, noise "
          f"{args.noise}, seed {args.seed}, {args.order}; {machine()}")
    cols = ("planner", "scene", "robots", "wall s", "cycles", "arrived %", "collisions",
            "robot-steps", "us/robot-step", "planner us/robot-step")
    print(markdown_table(cols, [{c: r.get(c) for c in cols} for r in rows]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
