"""Figures (matplotlib, Agg): trajectories in the paper's style and GIF animations.

Kept at the edge: ``import fahpnav`` never imports matplotlib; this module does.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation  # noqa: E402
from matplotlib.patches import Circle as CirclePatch  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from .world import Circle, Rect  # noqa: E402

__all__ = ["draw_world", "plot_result", "plot_results", "plot_sweep", "save_figure",
           "save_gif"]


def draw_world(ax, world) -> None:
    x0, y0, x1, y1 = world.bounds
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1.5, color="0.2"))
    for o in world.obstacles:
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
    cmap = plt.get_cmap("tab10" if s.n <= 10 else "tab20")
    colors = colors or [cmap(i % cmap.N) for i in range(s.n)]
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
    fig, axes = plt.subplots(nrows, ncols, figsize=(size * ncols, size * nrows), squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k < n:
            plot_result(ax, results[k], title=titles[k] if titles else None)
        else:
            ax.axis("off")
    fig.tight_layout()
    return fig


def plot_sweep(series, x: str, y: str, hue: str | None = None, pooled=()):
    """A sweep's ``y`` against ``x``: the mean with std error bars, one line per ``hue``
    value (``sweep_store.series`` gives the points). Non-numeric x values are categories."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    values = list(dict.fromkeys(v for _, xs, *_ in series for v in xs))
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
    for h, xs, means, stds, _ in series:
        pos = xs if numeric else [values.index(v) for v in xs]
        ax.errorbar(pos, means, yerr=stds, marker="o", capsize=4, lw=1.5,
                    label=None if hue is None else f"{hue} = {h}")
    if not numeric:
        ax.set_xticks(range(len(values)), [str(v) for v in values])
    elif len(values) <= 12:
        ax.set_xticks(values, [f"{v:g}" for v in values])
    ax.set_xlabel(x)
    ax.set_ylabel(f"{y} (mean +- std)")
    ax.set_title(f"{y} vs {x}" + (f" (pooled over {', '.join(pooled)})" if pooled else ""),
                 fontsize=10)
    if hue is not None:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def save_figure(fig, path) -> None:
    """Save atomically (temporary file, then rename) and close."""
    from .io import atomic_write

    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    plt.close(fig)


def save_gif(result, path, fps: int = 15, max_frames: int = 200) -> None:
    """Animate a run: robots to scale, their sensing range, trails; robots whose move a game
    settled in that cycle are drawn with a thick black rim and joined by thin lines."""
    from .io import atomic_write

    s = result.scenario
    traj = result.trajectories
    idx = np.unique(np.linspace(0, len(traj) - 1, min(max_frames, len(traj))).astype(int))
    fig, ax = plt.subplots(figsize=(6, 6 * (s.world.bounds[3] - s.world.bounds[1])
                                    / (s.world.bounds[2] - s.world.bounds[0]) + 0.3))
    draw_world(ax, s.world)
    cmap = plt.get_cmap("tab10" if s.n <= 10 else "tab20")
    disks, rings, trails = [], [], []
    for i, r in enumerate(s.robots):
        c = cmap(i % cmap.N)
        ax.plot(*r.goal, "^", mfc="none", mec=c, ms=8)
        disks.append(ax.add_patch(CirclePatch(r.start, r.radius, color=c, alpha=0.8)))
        rings.append(ax.add_patch(CirclePatch(r.start, r.lidar.range, fill=False, ec=c,
                                              lw=0.5, ls=":", alpha=0.5)))
        trails.append(ax.plot([], [], "-", color=c, lw=1)[0])
    title = ax.set_title("")
    games: dict[int, list[list[int]]] = {}
    for k, members in getattr(result, "game_log", []):
        games.setdefault(int(k), []).append(members)
    links = ax.plot([], [], "-", color="black", lw=0.6, alpha=0.7)[0]

    def frame(f):
        k = idx[f]
        playing = {i for g in games.get(k, []) for i in g}
        xs, ys = [], []
        for g in games.get(k, []):
            for a in g:
                for b in g:
                    if a < b:
                        xs += [traj[k, a, 0], traj[k, b, 0], np.nan]
                        ys += [traj[k, a, 1], traj[k, b, 1], np.nan]
        links.set_data(xs, ys)
        for i in range(s.n):
            disks[i].center = traj[k, i]
            disks[i].set_edgecolor("black" if i in playing else "none")
            disks[i].set_linewidth(2.0 if i in playing else 0.0)
            rings[i].center = traj[k, i]
            trails[i].set_data(traj[: k + 1, i, 0], traj[: k + 1, i, 1])
        n_games = len(games.get(k, []))
        title.set_text(f"{s.name} - {result.planner}   t = {k * s.dt:.1f} s"
                       + (f"   {n_games} game(s)" if n_games else ""))
        return disks + rings + trails + [title, links]

    anim = animation.FuncAnimation(fig, frame, frames=len(idx), blit=False)
    tmp = str(path) + ".part.gif"
    try:
        anim.save(tmp, writer=animation.PillowWriter(fps=fps))
        with open(tmp, "rb") as src, atomic_write(path, "wb") as dst:
            dst.write(src.read())
    finally:
        import os

        if os.path.exists(tmp):
            os.unlink(tmp)
        plt.close(fig)
