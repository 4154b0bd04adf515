"""The targets table of ``docs/benchmarks.md`` (issues #11 and #14): each target, what this
run measured for it, and whether it is met. Pure functions of ``run.py``'s rows and texts."""

from __future__ import annotations

from common import markdown_table

__all__ = ["summary_text", "linear_rows", "game_median", "SCENES", "TARGETS_HEADING"]

SCENES = ("random-swap", "warehouse")
#: The issues' targets (#11, #14), quoted in the summary.
TARGET_GAME_MS, TARGET_REPRODUCE_S = 5.0, 10.0
TARGET_RATIO, TARGET_DEMO_S = 6.0, 60.0
TARGET_DECISION_US = 20.0
#: "Total cost linear to 5,000" (#14), read as: fahp-cgt's whole-run cost per robot-step at
#: the largest N within this factor of its cost at 1,000 robots, the same scene kind. 1.10
#: is this machine's run-to-run spread of one cell (docs/benchmarks.md: the same run cost
#: 115 and 123 us per robot-step); ORCA's own growth is shown beside it.
LINEAR_TOL = 1.10
TARGETS_HEADING = "## Targets (issues #11, #14)"


def game_median(text: str, instance: str, rule: str = "utilitarian") -> float | None:
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) > 3 and cells[0] == instance and cells[2] == rule:
            return float(cells[3])
    return None


def summary_text(whole, game_text, repro, demo, fahp=None, batch=None) -> str:
    """The targets table; ``fahp``, ``batch``: ``run.py``'s decision tables' rows (the
    decision target is the alone one; the batch figure is shown beside it)."""
    rows = []
    by = {(r["scene"], r["N"], r["planner"]): r for r in whole}
    for kind in SCENES:
        ns = sorted({r["N"] for r in whole if r["scene"] == kind})
        for n in ns:
            o, c = by.get((kind, n, "fahp-cgt")), by.get((kind, n, "orca"))
            if not o:
                continue
            need = 100.0 if n <= 200 else 99.5
            part = bool(o.get("partial")) or bool(c and c.get("partial"))
            if o.get("partial"):  # a run stopped at the budget: arrivals unknown, not 0
                measured = (f"not finished within the budget ({o['cycles']:,} cycles run; a "
                            "stopped run's arrivals and collisions are not recorded)")
            else:
                measured = (f"{o['arrived %']:.1f}% arrived, {o['collisions']} colliding "
                            f"pairs, {o['obstacle hits']} obstacle hits")
            rows.append({"target": f"{kind} N = {n:,}: arrived >= {need:g}%, 0 collisions",
                         "measured": measured,
                         "met": "no" if o.get("partial") else "yes" if o["arrived %"] >= need
                         and not o["collisions"] and not o["obstacle hits"] else "no"})
            if c and o["increase % (arrived)"] is not None and c["increase % (arrived)"]:
                ratio = o["increase % (arrived)"] / c["increase % (arrived)"]
                rows.append({"target": f"{kind} N = {n:,}: path increase <= 1.5 x ORCA's",
                             "measured": f"{o['increase % (arrived)']:.2f}% vs ORCA "
                                         f"{c['increase % (arrived)']:.2f}% (x{ratio:.2f})",
                             "met": "yes" if ratio <= 1.5 else "no"})
            if c and o["makespan s"] is not None:
                cm = c["makespan s"]
                rows.append({"target": f"{kind} N = {n:,}: makespan <= ORCA's",
                             "measured": f"{o['makespan s']:.1f} s vs ORCA "
                                         + ("never all home" if cm is None else f"{cm:.1f} s"),
                             "met": "yes" if cm is None or o["makespan s"] <= cm else "no"})
            if n >= 1000 and o["ours/ORCA"]:
                # issue #14: our whole run against ORCA's do_step (its plan calls alone),
                # the stricter reading; beside it the ratio of the two whole runs
                core = c["planner us/robot-step"] if c else None
                strict = o["us/robot-step"] / core if core else None
                met = "yes" if strict is not None and strict <= TARGET_RATIO else "no"
                rows.append({"target": f"{kind} N = {n:,}: whole run <= {TARGET_RATIO:g} x "
                                       f"ORCA's do_step per robot-step",
                             "measured": f"{o['us/robot-step']:,.0f} us vs ORCA's do_step "
                                         + (f"{core:,.1f} us (x{strict:.1f}); whole runs "
                                            if strict is not None else "unknown; whole runs ")
                                         + f"x{o['ours/ORCA']:.1f}"
                                         + (" over the cycles run (partial)" if part else ""),
                             "met": f"{met}, partial" if part else met})
    rows += linear_rows(whole)
    for robots in (12, 24, 32):
        am = game_median(game_text or "", f"all-meet {robots}")
        if am is not None:
            rows.append({"target": f"{robots}-robot all-meet game median <= "
                                   f"{TARGET_GAME_MS:g} ms",
                         "measured": f"{am:.2f} ms",
                         "met": "yes" if am <= TARGET_GAME_MS else "no"})
    for label, r, target in (("`fahpnav reproduce --seeds 1`", repro, TARGET_REPRODUCE_S),
                             ("`make demo` (`fahpnav demo --seeds 3`)", demo, TARGET_DEMO_S)):
        if r:
            rows.append({"target": f"{label} <= {target:g} s",
                         "measured": f"{r['wall_s']:.1f} s" + ("" if r["ok"] else " (failed)"),
                         "met": "yes" if r["ok"] and r["wall_s"] <= target else "no"})
    if fahp:
        # held in place and driving a whole trip alone: the target holds for both
        us = [r["us/robot-step"] for r in fahp] + [r["trip median us"] for r in fahp
                                                   if r.get("trip median us") is not None]
        big = max(batch or [], key=lambda r: (r["robots"], r["us per robot"]), default=None)
        per = ([r["us per robot"] for r in batch if r["robots"] == big["robots"]]
               if big else [])
        rows.append({"target": f"one robot's decision alone <= {TARGET_DECISION_US:g} us",
                     "measured": f"{min(us):.0f}-{max(us):.0f} us (the scenes and planners of "
                                 f"\"FAHP decision cost\", held in place and over a whole "
                                 f"trip)"
                                 + (f"; {min(per):.1f}-{max(per):.1f} us per robot when one "
                                    f"call decides for {big['robots']:,} robots that do not "
                                    f"meet (the call's fixed cost shared)" if big else ""),
                     "met": "yes" if max(us) <= TARGET_DECISION_US else "no"})
    return markdown_table(("target", "measured", "met"), rows)


def linear_rows(whole) -> list[dict]:
    """Per scene kind with a run beyond 1,000 robots: fahp-cgt's cost per robot-step at
    the largest N over its cost at 1,000 (``LINEAR_TOL``), ORCA's growth beside it."""
    rows = []
    by = {(r["scene"], r["N"], r["planner"]): r for r in whole}
    for kind in SCENES:
        big = max((r["N"] for r in whole if r["scene"] == kind and r["N"] > 1000), default=0)
        base = by.get((kind, 1000, "fahp-cgt"))
        top = by.get((kind, big, "fahp-cgt"))
        if not (base and top and base["us/robot-step"] and top["us/robot-step"]):
            continue
        g = top["us/robot-step"] / base["us/robot-step"]
        oa, ob = by.get((kind, 1000, "orca")), by.get((kind, big, "orca"))
        orca = (f"; ORCA x{ob['us/robot-step'] / oa['us/robot-step']:.2f}"
                if oa and ob and oa["us/robot-step"] and ob["us/robot-step"] else "")
        part = bool(top.get("partial") or base.get("partial"))
        # the key names no N: a run to another largest N replaces the row, not adds one
        rows.append({"target": f"{kind}: whole-run cost linear in N (per robot-step at the "
                               f"largest N within x{LINEAR_TOL:g} of N = 1,000)",
                     "measured": f"to {big:,} robots: x{g:.2f} per robot-step "
                                 f"({base['us/robot-step']:,.0f} -> "
                                 f"{top['us/robot-step']:,.0f} us){orca}"
                                 + (" (partial)" if part else ""),
                     "met": "no" if part or g > LINEAR_TOL else "yes"})
    return rows
