"""The bit-parallel all-pairs BFS across batch boundaries (more than 64 sources).

``hop_distances(method="kernel")`` runs 64 sources per batch; sizes around the multiples
of 64 (63, 64, 65, 127, 128, 129) and beyond (200) check that every batch starts clean,
writes its own columns and stops at the right width. References: networkx BFS and
``method="csgraph"`` (scipy).
"""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from numpy.typing import NDArray

from solvers import _graph_kernels
from solvers.graph import UNREACHABLE, hop_distances

SIZES = [63, 64, 65, 127, 128, 129, 200]
KINDS = ["random", "path", "random_disconnected", "path_disconnected", "isolated_tail"]


def _tree_with_chords(nodes: NDArray[np.int64], rng: np.random.Generator) -> list[list[int]]:
    """A random tree on ``nodes`` plus a few chords: connected, tens of hops across."""
    k = len(nodes)
    pairs = [[int(nodes[rng.integers(0, i)]), int(nodes[i])] for i in range(1, k)]
    pairs += [[int(x) for x in rng.choice(nodes, 2, replace=False)] for _ in range(k // 8)]
    return pairs


def _graph(kind: str, n: int, rng: np.random.Generator) -> NDArray[np.int64]:
    """Undirected links of one test graph, randomly labelled, oriented and ordered."""
    nodes = np.arange(n)
    if kind == "random":
        pairs = _tree_with_chords(nodes, rng)
    elif kind == "random_disconnected":  # two components and one isolated node
        half = n // 2
        pairs = _tree_with_chords(nodes[:half], rng) + _tree_with_chords(nodes[half:-1], rng)
    elif kind == "path":  # n - 1 levels: far past 64 for the larger sizes
        pairs = [[i, i + 1] for i in range(n - 1)]
    elif kind == "path_disconnected":  # three paths
        cuts = {n // 3 - 1, 2 * n // 3}
        pairs = [[i, i + 1] for i in range(n - 1) if i not in cuts]
    else:  # "isolated_tail": a path over 70 % of the nodes, the rest isolated
        pairs = [[i, i + 1] for i in range(int(0.7 * n) - 1)]
    # the labels spread every component over several batches of 64 sources
    links = rng.permutation(n)[np.unique(np.sort(np.array(pairs), axis=1), axis=0)]
    flip = rng.random(len(links)) < 0.5
    links[flip] = links[flip][:, ::-1]
    return links[rng.permutation(len(links))]


def _networkx_hops(n: int, links: NDArray[np.int64]) -> NDArray[np.int64]:
    g = nx.Graph()
    g.add_nodes_from(range(n))
    g.add_edges_from(links.tolist())
    out = np.full((n, n), UNREACHABLE, dtype=np.int64)
    for source, lengths in nx.all_pairs_shortest_path_length(g):
        targets = np.fromiter(lengths.keys(), dtype=np.int64)
        out[source, targets] = np.fromiter(lengths.values(), dtype=np.int64)
    return out


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("n", SIZES)
def test_kernel_matches_networkx_and_csgraph_beyond_one_batch(kind: str, n: int) -> None:
    rng = np.random.default_rng(1000 * n + KINDS.index(kind))
    links = _graph(kind, n, rng)
    kernel = hop_distances(n, links, method="kernel")
    assert kernel.shape == (n, n) and kernel.dtype == np.int32
    np.testing.assert_array_equal(kernel, _networkx_hops(n, links))
    np.testing.assert_array_equal(kernel, hop_distances(n, links, method="csgraph"))
    # the case is what its name says: connected or not, and deep past 64 hops for paths
    connected = bool(np.all(kernel < UNREACHABLE))
    assert connected == (kind in ("random", "path")), kind
    if kind == "path":
        assert kernel.max() == n - 1


@pytest.mark.parametrize("n", SIZES)
def test_kernel_entry_point_matches_csgraph_on_the_padded_rows(n: int) -> None:
    # the compiled kernel itself, on the neighbour rows hop_distances builds for it
    from solvers.graph import neighbour_rows

    rng = np.random.default_rng(n)
    links = _graph("random", n, rng)
    dist = _graph_kernels.all_pairs_hops(*neighbour_rows(n, links))
    np.testing.assert_array_equal(dist, hop_distances(n, links, method="csgraph"))
    np.testing.assert_array_equal(dist, dist.T)
