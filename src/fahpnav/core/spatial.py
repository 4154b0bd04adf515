"""Neighbour queries for large scenes: which (point, thing) pairs are close enough to matter.

The geometry of ``fahpnav.world`` is exact for every pair it is given; these helpers only
decide which pairs to give it, through ``scipy.spatial.cKDTree``, so that the cost of a step
grows with the number of nearby pairs instead of (robots x robots) or (robots x obstacles).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .kernels import entry

__all__ = ["near_pairs", "query_tree", "component_labels"]


def query_tree(points) -> cKDTree:
    """A k-d tree for one query: built by sliding midpoints, without shrinking the nodes
    to their points (twice as fast to build for 14,000 points: 1.2 vs 2.6 ms). The pairs a
    query finds do not depend on the tree's shape: each pair is decided by its own
    distance, and a node pair is pruned only when its boxes, which hold its points, are
    farther apart than the radius (6,000 random queries, exact ties included: the same
    pairs and distances as the default tree). Only their order changes, and every user
    here takes minima, sums or counts per row."""
    return cKDTree(points, balanced_tree=False, compact_nodes=False)


def near_pairs(points, centers, radius, tree=None, ptree=None
               ) -> tuple[np.ndarray, np.ndarray]:
    """Index arrays ``(i, j)`` of every pair with ``|points[i] - centers[j]| <= radius``,
    sorted by ``i`` (``j`` in no particular order within one ``i``). ``tree``: a
    ``cKDTree`` of ``centers`` if the caller keeps one; ``ptree``: one of ``points``, for a
    caller that asks about the same points more than once (the same tree, the same pairs)."""
    p = np.asarray(points, float).reshape(-1, 2)
    c = np.asarray(centers, float).reshape(-1, 2)
    if not len(p) or not len(c) or not np.isfinite(radius):
        if len(p) and len(c):  # an infinite radius: every pair
            i, j = np.divmod(np.arange(len(p) * len(c)), len(c))
            return i, j
        return np.zeros(0, np.intp), np.zeros(0, np.intp)
    tree = query_tree(c) if tree is None else tree
    ptree = query_tree(p) if ptree is None else ptree
    m = ptree.sparse_distance_matrix(tree, float(radius), output_type="ndarray")
    order = np.argsort(m["i"], kind="stable")
    return m["i"][order].astype(np.intp), m["j"][order].astype(np.intp)


def component_labels(n: int, edges) -> np.ndarray:
    """(n,) the connected component of each of ``n`` nodes joined by the undirected
    ``edges`` (E, 2): numbered from 0 in the order of each component's smallest node, as
    ``scipy.sparse.csgraph.connected_components(directed=False)`` numbers them (its labels
    exactly: tests/test_spatial.py). A compiled union-find, 3.6 us a call: scipy's own search
    is fast, but building the sparse matrix it takes cost ~110 us, 4% of ``fahpnav
    reproduce`` (docs/benchmarks.md, "Compiled FAHP scoring")."""
    e = np.asarray(edges, np.intp).reshape(-1, 2)
    if len(e) and (e.min() < 0 or e.max() >= n):
        raise ValueError(f"an edge names a node outside 0..{n - 1}")
    return _labels(int(n), np.ascontiguousarray(e))


@entry
def _labels(n, e):  # pragma: no cover - compiled
    root = np.arange(n)
    for k in range(e.shape[0]):
        a, b = e[k, 0], e[k, 1]
        while root[a] != a:  # path halving
            root[a] = root[root[a]]
            a = root[a]
        while root[b] != b:
            root[b] = root[root[b]]
            b = root[b]
        if a != b:
            if a < b:
                root[b] = a
            else:
                root[a] = b
    out = np.full(n, -1)
    label = 0
    for v in range(n):
        r = v
        while root[r] != r:
            r = root[r]
        if out[r] < 0:
            out[r] = label
            label += 1
        out[v] = out[r]
    return out
