"""The LiDAR of section 4.1 and the paper's sensor and localisation noise (section 5).

Rays every ``fov / (rays - 1)`` over [-fov/2, fov/2] of the heading (default 13 rays, pi/12
apart over [-pi/2, pi/2]). Obstacles, walls and other robots (as disks) are seen. A ray that
hits nothing within range reads ``inf``.

Noise, our reading of "3% Gaussian error in position and sensing data" (SPEC section 2):
each finite range reading is multiplied by (1 + N(0, sigma^2)); each position estimate gets
N(0, (sigma * step)^2) per axis. Decisions use the noisy values; the simulator judges
collisions on the true state. All randomness comes from an explicit ``numpy.random.Generator``.
"""

from __future__ import annotations

import functools

import numpy as np

from ..core.geometry import raycast_disks
from .world import World

__all__ = ["ray_angles", "scan", "noisy_positions"]


def ray_angles(headings, rays: int, fov: float) -> np.ndarray:
    """Absolute ray angles (N, rays) in radians, ordered from right (-fov/2) to left."""
    return np.asarray(headings, dtype=float)[:, None] + _offsets(rays, fov)[None, :]


@functools.lru_cache(maxsize=16)
def _offsets(rays: int, fov: float) -> np.ndarray:
    """The rays' angles from the heading (read-only): made once per LiDAR, not every
    decision (``linspace`` was a few percent of one robot's)."""
    rel = np.linspace(-fov / 2, fov / 2, rays) if rays > 1 else np.zeros(1)
    rel.flags.writeable = False
    return rel


def scan(world: World, positions, angles, max_range, *, others=None, radii=None,
         exclude=None, sigma: float = 0.0, rng: np.random.Generator | None = None,
         noise: np.ndarray | None = None, dirs=None) -> np.ndarray:
    """Range readings (N, R): first hit of each ray on the world or on another robot's disk.

    ``others`` (M, 2) and ``radii`` (M,) are robots seen as disks; ``exclude[i, j]`` True
    hides disk j from robot i, or ``exclude[i]`` (ints) is the one disk robot i ignores
    (itself). Readings beyond ``max_range`` (scalar or (N,)) are
    ``inf``. Noise: each finite reading is scaled by (1 + e), with ``e`` from ``noise``
    (N, R) if given (drawn by the simulator: every planner sees the same numbers), else
    drawn as N(0, sigma^2) from ``rng`` when ``sigma > 0``. ``dirs``: the angles' unit
    vectors (N, R, 2) (``core.geometry._directions``), if the caller has them.
    """
    p = np.asarray(positions, dtype=float)
    a = np.asarray(angles, dtype=float)
    reach = float(np.max(max_range)) if np.size(max_range) else np.inf
    d = world.raycast(p, a, reach, dirs)
    if others is not None and len(others):
        d = np.minimum(d, raycast_disks(p, a, np.asarray(others, float),
                                        np.asarray(radii, float), exclude, max_range=reach,
                                        dirs=dirs))
    rmax = np.asarray(max_range, dtype=float).reshape(-1, 1)  # a column: one per robot
    if len(rmax) not in (1, len(d)):
        raise ValueError(f"max_range must be a number or one per position ({len(d)}), got "
                         f"{len(rmax)}")
    d = np.where(d <= rmax, d, np.inf)
    if noise is None and sigma > 0:
        if rng is None:
            raise ValueError("noisy sensing needs an explicit numpy Generator")
        noise = rng.normal(0.0, sigma, size=d.shape)
    if noise is not None:
        d = d * (1.0 + np.asarray(noise, float)[:, :d.shape[1]])
        d = np.where(d <= rmax, np.maximum(d, 0.0), np.inf)
    return d


def noisy_positions(positions, steps, sigma: float, rng: np.random.Generator | None):
    """Position estimates: true position + N(0, (sigma * step)^2) per axis."""
    p = np.asarray(positions, dtype=float)
    if sigma <= 0:
        return p.copy()
    if rng is None:
        raise ValueError("noisy localisation needs an explicit numpy Generator")
    scale = sigma * np.asarray(steps, dtype=float).reshape(-1, 1)
    return p + rng.normal(0.0, 1.0, size=p.shape) * scale
