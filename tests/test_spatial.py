"""fahpnav.core.spatial's connected components against scipy's, the reference."""

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from fahpnav.core.spatial import component_labels


def scipy_labels(n, edges):
    e = np.asarray(edges, int).reshape(-1, 2)
    graph = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)[1]


def test_labels_are_scipys_on_random_graphs():
    # scipy numbers components by their smallest node; so must we, label for label
    rng = np.random.default_rng(7)
    for _ in range(500):
        n = int(rng.integers(1, 80))
        edges = rng.integers(0, n, (int(rng.integers(0, 2 * n)), 2))
        np.testing.assert_array_equal(component_labels(n, edges), scipy_labels(n, edges))


def test_a_chain_joins_and_numbering_follows_the_smallest_node():
    # 4-1-3 is one component whose smallest node is 1; 0 alone, 2 alone
    np.testing.assert_array_equal(component_labels(5, [[4, 1], [3, 4]]), [0, 1, 2, 1, 1])
    np.testing.assert_array_equal(component_labels(3, np.zeros((0, 2), int)), [0, 1, 2])
    assert component_labels(0, np.zeros((0, 2), int)).shape == (0,)


def test_an_edge_outside_the_nodes_is_refused():
    with pytest.raises(ValueError, match="outside"):
        component_labels(3, [[0, 3]])
