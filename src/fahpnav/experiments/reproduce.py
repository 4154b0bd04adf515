"""The reproduction report behind ``fahpnav reproduce`` and ``make demo``.

Every paper scenario runs, in one process and one simulator, with our planner under each
arbitration rule, FAHP alone (no game) and ORCA: the exact run and ``seeds`` noise runs. The
paper's figures (single runs) are quoted beside ours. Writes report.md, a self-contained
report.html (figures embedded), results.json and the figures; returns the summary table.
"""

from __future__ import annotations

import base64
import html
from pathlib import Path

import numpy as np

from ..io.files import atomic_write, jsonable, write_json
from ..io.scenarios import load_scenario
from ..planners.registry import planner_for
from .executors import make_executor
from .progress import Bar
from .run import alone_paths, run_scenario

__all__ = ["PAPER", "reproduce", "RULE_VARIANTS"]

#: The paper's figures, quoted: Sim I path (m) and safety (section 5.1); Sim II mean increase
#: over 620 px with the ROA / SDA figures it quotes (Tables 4-6; not rebuildable); Sim III the
#: mean increase of the cooperative path over the single-robot path (Table 8).
PAPER = {
    "sim1-dist": {"path": 19.75, "safety": 87.85},
    "sim1-safety": {"path": 22.09, "safety": 97.83},
    "sim2-2": {"increase": 1.7, "roa": 3.9, "sda": 3.4},
    "sim2-4": {"increase": 3.3, "roa": 6.6, "sda": 4.7},
    "sim2-8": {"increase": 5.7, "roa": 10.8, "sda": 5.2},
    "sim2-12": {"increase": 9.36, "roa": 15.0, "sda": 8.87},
    "sim3-1": {"increase": 1.15},
    "sim3-2": {"increase": 1.63},
    "sim3-3": {"increase": 2.0},
}

#: Column label -> (planner name, rule or None).
RULE_VARIANTS = {
    "fahp-cgt (utilitarian)": ("fahp-cgt", "utilitarian"),
    "fahp-cgt (nash-bargaining)": ("fahp-cgt", "nash-bargaining"),
    "fahp-cgt (nash-loss)": ("fahp-cgt", "nash-loss"),
    "fahp (no game)": ("fahp", None),
    "orca": ("orca", None),
}


def _metric(res, alone=None) -> float:
    """The scenario's headline number: Sim II, mean increase over the straight line; Sim III,
    mean increase over each robot's FAHP-alone path; Sim I, the path length."""
    if alone is not None:
        ok = np.isfinite(alone)
        return float(np.mean(100 * (res.path_length[ok] - alone[ok]) / alone[ok]))
    return float(np.mean(res.increase_pct))


def _ms(values, fmt=".2f") -> str:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if not len(v):
        return "-"
    return f"{v.mean():{fmt}} +- {v.std():{fmt}}"


def _scenario(name, rule=None):
    s = load_scenario(name)
    if name.startswith("sim1"):
        s = s.with_(planner="fahp")
    return s if rule is None else s.with_planner(rule=rule)


def _one_run(job):
    """One run of ``reproduce``: ``(scenario, column label, k)`` with k = 0 the exact run
    and k >= 1 noise seed k - 1. Returns ``(job, result, None)``, or ``(job, None, error)``
    (a planner that fails is a cell, not a crash)."""
    name, label, k = job
    planner, rule = RULE_VARIANTS[label]
    try:
        s = _scenario(name, rule)
        res = run_scenario(s, seed=0 if k == 0 else k - 1, noise=0.0 if k == 0 else None,
                           planner=planner_for(s, planner))
    except Exception as exc:  # noqa: BLE001 - reported, the others still run
        return job, None, str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return job, res, None


def _cell(runs, alone_by_seed):
    """A table cell's numbers from its runs ``[(result, error)]`` (exact run first)."""
    for _, err in runs:
        if err is not None:
            return {"status": "failed", "reason": err}
    runs = [(r, alone_by_seed[k] if alone_by_seed else None) for k, (r, _) in enumerate(runs)]
    exact, ex_alone = runs[0]
    noisy = runs[1:]
    return {
        "status": "ok",
        "exact": exact.summary() | {"metric": _metric(exact, ex_alone)},
        "seeds": [r.summary() | {"metric": _metric(r, a)} for r, a in noisy],
        "success": sum(r.success and not r.stuck.any() for r, _ in runs),
        "runs": len(runs),
        "collisions": sum(r.summary()["collisions"] + r.summary()["obstacle_collisions"]
                          for r, _ in runs),
        "result": exact,
    }


def _cell_text(c, sim1=False) -> str:
    if c["status"] != "ok":
        return f"failed: {c['reason']}"
    ex, sd = c["exact"], c["seeds"]
    ok = f"{c['success']}/{c['runs']} ok"
    if sim1:
        return (f"{ex['mean_path_length']:.2f} m, safety {ex['mean_safety_score']:.1f}; seeds "
                f"{_ms([s['mean_path_length'] for s in sd])} m; {ok}")
    mk = "-" if ex["makespan_ratio"] is None else f"x{ex['makespan_ratio']:.2f}"
    done = [s["metric"] for s in sd if s["arrived"] == s["robots"]]
    first = (f"{ex['metric']:.2f}% ({mk})" if ex["arrived"] == ex["robots"] else
             f"exact: {ex['arrived']}/{ex['robots']} arrived")
    return (f"{first}; seeds {_ms(done)}%" + (f" ({len(done)}/{len(sd)} finished)"
                                             if len(done) < len(sd) else "") + f"; {ok}"
            + (f", {c['collisions']} coll." if c["collisions"] else ""))


def _paper_text(name) -> str:
    p = PAPER[name]
    if "path" in p:
        return f"{p['path']} m, safety {p['safety']}"
    if "roa" in p:
        return f"{p['increase']}% (ROA {p['roa']}%, SDA {p['sda']}%)"
    return f"{p['increase']}%"


def reproduce(out, seeds: int = 5, progress: bool = True, scenarios=None,
              workers: int | None = None) -> str:
    """Run the paper's scenarios; write the report; return the Markdown summary table.

    The runs go to ``workers`` processes (default: one per core; 1: this process); every
    run is seeded, so the numbers do not depend on how many."""
    from ..viz.trajectories import plot_results, save_figure, sim1_figure

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    names = list(scenarios or PAPER)
    plan = {n: (["fahp (no game)", "orca"] if n.startswith("sim1") else list(RULE_VARIANTS))
            for n in names}
    jobs = [(n, label, k) for n in names for label in plan[n] for k in range(1 + seeds)]
    bar = Bar(len(jobs), "reproduce", progress)
    alone = {}
    for name in names:  # Table 8: each robot driving alone, per noise seed
        if name.startswith("sim3"):
            s = _scenario(name)
            alone[name] = [alone_paths(s.with_(noise=0.0), 0)] + [alone_paths(s, k)
                                                                 for k in range(seeds)]
    done = {}
    with make_executor("local", workers) as pool:
        for job, res, err in pool.map_unordered(_one_run, jobs):
            done[job] = (res, err)
            bar.step(f"{job[0]} {job[1].split(' ')[0]}")
    data, rows, figures, sim1 = {}, [], [], []
    for name in names:
        cells = {label: _cell([done[(name, label, k)] for k in range(1 + seeds)],
                              alone.get(name)) for label in plan[name]}
        alone_exact = alone.get(name)
        data[name] = {"paper": PAPER[name],
                      "planners": {k: {kk: vv for kk, vv in v.items() if kk != "result"}
                                   for k, v in cells.items()}}
        if alone_exact is not None:
            data[name]["alone_path_length_exact"] = [float(x) for x in alone_exact[0]]
        is_sim1 = name.startswith("sim1")
        rows.append((name, _paper_text(name), {k: _cell_text(v, is_sim1) for k, v in
                                               cells.items()}))
        ran = [(k, v["result"]) for k, v in cells.items() if v["status"] == "ok"]
        if name.startswith("sim1") and "fahp (no game)" in dict(ran):
            sim1.append((f"RM_{name.split('-')[1]}", dict(ran)["fahp (no game)"]))
        if ran:
            fig = plot_results([r for _, r in ran], ncols=min(3, len(ran)),
                               titles=[f"{name}: {k}" for k, _ in ran], size=4.2)
            save_figure(fig, out / f"{name}.png")
            figures.append(name)
    if sim1:
        save_figure(sim1_figure(sim1), out / "sim1.png")
        figures.insert(0, "sim1")
    cols = list(RULE_VARIANTS)
    head = "| scenario | paper (quoted) | " + " | ".join(cols) + " |"
    lines = [head, "|" + "---|" * (len(cols) + 2)]
    for name, paper, cells in rows:
        lines.append(f"| {name} | {paper} | " + " | ".join(cells.get(c, "n/a") for c in cols)
                     + " |")
    table = "\n".join(lines)
    legend = (
        f"Each cell: the exact run's number (makespan / straight-line time), then mean +- std "
        f"over {seeds} noise seeds (3%), then how many of the {1 + seeds} runs arrived with no "
        "collision and nobody stuck. Sim I: path length and our safety score (100 x min(1, "
        "edge clearance / 2R)). Sim II: mean path increase over the straight line (the paper "
        "divides by 620 px). Sim III: mean increase of each robot's path over its own "
        "FAHP-alone path (the paper's Table 8). Paper figures are single runs, quoted; ROA and "
        "SDA cannot be rebuilt from the paper. Sim I, Sim III layouts are ours.")
    md = "\n".join(["# fahpnav reproduction report", "", legend, "", table, "",
                    *[f"## {n}\n\n![{n}]({n}.png)\n" for n in figures]])
    with atomic_write(out / "report.md") as fh:
        fh.write(md)
    with atomic_write(out / "report.html") as fh:
        fh.write(_html(legend, rows, cols, figures, out))
    write_json(out / "results.json", jsonable(data))
    return table


def _html(legend, rows, cols, figures, out) -> str:
    th = "".join(f"<th>{html.escape(c)}</th>" for c in ["scenario", "paper (quoted)", *cols])
    trs = "".join("<tr>" + f"<td>{html.escape(n)}</td><td>{html.escape(p)}</td>" +
                  "".join(f"<td>{html.escape(cells.get(c, 'n/a'))}</td>" for c in cols) +
                  "</tr>" for n, p, cells in rows)
    imgs = "".join(
        f"<h2>{html.escape(n)}</h2><img alt='{n}' style='max-width:100%' src='data:image/png;"
        f"base64,{base64.b64encode((out / f'{n}.png').read_bytes()).decode()}'/>"
        for n in figures)
    return ("<!doctype html><html><head><meta charset='utf-8'><title>fahpnav reproduction"
            "</title><style>body{font-family:sans-serif;margin:2em}table{border-collapse:"
            "collapse}td,th{border:1px solid #999;padding:4px 8px;font-size:13px}</style>"
            f"</head><body><h1>fahpnav reproduction report</h1><p>{html.escape(legend)}</p>"
            f"<table><tr>{th}</tr>{trs}</table>{imgs}</body></html>\n")
