"""A run's current picture as an image array (the environment's ``rgb_array`` render)."""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle as CirclePatch

from .trajectories import draw_collisions, draw_markers, draw_world, robot_colors

__all__ = ["render_frame"]


def render_frame(result, size: float = 5.0, dpi: int = 80) -> np.ndarray:
    """(H, W, 3) uint8: the world, every robot at its last position (to scale, with its
    trail), its start and goal (``style`` markers) and any overlap so far, from a
    ``SimResult`` (or a run so far). No axes: the picture an agent's camera would see."""
    s = result.scenario
    x0, y0, x1, y1 = s.world.bounds
    fig = Figure(figsize=(size, size * (y1 - y0) / (x1 - x0)), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    draw_world(ax, s.world)
    ax.axis("off")
    traj = result.trajectories
    colors = robot_colors(s.n)
    for i, (r, c) in enumerate(zip(s.robots, colors, strict=True)):
        ax.plot(traj[:, i, 0], traj[:, i, 1], "-", color=c, lw=1)
        ax.add_patch(CirclePatch(traj[-1, i], r.radius, color=c, alpha=0.85))
    draw_markers(ax, s, colors)
    draw_collisions(ax, result)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
