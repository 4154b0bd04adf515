"""Geometry of the route layer: inflated obstacle corners and the bitangent test.

Pure numpy; obstacles are duck-typed (``center``/``radius``, ``vertices`` or ``min``/``max``).
"""

from __future__ import annotations

import math

import numpy as np

#: Largest boundary turn one vertex covers: a corner turning by phi gets ceil(phi / MAX_ARC)
#: vertices at most 1 / cos(MAX_ARC / 2) - 1 = 8.2 % beyond rho; a rect gets 8, a circle 8.
MAX_ARC = math.pi / 4
#: The bitangent test allows TANGENT_TOL on unit cross products (collinear vertices connect).
TANGENT_TOL = 1e-9


def cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def seg_dist(p, a, b):
    """(M,) distance from points p to segments a -> b, all (M, 2) (a == b allowed)."""
    ab, ap = b - a, p - a
    den = (ab * ab).sum(-1)
    t = np.clip(np.divide((ap * ab).sum(-1), den, out=np.zeros(len(p)), where=den > 0), 0, 1)
    return np.hypot(*(ap - t[:, None] * ab).T)


def ramp(n):
    """For counts n (M,): each item's row, each row's first item, t in [0, 1] along it."""
    row = np.repeat(np.arange(len(n)), n)
    first = np.cumsum(n) - n
    k = np.arange(int(n.sum())) - np.repeat(first, n)
    return row, first, k / np.repeat(np.maximum(n - 1, 1), n)


def arc(center, offset: float, a0: float, phi: float):
    """Polygon circumscribed about an arc (radius ``offset``, from ``a0`` turning ``phi``):
    vertices (k, 2), boundary directions away from each (k, 2, 2)."""
    k = max(1, math.ceil(phi / MAX_ARC - 1e-9))
    half = phi / (2 * k)
    mid = a0 + (2 * np.arange(k) + 1) * half           # vertex directions
    lo, hi = mid - half, mid + half                    # tangent points either side
    pts = np.asarray(center, float) + (offset / math.cos(half)) * np.column_stack(
        [np.cos(mid), np.sin(mid)])
    # away from the vertex: back along the CCW tangent (-sin a, cos a) at lo, on at hi
    return pts, np.stack([np.column_stack([np.sin(lo), -np.cos(lo)]),
                          np.column_stack([-np.sin(hi), np.cos(hi)])], axis=1)


def outline(o):
    """A duck-typed obstacle: ('circle', centre, radius) or ('poly', CCW vertices, None)."""
    if hasattr(o, "radius") and hasattr(o, "center"):
        return "circle", np.asarray(o.center, float), float(o.radius)
    if hasattr(o, "vertices"):
        v = np.asarray(o.vertices, float)
    else:
        (x0, y0), (x1, y1) = o.min, o.max
        v = np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], float)
    return "poly", v[::-1] if cross(v, np.roll(v, -1, axis=0)).sum() < 0 else v, None


def inflated_corners(obstacles, rho: float):
    """Vertex candidates (V, 2) and boundary directions (V, 2, 2) of ``obstacles`` inflated
    by ``rho``: around a whole circle, at a polygon's convex corners (routes bend there)."""
    pts, dirs = [np.zeros((0, 2))], [np.zeros((0, 2, 2))]
    for o in obstacles:
        kind, v, r = outline(o)
        if kind == "circle":
            arcs = [arc(v, r + rho, 0.0, 2 * math.pi)]
        else:
            e = np.roll(v, -1, axis=0) - v                       # edge i: v[i] -> v[i+1]
            n = np.column_stack([e[:, 1], -e[:, 0]]) / np.hypot(*e.T)[:, None]  # outward
            n_in = np.roll(n, 1, axis=0)                         # normal of the edge into i
            arcs = [arc(v[j], rho, math.atan2(n_in[j, 1], n_in[j, 0]),
                         math.atan2(cross(n_in[j], n[j]), float(n_in[j] @ n[j])))
                    for j in np.flatnonzero(cross(np.roll(e, 1, axis=0), e) > 0)]
        pts += [a[0] for a in arcs]
        dirs += [a[1] for a in arcs]
    return np.concatenate(pts), np.concatenate(dirs)


def tangent(dirs, d):
    """(M,) bool: the line through a vertex along ``d`` keeps both boundary directions on
    one side (a shortest route is tangent at the vertices it bends round)."""
    du = d / np.maximum(np.hypot(*d.T), 1e-300)[:, None]
    return cross(du, dirs[:, 0]) * cross(du, dirs[:, 1]) >= -TANGENT_TOL
