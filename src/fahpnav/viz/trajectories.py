"""Trajectory figures in the paper's style (matplotlib's object-oriented ``Figure``: no
pyplot state, no backend chosen on import, so a notebook keeps its own).

Kept at the edge: ``import fahpnav`` never imports matplotlib; this module does.
"""

from __future__ import annotations

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle as CirclePatch
from matplotlib.patches import Patch, Rectangle
from matplotlib.patches import Polygon as PolygonPatch

from ..io.files import atomic_write
from ..sim.obstacles import Circle, Rect

__all__ = ["draw_world", "plot_result", "plot_results", "save_figure", "blank_figure",
           "sim1_figure", "robot_colors"]


def robot_colors(n: int) -> list:
    """One colour per robot (tab10 up to 10 robots, then tab20), cycling."""
    cmap = matplotlib.colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


def draw_world(ax, world) -> None:
    x0, y0, x1, y1 = world.bounds
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1.5, color="0.2"))
    for o in world.obstacles:
        p: Patch
        if isinstance(o, Circle):
            p = CirclePatch(o.center, o.radius)
        elif isinstance(o, Rect):
            p = Rectangle(o.min, o.max[0] - o.min[0], o.max[1] - o.min[1])
        else:
            p = PolygonPatch(np.array(o.vertices), closed=True)
        p.set_facecolor("0.55")
        p.set_edgecolor("0.25")
        ax.add_patch(p)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")


def plot_result(ax, result, *, snapshots: int = 4, label: str | None = None,
                colors=None, title: str | None = None) -> None:
    """Trajectories, starts (filled) and goals (open triangles), robots to scale at a few
    instants, and any collision marked with a red cross."""
    s = result.scenario
    draw_world(ax, s.world)
    traj = result.trajectories
    colors = colors or robot_colors(s.n)
    times = np.linspace(0, len(traj) - 1, snapshots + 2).astype(int)[1:-1]
    for i, r in enumerate(s.robots):
        c = colors[i]
        ax.plot(traj[:, i, 0], traj[:, i, 1], "-", color=c, lw=1.4,
                label=label if (label and i == 0) else None)
        ax.plot(*r.start, "o", color=c, ms=6)
        ax.plot(*r.goal, "^", mfc="none", mec=c, ms=9, mew=1.5)
        for k in times:
            ax.add_patch(CirclePatch(traj[k, i], r.radius, fill=False, ec=c, lw=0.8,
                                     alpha=0.6))
    for ev in result.collisions + result.obstacle_collisions:
        k = min(int(round(ev["t"] / s.dt)), len(traj) - 1)
        ids = ev.get("robots", [ev.get("robot")])
        for i in ids:
            ax.plot(*traj[k, i], "x", color="red", ms=10, mew=2)
    ax.set_title(title or f"{s.name} - {result.planner}", fontsize=10)


def plot_results(results, titles=None, ncols=None, size=4.5):
    """Side-by-side panels, one per result; returns the figure."""
    n = len(results)
    ncols = ncols or min(n, 3)
    nrows = int(np.ceil(n / ncols))
    fig = Figure(figsize=(size * ncols, size * nrows))
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k < n:
            plot_result(ax, results[k], title=titles[k] if titles else None)
        else:
            ax.axis("off")
    fig.tight_layout()
    return fig


def save_figure(fig, path) -> None:
    """Save as PNG atomically (temporary file, then rename)."""
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)


def blank_figure(text: str) -> Figure:
    """A small figure that only says ``text`` (where there is nothing to draw)."""
    fig = Figure(figsize=(5, 2))
    ax = fig.subplots()
    ax.axis("off")
    ax.text(0.5, 0.5, text, ha="center", va="center")
    return fig


def sim1_figure(results) -> Figure:
    """The paper's Figure 5: both preferences' exact paths on one map; ``results``:
    (label, SimResult) pairs."""
    fig = Figure(figsize=(7, 5))
    ax = fig.subplots()
    draw_world(ax, results[0][1].scenario.world)
    for (label, res), color in zip(results, ("tab:blue", "tab:red"), strict=False):
        tr = res.trajectories[:, 0]
        ax.plot(tr[:, 0], tr[:, 1], "-", color=color, lw=2,
                label=f"{label}: {res.path_length[0]:.2f} m, safety {res.safety[0]:.1f}")
    r = results[0][1].scenario.robots[0]
    ax.plot(*r.start, "ko", ms=7)
    ax.plot(*r.goal, "k^", mfc="none", ms=10, mew=2)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title("Simulation I: FAHP paths under the two preferences (exact run)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return fig
