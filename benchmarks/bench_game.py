"""Benchmark of ``fahpnav.core.game.solve``: seeded crowded instances, every rule.

Run ``python benchmarks/bench_game.py`` (``--quick`` for fewer instances, ``--no-write`` to
leave docs alone). Prints a Markdown table and rewrites the ``## Game solver`` section of
``docs/benchmarks.md`` (other sections are kept). With ``--alternatives`` it also times the
exact-optimum alternatives (scipy.optimize.milp / HiGHS, and OR-Tools CP-SAT if installed) on
the utilitarian objective alone.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

try:
    import fahpnav.core.game as fg
except ImportError:  # running from a clone without an install
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    import fahpnav.core.game as fg

RADIUS = 20.0  # robot radius, px
D_MIN = 2 * RADIUS  # minimum centre distance
STEP = 10.0  # candidate step length, px
GOAL_RING = 310.0  # goals lie on a 620 px diameter circle
ANGLES = np.arange(-6, 7) * (np.pi / 12)  # 13 candidate headings relative to the current one
DOC = Path(__file__).resolve().parents[1] / "docs" / "benchmarks.md"
SECTION = "## Game solver"


def candidates(pos: np.ndarray, heading: np.ndarray) -> list[np.ndarray]:
    """Per robot: 13 end points at STEP around its heading, then the hold position."""
    ang = heading[:, None] + ANGLES[None, :]
    ends = pos[:, None, :] + STEP * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    return [np.vstack([e, p]) for e, p in zip(ends, pos, strict=True)]


def fahp_payoffs(pos, heading, goals, ends, rng) -> list[np.ndarray]:
    """FAHP-like score: w . (min-max normalised benefits), normalised to sum 1 per robot.

    Benefits: closeness to goal 1/dist, alignment (pi - |turn to goal|)/pi, clearance to the
    other robots' current disks. Weights: seeded Dirichlet around (0.5, 0.3, 0.2).
    """
    out = []
    for i, e in enumerate(ends):
        to_goal = np.arctan2(*(goals[i] - pos[i])[::-1])
        move = np.arctan2(e[:, 1] - pos[i, 1], e[:, 0] - pos[i, 0])
        move[-1] = heading[i]  # hold keeps the current heading
        turn = np.abs((move - to_goal + np.pi) % (2 * np.pi) - np.pi)
        others = np.delete(pos, i, axis=0)
        clear = (np.linalg.norm(e[:, None] - others[None], axis=-1).min(1) - D_MIN
                 if len(others) else np.ones(len(e)))
        b = np.stack([1 / np.linalg.norm(e - goals[i], axis=1), (np.pi - turn) / np.pi,
                      np.minimum(clear, 4 * STEP)], axis=1)
        span = b.max(0) - b.min(0)
        b = 0.1 + 0.9 * (b - b.min(0)) / np.where(span > 0, span, 1)
        s = b @ rng.dirichlet([10.0, 6.0, 4.0])
        out.append(s / s.sum())
    return out


def _game(pos, heading, goals, rng) -> fg.Game:
    ends = candidates(pos, heading)
    return fg.Game.from_motion(pos, ends, fahp_payoffs(pos, heading, goals, ends, rng), D_MIN)


def all_meet(n: int = 12, seed: int = 0) -> fg.Game:
    """n robots on the circle putting neighbours 1.5 px beyond D_MIN (80 px for 12), heading
    to the centre, goals at the antipodes of the 620 px goal ring; seeded +-0.3 px, 0.02 rad
    jitter."""
    rng = np.random.default_rng(seed)
    ring = (D_MIN + 1.5) / (2 * math.sin(math.pi / n))
    th = 2 * np.pi * np.arange(n) / n
    unit = np.stack([np.cos(th), np.sin(th)], axis=1)
    pos = ring * unit + rng.uniform(-0.3, 0.3, (n, 2))
    heading = th + np.pi + rng.normal(0, 0.02, n)
    return _game(pos, heading, -GOAL_RING * unit, rng)


def swap_ring(n: int = 12, seed: int = 0, horizon: float = 12.0) -> fg.Game:
    """The noise-free swap of the paper's Sim II, exactly symmetric: n robots on the all-meet
    circle (no jitter), heading to the centre, goals at the antipodes, one seeded weight
    vector for all, so every robot has the same payoffs; compatibility from the motions
    continued ``horizon`` steps, as the fahp-cgt planner checks them (12 robots, horizon
    12: every pair constrained). Symmetric choices tie exactly."""
    w = np.random.default_rng(seed).dirichlet([10.0, 6.0, 4.0])

    class Same:  # every robot draws the same weights
        def dirichlet(self, _alpha):
            return w

    ring = (D_MIN + 1.5) / (2 * math.sin(math.pi / n))
    th = 2 * np.pi * np.arange(n) / n
    unit = np.stack([np.cos(th), np.sin(th)], axis=1)
    pos, heading = ring * unit, th + np.pi
    ends = candidates(pos, heading)
    pay = fahp_payoffs(pos, heading, -GOAL_RING * unit, ends, Same())
    ahead = [p + horizon * (e - p) for p, e in zip(pos, ends, strict=True)]
    return fg.Game.from_motion(pos, ahead, [pay[0].copy() for _ in range(n)], D_MIN)


def random_crowd(n: int, seed: int = 0) -> fg.Game:
    """n robots uniformly in a square of side 50 sqrt(n) px, >= D_MIN + 1 apart (so holding
    is feasible), goals 400 px away in random directions, headings near the goal direction."""
    rng = np.random.default_rng(seed)
    side, pos = 50.0 * math.sqrt(n), np.empty((0, 2))
    while len(pos) < n:
        p = rng.uniform(0, side, 2)
        if len(pos) == 0 or np.linalg.norm(pos - p, axis=1).min() >= D_MIN + 1:
            pos = np.vstack([pos, p])
    phi = rng.uniform(-np.pi, np.pi, n)
    goals = pos + 400 * np.stack([np.cos(phi), np.sin(phi)], axis=1)
    return _game(pos, phi + rng.normal(0, 0.3, n), goals, rng)


def jam(m: int = 4, seed: int = 0) -> fg.Game:
    """m x m square grid of robots 41.5 px apart (diagonal neighbours conflict too), random
    goals 400 px away, headings near the goal direction; seeded +-0.3 px jitter."""
    rng = np.random.default_rng(seed)
    xy = np.array([(i, j) for i in range(m) for j in range(m)], float) * (D_MIN + 1.5)
    pos = xy - xy.mean(0) + rng.uniform(-0.3, 0.3, xy.shape)
    phi = rng.uniform(-np.pi, np.pi, m * m)
    goals = pos + 400 * np.stack([np.cos(phi), np.sin(phi)], axis=1)
    return _game(pos, phi + rng.normal(0, 0.3, m * m), goals, rng)


def _time(fn, *args, repeat: int = 3) -> tuple[float, object]:
    """Best of ``repeat`` wall-clock runs, ms (drops interference from other processes)."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn(*args)
        best = min(best, time.perf_counter() - t0)
    return best * 1e3, out


def _stats(ms) -> tuple[float, float, float]:
    a = np.asarray(ms)
    return float(np.median(a)), float(np.percentile(a, 95)), float(a.max())


def instances(count: int):
    for n in (2, 4, 8, 12, 16):
        yield f"random {n}", n, [random_crowd(n, s) for s in range(count)]
    yield "all-meet 12", 12, [all_meet(12, s) for s in range(count)]
    yield "all-meet 16", 16, [all_meet(16, s) for s in range(count)]
    for n in (24, 32):  # issue #14's target: a 24- to 32-robot all-meet game <= 5 ms
        yield f"all-meet {n}", n, [all_meet(n, s) for s in range(count)]
    yield "jam 4x4", 16, [jam(4, s) for s in range(count)]
    yield "swap 12, horizon 4", 12, [swap_ring(12, s, 4.0) for s in range(count)]
    yield "swap 12, horizon 12", 12, [swap_ring(12, s, 12.0) for s in range(count)]


def bench_solver(count: int) -> list[str]:
    rows = ["| instance | robots | rule | median ms | p95 ms | worst ms | median nodes |",
            "|---|---:|---|---:|---:|---:|---:|"]
    for name, n, games in instances(count):
        for rule in fg.RULES:
            ms, nodes = [], []
            for g in games:
                t, sol = _time(fg.solve, g, rule)
                ms.append(t)
                nodes.append(sol.nodes)
            med, p95, worst = _stats(ms)
            rows.append(f"| {name} | {n} | {rule} | {med:.2f} | {p95:.2f} | {worst:.2f} | "
                        f"{int(np.median(nodes))} |")
            print(rows[-1], flush=True)
    return rows


def _milp(game: fg.Game) -> float:
    """Utilitarian optimum (max sum of payoffs) with scipy.optimize.milp (HiGHS)."""
    from scipy.optimize import Bounds, LinearConstraint, milp
    from scipy.sparse import coo_matrix

    ks = [u.size for u in game.payoffs]
    off = np.concatenate([[0], np.cumsum(ks)])
    rows, cols, r = [], [], 0
    for i, k in enumerate(ks):  # one strategy per robot
        rows += [r] * k
        cols += list(range(off[i], off[i] + k))
        r += 1
    for (i, j), c in game.compatible.items():  # x_ia + x_jb <= 1 for each conflict
        a, b = np.nonzero(~c)
        for x, y in zip(a, b, strict=True):
            rows += [r, r]
            cols += [off[i] + x, off[j] + y]
            r += 1
    a_mat = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(r, off[-1]))
    lo = np.r_[np.ones(len(ks)), -np.inf * np.ones(r - len(ks))]
    res = milp(-np.concatenate(game.payoffs), integrality=np.ones(off[-1]),
               bounds=Bounds(0, 1), constraints=LinearConstraint(a_mat, lo, np.ones(r)))
    return -res.fun


def _cpsat(game: fg.Game) -> float:
    """Utilitarian optimum with OR-Tools CP-SAT (payoffs scaled to integers, 1 worker)."""
    from ortools.sat.python import cp_model

    m = cp_model.CpModel()
    x = [[m.NewBoolVar("") for _ in u] for u in game.payoffs]
    for row in x:
        m.AddExactlyOne(row)
    for (i, j), c in game.compatible.items():
        for a, b in zip(*np.nonzero(~c), strict=True):
            m.AddBoolOr([x[i][a].Not(), x[j][b].Not()])
    m.Maximize(sum(int(round(1e9 * w)) * v for u, row in zip(game.payoffs, x, strict=True)
                   for w, v in zip(u, row, strict=True)))
    s = cp_model.CpSolver()
    s.parameters.num_workers = 1
    s.Solve(m)
    return s.ObjectiveValue() / 1e9


def bench_alternatives(count: int) -> list[str]:
    methods = {"branch and bound (solve)": lambda g: fg.solve(g).payoffs.sum(),
               "scipy.optimize.milp (HiGHS)": _milp}
    try:
        import ortools

        methods[f"OR-Tools CP-SAT {ortools.__version__}, 1 worker"] = _cpsat
    except ImportError:
        print("ortools not installed: CP-SAT skipped", file=sys.stderr)
    rows = ["| instance | method | median ms | p95 ms | worst ms |", "|---|---|---:|---:|---:|"]
    for name, _, games in instances(count):
        if not name.startswith(("random 8", "random 16", "all-meet", "jam", "swap 12, horizon 12")):
            continue
        ref = [fg.solve(g).payoffs.sum() for g in games]
        for label, fn in methods.items():
            ms = []
            for g, want in zip(games, ref, strict=True):
                t, got = _time(fn, g)
                ms.append(t)
                assert abs(got - want) < 1e-6, (label, got, want)  # same optimum value
            med, p95, worst = _stats(ms)
            rows.append(f"| {name} | {label} | {med:.2f} | {p95:.2f} | {worst:.2f} |")
            print(rows[-1], flush=True)
    return rows


def machine() -> str:
    try:
        cpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        model = re.search(r"Model name:\s*(.+)", cpu).group(1).strip()
    except (OSError, AttributeError):
        model = platform.processor() or "unknown CPU"
    import scipy

    return (f"{model}, {os.cpu_count()} cores (nproc), Python {platform.python_version()}, "
            f"numpy {np.__version__}, scipy {scipy.__version__}")


def write_section(text: str) -> None:
    old = DOC.read_text() if DOC.exists() else "# Benchmarks\n"
    pat = re.compile(rf"^{re.escape(SECTION)}\n.*?(?=^## |\Z)", re.S | re.M)
    text = text.rstrip("\n") + "\n\n"
    new = pat.sub(lambda _: text, old) if pat.search(old) else old.rstrip("\n") + "\n\n" + text
    DOC.parent.mkdir(parents=True, exist_ok=True)
    DOC.write_text(new.rstrip("\n") + "\n")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=50, help="seeded instances per row")
    ap.add_argument("--quick", action="store_true", help="5 instances per row")
    ap.add_argument("--alternatives", action="store_true", help="also time milp / CP-SAT")
    ap.add_argument("--no-write", action="store_true", help=f"do not touch {DOC.name}")
    args = ap.parse_args(argv)
    count = 5 if args.quick else args.count
    rows = bench_solver(count)
    alt = bench_alternatives(count) if args.alternatives else []
    text = NOTES.format(count=count, machine=machine(), table="\n".join(rows))
    if alt:
        text += ALT_NOTES.format(table="\n".join(alt))
    print("\n" + text)
    if not args.no_write:
        write_section(text)


NOTES = """{SECTION}

`fahpnav.core.game.solve` (exact: optimum and tie-breaks identical to `solve_brute_force`, see
`tests/test_game.py`). Generated by `python benchmarks/bench_game.py`: {count} seeded
instances per row, each solved 3 times and the fastest kept (this is a shared machine); only
`solve` is timed, not `Game.from_motion`. Machine: {machine}. Nodes: search nodes (the
compiled search, which serves the utilitarian rows and nash-loss's first search: values
tried; bucket search: one per depth visited; cached branch and bound: sub-problems
expanded); the budgets are `Limits.dfs_node_limit` (1 000 000) and `Limits.node_limit`
(20 000) per search.

Instances: robots of radius 20 px, `d_min` = 40 px, 13 candidates at 10 px (heading +
k pi/12, k = -6..6) plus hold, FAHP-like payoffs normalised per robot. *random n*: n robots
uniform in a 50 sqrt(n) px square, >= 41 px apart, goals 400 px away in random directions.
*all-meet n*: n robots on the circle leaving 1.5 px between neighbouring disks (its radius
80.2 px for 12, 106.4 px for 16, 159.0 px for 24, 211.7 px for 32), all heading to the
centre, goals at the antipodes of a 620 px ring.
*jam 4x4*: 16 robots on a square grid 41.5 px apart (diagonal neighbours interact too).
*swap 12, horizon h*: the noise-free swap of Sim II, exactly symmetric (all-meet 12 without
jitter, one weight vector for all robots, so identical payoffs; the seed draws the weights),
compatibility from the motions continued h steps as the fahp-cgt planner checks them
(h = 4: each robot constrained with 6 others; h = 12: every pair).

{table}

Method, chosen by measurement. Earlier versions of `solve` (utilitarian rule, median /
worst; the first two: development runs, 5-10 instances, one run each; the third: this
script, 50 instances):

| version (ms) | all-meet 12 | jam 4x4 | swap 12, horizon 12 |
|---|---|---|---|
| DFS branch and bound, bitset forward checking, bound: sum of best compatible | 341 / 421 | | |
| DFS branch and bound with a (mini-)bucket-elimination bound | 0.8 / 0.9 | 9.5 / 122 | |
| + arc consistency, dominance; all ties visited | 1.04 / 1.18 | 2.30 / 3.37 | 320 / 387 * |
| final (below) | table above | table above | table above |

\\* all 50 stopped by the node budget: `exact=False`.

The "sum of best compatible" bound is far too weak on a ring where every robot's best move
collides with both neighbours' (198 000 nodes). Bucket elimination along a min-fill order is
exact on graphs of small induced width (a ring has width 2), so the search walks straight to
the optimum. The third version, with mini-buckets (split tables: a valid but loose bound)
beyond 40 000 entries and a search that never pruned a tie, stopped at its node budget in 20
of the 97 games of the exact `sim2-12` run (8 s): on rings with second neighbours (each
robot constrained with i +- 1 and i +- 2, width 4, tables of 13^5 entries) the split lost the
infeasibility too (a -inf in one mini-bucket is maxed away in another), so without an
incumbent nothing was pruned (one such game: 46 million nodes without a leaf, 347 s before
the budget existed); on dense games (every pair constrained as the robots converge) and on
exactly symmetric ones, the partial choices whose loose bound ties the incumbent, and the
rotations of every optimum, are countless.

The final version makes ties disappear: `_Quantised.code` gives each robot and strategy one
integer -- the loss in the top digits, then a base-k digit for the rank of the loss and one
for the index, robot 0 most significant -- whose sum orders joint choices exactly like the
rule's key (sum, loss vector, index tuple), so the optimum is unique and a branch that only
ties the incumbent is pruned (the product rules compare (product, code) pairs exactly). Where
bucket elimination is exact within `BUCKET_LIMIT` it is kept (a second pass over the
optimal-valued choices settles the tie-break, only if the first walk met a tie). Elsewhere: a
depth-first branch and bound along a static order (maximum cardinality search weighted by
tightness) with forward checking on bit masks, the remaining domains' best codes as bound
(consecutive levels as best compatible pairs), and a cache of every sub-problem met, keyed by
the remaining domains (the future depends on the past only through them), holding its exact
optimum or a proven lower bound. Exact `sim2-12` run now: 0 of 86 games inexact, median
1.6 ms, worst 71 ms and 7 826 nodes, the run 0.9 s. Tried and dropped on the hard `sim2-12`
games: exact bucket elimination with larger tables (13^5 entries: 27 ms for the ring above;
the dense games need 15^12); a linear-relaxation bound (root reparametrisation by max-product
LP message passing, partial forward checking, dynamic ordering): tight on rings, but 1 000 to
15 000 nodes and 50-500 ms on the dense games, whose LP gap is 15-30 % of the loss; the cache
with single levels only: up to 2.6x the nodes. MILP (HiGHS) and CP-SAT pay ~10+ ms of model
building and solver start-up per call (table below) and would need further solves for the
tie-breaks, so `fahpnav.core.game` depends on numpy and scipy only (and numba, below).

The sum searches now run compiled (`fahpnav.core.game.dfs`, numba): the cached branch and
bound above with reduction, the pair bound and a lossy sub-problem cache, on int64 sums of
losses, the tie-breaks compared as vectors instead of folded into one big integer (an open
level forced to its smallest loss makes a completion's loss vector known, so a branch that
only ties the incumbent is still cut). Same optimum and tie-breaks (brute force and the
Python searches, tests/test_game_dfs.py); the utilitarian all-meet 24 / 32 medians went from
2.42 / 3.38 ms (Python, bucket or cached search) to about 1 ms, and on the games of whole
runs the solver takes 4-7x less time ("The compiled game search", docs/benchmarks.md).

`nash-loss` costs one search unless the min-sum choice leaves every robot short of its best;
then it runs one more search per robot, each for a choice better than the best so far (and
one on products if no choice keeps any robot at its best). That happened in none of the
instances above and in 4 of 50 development 3x3 jams.
""".replace("{SECTION}", SECTION)

ALT_NOTES = """
Alternatives, `--alternatives` (needs `pip install ortools` for CP-SAT; utilitarian
objective only, values checked equal; the `solve` row includes its exact tie-breaks, the
others return just an optimum):

{table}
"""

if __name__ == "__main__":
    main()
