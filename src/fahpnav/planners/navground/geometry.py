"""The static world in the forms navground's behaviours honour: segments, discs, and disc
chains for HRVO (which ignores line obstacles)."""

from __future__ import annotations

import math

import numpy as np

from ...sim.obstacles import Circle
from ..orca import circle_polygon

__all__ = ["Geometry", "edges", "disc_chain"]


class Geometry:
    """The static world for the behaviours: segments (S, 2, 2) and discs (D, 2) + (D,) in
    world units, and the same divided by ``L`` (``*_l``)."""

    def __init__(self, segments, disc_centers, disc_radii, L: float):
        self.segments = np.asarray(segments, dtype=float).reshape(-1, 2, 2)
        self.disc_centers = np.asarray(disc_centers, dtype=float).reshape(-1, 2)
        self.disc_radii = np.asarray(disc_radii, dtype=float).reshape(-1)
        self.segments_l, self.centers_l = self.segments / L, self.disc_centers / L
        self.radii_l = self.disc_radii / L

    def near_all(self, points, reach):
        """Per point of ``points`` (P, 2): indices of the segments and of the discs whose
        nearest point lies within ``reach`` (a number or one per point)."""
        p = np.asarray(points, dtype=float)[:, None, :]
        reach = np.broadcast_to(np.asarray(reach, dtype=float), (len(p),))
        a, ab = self.segments[None, :, 0], (self.segments[:, 1] - self.segments[:, 0])[None]
        t = np.clip(np.sum((p - a) * ab, axis=2) / np.maximum(np.sum(ab * ab, axis=2),
                                                               1e-300), 0.0, 1.0)
        ds = np.linalg.norm(a + t[..., None] * ab - p, axis=2)
        dd = np.linalg.norm(self.disc_centers[None] - p, axis=2) - self.disc_radii[None]
        return ([np.flatnonzero(row <= r) for row, r in zip(ds, reach, strict=True)],
                [np.flatnonzero(row <= r) for row, r in zip(dd, reach, strict=True)])


def edges(world, circles_as_polygons: bool, circle_sides: int):
    """(obstacle edges, wall edges, circles) of ``world``; obstacle edges CCW (obstacle on
    the left), walls CCW round the bounds (free space on the left)."""
    seg = np.asarray(world.segments, dtype=float).reshape(-1, 2, 2)
    obst, walls = seg[:world.n_obstacle_segments], seg[world.n_obstacle_segments:]
    circles = [o for o in world.obstacles if isinstance(o, Circle)]
    if circles_as_polygons and circles:
        polys = [np.array(circle_polygon(c.center, c.radius, circle_sides)) for c in circles]
        obst = np.concatenate([obst] + [np.stack([p, np.roll(p, -1, 0)], 1) for p in polys])
        circles = []
    return obst, walls, circles


def disc_chain(edges: np.ndarray, side: float, radius: float, spacing: float):
    """Discs of ``radius`` covering each edge (E, 2, 2): centres every <= ``spacing`` along
    it, shifted ``sqrt(radius^2 - (spacing/2)^2)`` to the ``side`` (+1 left, -1 right) so the
    union reaches exactly to the edge midway between centres and bulges ``radius - shift``
    across it at the centres. Returns centres (K, 2) and radii (K,)."""
    if not (0 < spacing < 2 * radius):
        raise ValueError("disc_chain: need 0 < spacing < 2 radius")
    shift = math.sqrt(radius ** 2 - (spacing / 2) ** 2)
    out = []
    for a, b in edges:
        length = float(np.hypot(*(b - a)))
        if length > 0:
            u = (b - a) / length
            t = np.linspace(0.0, length, max(1, math.ceil(length / spacing)) + 1)
            out.append(a + t[:, None] * u + shift * side * np.array([-u[1], u[0]]))
    c = np.concatenate(out) if out else np.zeros((0, 2))
    return c, np.full(len(c), float(radius))
