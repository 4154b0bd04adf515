"""Animations of a run (GIF through Pillow)."""

from __future__ import annotations

import os

import numpy as np
from matplotlib import animation
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle as CirclePatch

from ..io.files import atomic_write
from .trajectories import draw_world, robot_colors

__all__ = ["save_gif"]


def save_gif(result, path, fps: int = 15, max_frames: int = 200) -> None:
    """Animate a run: robots to scale, their sensing range, trails; robots whose move a game
    settled in that cycle are drawn with a thick black rim and joined by thin lines."""
    s = result.scenario
    traj = result.trajectories
    idx = np.unique(np.linspace(0, len(traj) - 1, min(max_frames, len(traj))).astype(int))
    fig = Figure(figsize=(6, 6 * (s.world.bounds[3] - s.world.bounds[1])
                          / (s.world.bounds[2] - s.world.bounds[0]) + 0.3))
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    draw_world(ax, s.world)
    colors = robot_colors(s.n)
    disks, rings, trails = [], [], []
    for i, r in enumerate(s.robots):
        c = colors[i]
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
        if os.path.exists(tmp):
            os.unlink(tmp)
