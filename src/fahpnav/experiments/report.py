"""The reproduction report's layout: the summary table (Markdown), report.md, a
self-contained report.html (figures embedded, captions, the best cell of each row marked),
results.json and the figures. ``fahpnav.experiments.reproduce`` computes the cells."""

from __future__ import annotations

import base64
import html
from pathlib import Path

import numpy as np

from ..io.files import atomic_write, jsonable, write_json
from .paper import PAPER, PAPER_UNIT, VARIANTS, variants
from .run import PATH_NOTE, panel_title

__all__ = ["write_report", "cell_text", "paper_text", "draw_figure", "figure_jobs"]


def _ms(values, fmt=".2f") -> str:
    """Mean +- standard deviation of the finite values; one value alone (``--seeds 1``) as
    it is: "+- 0.00" read as "no spread" where none was measured (a new user's trial)."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if not len(v):
        return "-"
    if len(v) == 1:
        return f"{v[0]:{fmt}}"
    return f"{v.mean():{fmt}} +- {v.std():{fmt}}"


def _finished(c) -> list[dict]:
    return [s for s in c["seeds"] if s["arrived"] == s["robots"]]


def cell_text(name: str, c) -> str:
    """A cell: the exact run's number (makespan / straight-line time), mean +- std over the
    seeds where every robot arrived, how many runs were clean; Sim II also in 620 px."""
    if c["status"] != "ok":
        return f"failed: {c['reason']}"
    ex, sd = c["exact"], c["seeds"]
    ok = f"{c['success']}/{c['runs']} ok" + (f", {c['collisions']} coll."
                                            if c["collisions"] else "")
    if name.startswith("sim1"):
        if ex["metric"] is None:
            return f"exact: did not arrive; {ok}"
        return (f"{ex['metric']:.2f} m, safety {ex['mean_safety_score']:.1f}; seeds "
                f"{_ms([s['metric'] for s in sd])} m; {ok}")
    done = _finished(c)
    mk = "-" if ex["makespan_ratio"] is None else f"x{ex['makespan_ratio']:.2f}"
    if ex["arrived"] == ex["robots"]:
        first = f"{ex['metric']:.2f}%"
        if "metric_620" in ex:
            first += f" [{ex['metric_620']:.2f}%]"
        first += f" ({mk})"
    else:
        first = f"exact: {ex['arrived']}/{ex['robots']} arrived"
    seeds = f"seeds {_ms([s['metric'] for s in done])}%"
    if done and "metric_620" in done[0]:
        seeds += f" [{_ms([s['metric_620'] for s in done])}%]"
    if len(done) < len(sd):
        seeds += f" ({len(done)}/{len(sd)} finished)"
    return f"{first}; {seeds}; {ok}"


def paper_text(name: str) -> str:
    p = PAPER[name]
    if "path" in p:
        return f"{p['path']} m, safety {p['safety']}"
    if "roa" in p:
        return f"{p['increase']}% (ROA {p['roa']}%, SDA {p['sda']}%)"
    return f"{p['increase']}%"


def _best(name: str, cells: dict) -> str | None:
    """The column with the least seed-mean headline number among those whose every run
    was clean (all home, no overlap), Sim II and III; None for Sim I (two preferences)."""
    if name.startswith("sim1"):
        return None
    best, arg = np.inf, None
    for label, c in cells.items():
        if c["status"] != "ok" or c["success"] < c["runs"]:
            continue
        v = [s["metric"] for s in c["seeds"]] or [c["exact"]["metric"]]
        if all(x is not None for x in v) and float(np.mean(v)) < best:
            best, arg = float(np.mean(v)), label
    return arg


def _legend(seeds: int, profile: str | None) -> str:
    prof = f" Every column under profile '{profile}'." if profile else ""
    return (
        f"Each cell: the exact run's number (makespan / straight-line time), then mean +- "
        f"std over {seeds} noise seeds (3%, common random numbers: every column sees the "
        f"same noise) where every robot arrived, then how many of the {1 + seeds} runs "
        "arrived with no collision and nobody stuck. Sim I: path length and our safety score "
        "(100 x min(1, edge clearance / 2R)); sim1-dist and sim1-safety differ only in the "
        "FAHP preference, which ORCA and HRVO do not have, so their two rows are the same "
        "runs. Sim II: mean path increase over the straight "
        f"line, and [in brackets] over {PAPER_UNIT:g} px for every robot, the paper's unit. "
        "Sim III: mean increase of each robot's path over its own path driving alone with the "
        "same planner, parameters and noise seed (Table 8). "
        "Path figures count only robots that arrived. Bold: the least mean among the "
        "columns whose every run was clean. Paper figures are single runs, quoted; ROA and "
        "SDA cannot be rebuilt from the paper. 'paper as printed' is our reading of the "
        "paper's method (docs/paper-profile.md). Sim I and Sim III layouts are ours." + prof)


def _caption(name: str, kin: str = "holonomic") -> str:
    tail = "" if kin == "holonomic" else f" {kin.capitalize()} robots (turn rate and " \
        "accelerations limited, src/fahpnav/sim/kinematics.py)."
    return _caption_of(name) + tail


def _caption_of(name: str) -> str:
    if name == "sim1":
        return ("Simulation I (Figure 5): the exact runs of RM_dist and RM_safety on our "
                "obstacle field; RM_dist is shorter, RM_safety keeps farther from obstacles.")
    return (f"{name}: each column's exact run (noise 0), true trajectories; starts are filled "
            "dots and goals hollow triangles in each robot's colour; robots to scale at a few "
            "instants; a red X marks any overlap, a black x a robot that did not arrive.")


def _tag(kin: str) -> str:
    return "" if kin == "holonomic" else f"-{kin}"


def draw_figure(job) -> tuple[str, bytes]:
    """One figure of the report, ``(stem, scenarios, results, titles)`` (a ``figure_jobs``
    entry; ``titles`` None for Sim I's two preferences on one map), as ``(stem, PNG
    bytes)``. A job for a pool: it touches no file."""
    from ..viz.trajectories import figure_png, plot_results, sim1_figure

    stem, _, results, titles = job
    if titles is None:
        return stem, figure_png(sim1_figure(results))
    return stem, figure_png(plot_results(
        results, ncols=min(4, len(results)), titles=titles, size=4.0,
        suptitle=f"{stem}: each column's exact run (noise 0)\n{PATH_NOTE}"
        + (" (the table: over each robot driving alone)" if stem.startswith("sim3") else "")))


def figure_jobs(names, cells: dict, kin: str) -> list[tuple[str, frozenset, list, list | None]]:
    """The figures of one kinematics' table, in the report's order: ``(file stem, the
    scenarios whose cells it shows, results, titles)`` (``draw_figure``'s jobs). A scenario's
    figure holds each column that ran; Sim I's map, first, both preferences of ours. Cells
    not yet in ``cells`` are left out (``reproduce`` draws a figure once its scenarios are
    all in)."""
    jobs: list[tuple[str, frozenset, list, list | None]] = []
    sim1 = []
    for name in names:
        ran = [(label, cells[name, label, kin]["result"]) for label in variants(name)
               if (name, label, kin) in cells and cells[name, label, kin]["status"] == "ok"]
        if name.startswith("sim1") and "fahp-cgt (ours)" in dict(ran):
            sim1.append((f"RM_{name.split('-')[1]}", dict(ran)["fahp-cgt (ours)"]))
        if ran:  # each panel says how its run ended (a new user's trial: they did not)
            jobs.append((f"{name}{_tag(kin)}", frozenset([name]), [r for _, r in ran],
                         [f"{label}\n{panel_title(r)}" for label, r in ran]))
    if sim1:
        jobs.insert(0, (f"sim1{_tag(kin)}", frozenset(n for n in names if
                                                       n.startswith("sim1")), sim1, None))
    return jobs


def write_report(out: Path, names, cells: dict, seeds: int, profile: str | None,
                 kinematics=("holonomic",), pool=None, drawn: dict | None = None) -> str:
    """report.md, report.html, results.json and the figures; returns the table(s): one per
    kinematics (``cells`` keyed by (scenario, column, kinematics)); results.json holds the
    first one's under each scenario's ``planners`` and every one's under ``kinematics``.
    ``drawn``: figures already drawn (file stem -> PNG bytes, ``draw_figure``'s); the others
    are drawn in ``pool`` (an executor, ``executors.make_executor``), else this process."""
    data: dict = {}
    tables: list = []
    figures: list[tuple[str, str, str]] = []  # (file stem, scenario or sim1, kinematics)
    jobs: list = []
    cols = list(VARIANTS)
    for kin in kinematics:
        rows = []
        for name in names:
            mine = {label: cells[name, label, kin] for label in variants(name)}
            planners = {k: {kk: vv for kk, vv in v.items() if kk != "result"}
                        for k, v in mine.items()}
            entry = data.setdefault(name, {"paper": PAPER[name], "planners": planners,
                                           "kinematics": {}})
            entry["kinematics"][kin] = {"planners": planners}
            rows.append((name, paper_text(name),
                         {k: cell_text(name, v) for k, v in mine.items()}, _best(name, mine)))
        tables.append((kin, rows))
        for job in figure_jobs(names, cells, kin):
            jobs.append(job)
            figures.append((job[0], job[0].removesuffix(_tag(kin)), kin))
    pngs = dict(drawn or {})
    todo = [j for j in jobs if j[0] not in pngs]
    pngs.update((map if pool is None else pool.map_unordered)(draw_figure, todo))
    for stem, _, _ in figures:
        with atomic_write(out / f"{stem}.png", "wb") as fh:
            fh.write(pngs[stem])
    legend = _legend(seeds, profile)
    text = []
    for kin, rows in tables:
        head = "| scenario | paper (quoted) | " + " | ".join(cols) + " |"
        lines = [head, "|" + "---|" * (len(cols) + 2)]
        for name, paper, texts, best in rows:
            shown = [(f"**{texts[c]}**" if c == best else texts.get(c, "n/a")) for c in cols]
            lines.append(f"| {name} | {paper} | " + " | ".join(shown) + " |")
        title = "" if len(tables) == 1 else f"### {kin.capitalize()} robots\n\n"
        text.append(title + "\n".join(lines))
    table = "\n\n".join(text)
    md = "\n".join(["# fahpnav reproduction report", "", legend, "", table, "",
                    *[f"## {f}\n\n![{f}]({f}.png)\n\n*{_caption(n, k)}*\n"
                      for f, n, k in figures]])
    with atomic_write(out / "report.md") as fh:
        fh.write(md)
    with atomic_write(out / "report.html") as fh:
        fh.write(_html(legend, tables, cols, figures, pngs))
    write_json(out / "results.json", jsonable(data))
    return table


def _html(legend, tables, cols, figures, pngs) -> str:
    th = "".join(f"<th>{html.escape(c)}</th>" for c in ["scenario", "paper (quoted)", *cols])
    parts = []
    for kin, rows in tables:
        trs = "".join(
            "<tr>" + f"<td>{html.escape(n)}</td><td>{html.escape(p)}</td>" +
            "".join(f"<td class='best'>{html.escape(cells[c])}</td>" if c == best else
                    f"<td>{html.escape(cells.get(c, 'n/a'))}</td>" for c in cols) + "</tr>"
            for n, p, cells, best in rows)
        title = "" if len(tables) == 1 else f"<h2>{html.escape(kin.capitalize())} robots</h2>"
        parts.append(f"{title}<table><tr>{th}</tr>{trs}</table>")
    imgs = "".join(
        f"<figure><img alt='{f}' src='data:image/png;base64,"
        f"{base64.b64encode(pngs[f]).decode()}'/>"
        f"<figcaption>{html.escape(_caption(n, k))}</figcaption></figure>"
        for f, n, k in figures)
    return ("<!doctype html><html><head><meta charset='utf-8'><title>fahpnav reproduction"
            "</title><style>body{font-family:sans-serif;margin:2em}table{border-collapse:"
            "collapse}td,th{border:1px solid #999;padding:4px 8px;font-size:13px}"
            "td.best{background:#dff0d8;font-weight:bold}img{max-width:100%}"
            "figcaption{font-style:italic;margin-bottom:2em}</style>"
            f"</head><body><h1>fahpnav reproduction report</h1><p>{html.escape(legend)}</p>"
            f"{''.join(parts)}{imgs}</body></html>\n")
