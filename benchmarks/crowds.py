"""The crowd targets of issue #11 (``make bench`` runs it; ``python benchmarks/crowds.py``):
circles of 16, 24 and 32 robots, four robots through a doorway, four through a corridor one
robot wide, a goal behind a U-shaped pocket, and the crowd test tier's random-swap and
warehouse scenes (50 robots, seeds 0-2). fahp-cgt, ORCA (pyrvo) and navground's HRVO on the
same files, each run whole and in a subprocess of its own (``common.run_cell``).

Writes the generated part of ``docs/crowds.md`` (between its ``crowds:begin`` and
``crowds:end`` markers; the narrative around them is written by hand). ``--quick``: a smoke
run of two scenes, docs left alone. No test asserts a timing.
"""

from __future__ import annotations

import argparse
import datetime
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from common import fmt, machine, markdown_table, mean, median, run_cell, say  # noqa: E402

from fahpnav.io.files import atomic_write  # noqa: E402

DOC = HERE.parent / "docs" / "crowds.md"
BEGIN, END = "<!-- crowds:begin -->", "<!-- crowds:end -->"
PLANNERS = ("fahp-cgt", "orca", "hrvo")
#: (kind, N, seeds, target text, the check on fahp-cgt's row and ORCA's)
CASES = (
    ("circle", 16, (0,), "all arrive; makespan <= 1.5 x straight", "circle"),
    ("circle", 24, (0,), "all arrive; increase <= 15%; makespan <= 1.5 x", "circle24"),
    ("circle", 32, (0,), "all arrive; makespan <= 1.5 x straight", "circle"),
    ("doorway", 4, (0, 1, 2), "increase <= 5%", "doorway"),
    ("corridor", 4, (0, 1, 2), "all arrive; makespan <= ORCA's", "corridor"),
    ("pocket", 1, (0,), "the robot goes around (arrives)", "arrive"),
    ("random-swap", 50, (0, 1, 2), "all arrive, 0 collisions", "arrive"),
    ("warehouse", 50, (0, 1, 2), "all arrive, 0 collisions", "arrive"),
)
QUICK = (("circle", 8, (0,), "all arrive", "arrive"), ("pocket", 1, (0,), "arrives", "arrive"))
COLUMNS = ("scene", "planner", "runs", "arrived", "stuck", "collisions", "obstacle hits",
           "increase % (arrived)", "makespan / straight", "us/robot-step", "note")


def row(kind, n, planner, cells) -> dict:
    done = [c["done"] or {} for c in cells]
    partial = sum(c["stopped"] for c in cells)
    out = {"scene": f"{kind} {n}" if kind != "pocket" else kind, "planner": planner,
            "runs": len(cells), "n": n,
            "arrived": f"{sum(d.get('arrived', 0) for d in done)}/{n * len(cells)}",
            "all": all(d.get("arrived", 0) == n for d in done) and not partial,
            "stuck": sum(d.get("stuck", 0) for d in done),
            "collisions": sum(d.get("collisions", 0) for d in done),
            "obstacle hits": sum(d.get("obstacle_collisions", 0) for d in done),
            "increase % (arrived)": mean([d.get("increase") for d in done]),
            "mk": max([d["makespan_ratio"] for d in done if d.get("makespan_ratio")],
                      default=None),
            "makespan": max([d["makespan"] for d in done if d.get("makespan")], default=None),
            "us/robot-step": median([c["us"] for c in cells]),
            "note": f"{partial} run(s) stopped at the budget" if partial else None}
    out["makespan / straight"] = None if out["mk"] is None else f"{out['mk']:.2f}"
    return out


def met(check: str, ours: dict, orca: dict | None) -> bool:
    safe = ours["all"] and not ours["collisions"] and not ours["obstacle hits"]
    mk = ours["mk"]
    if check == "circle":
        return safe and mk is not None and mk <= 1.5
    if check == "circle24":
        inc = ours["increase % (arrived)"]
        return safe and mk is not None and mk <= 1.5 and inc is not None and inc <= 15.0
    if check == "doorway":
        inc = ours["increase % (arrived)"]
        return safe and inc is not None and inc <= 5.0
    if check == "corridor":
        other = orca["makespan"] if orca and orca["all"] else None
        return safe and (other is None or (ours["makespan"] or 1e9) <= other)
    return safe


def bench(cases, budget: float) -> tuple[list[dict], list[dict]]:
    rows, targets = [], []
    for kind, n, seeds, text, check in cases:
        by = {}
        for planner in PLANNERS:
            cells = []
            for seed in seeds:
                say(f"crowds: {kind} {n} seed {seed} {planner} ...")
                c = run_cell({"scene": kind, "n": n, "seed": seed, "planner": planner}, budget)
                d = c["done"] or {}
                say(f"  arrived {d.get('arrived', '?')}/{n}, {fmt(c['us'])} us/robot-step")
                cells.append(c)
            by[planner] = row(kind, n, planner, cells)
            rows.append(by[planner])
        ours = by["fahp-cgt"]
        targets.append({"scene": ours["scene"], "target": text,
                        "fahp-cgt": _brief(ours), "orca": _brief(by["orca"]),
                        "hrvo": _brief(by["hrvo"]),
                        "met": "yes" if met(check, ours, by["orca"]) else "no"})
    return rows, targets


def _brief(r: dict) -> str:
    inc, mk = r["increase % (arrived)"], r["mk"]
    parts = [f"{r['arrived']} arrived"]
    if r["collisions"] or r["obstacle hits"]:
        parts.append(f"{r['collisions']} + {r['obstacle hits']} overlaps")
    if inc is not None:
        parts.append(f"{inc:.1f}%")
    if mk is not None:
        parts.append(f"{mk:.2f}x")
    return ", ".join(parts)


def render(m: dict, rows, targets, budget) -> str:
    return "\n".join([
        BEGIN,
        f"Generated by `python benchmarks/crowds.py` (part of `make bench`) on "
        f"{datetime.date.today().isoformat()}; {m['cpu']}, {m['cores']} cores, Python "
        f"{m['python']}. Scenes from `fahpnav generate` (kind and N), noise 3% (the files' "
        f"default), the scene's seed = the noise seed; each run whole (start to the last "
        f"arrival, stuck robot or the time limit), at most {budget:g} s. *increase*: mean "
        f"path increase over the straight line of the robots that arrived, mean over the "
        f"runs; *x*: the worst run's makespan over the straight-line time at full speed "
        f"(runs where every robot arrived); *overlaps*: colliding pairs + obstacle hits.", "",
        "### Targets", "", markdown_table(("scene", "target", "fahp-cgt", "orca", "hrvo",
                                           "met"), targets), "",
        "### Every run", "", markdown_table(COLUMNS, rows), END])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a smoke run, docs untouched")
    ap.add_argument("--budget", type=float, default=1800.0,
                    help="seconds per run before it is stopped (default 1800)")
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args(argv)
    m = machine()
    rows, targets = bench(QUICK if args.quick else CASES, args.budget)
    text = render(m, rows, targets, args.budget)
    print(text)
    if args.quick or args.no_write:
        return 0
    doc = DOC.read_text() if DOC.exists() else f"# Crowds\n\n{BEGIN}\n{END}\n"
    if BEGIN not in doc or END not in doc:
        raise SystemExit(f"crowds.py: error: {DOC} has no {BEGIN} ... {END} section")
    head, rest = doc.split(BEGIN, 1)
    with atomic_write(DOC) as fh:
        fh.write(head + text + rest.split(END, 1)[1])
    say(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
