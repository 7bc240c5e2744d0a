"""Graph primitives against networkx on random and structured graphs."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from solvers import _graph_kernels
from solvers.errors import InvalidProblemError
from solvers.graph import (
    UNREACHABLE,
    _arcs,
    adjacency,
    bridges,
    central_node,
    diameter,
    eccentricities,
    hop_distances,
    is_connected,
)

Graph = tuple[int, NDArray[np.int64]]


def _orient_randomly(links: NDArray[np.int64], rng: np.random.Generator) -> NDArray[np.int64]:
    flip = rng.random(len(links)) < 0.5
    links = links.copy()
    links[flip] = links[flip][:, ::-1]
    return links[rng.permutation(len(links))]


def _family(kind: str, n: int, rng: np.random.Generator) -> NDArray[np.int64]:
    pairs: list[tuple[int, int]]
    if kind == "tree":
        pairs = [(int(rng.integers(0, i)), i) for i in range(1, n)]
    elif kind == "cycle":
        pairs = [(i, (i + 1) % n) for i in range(n)] if n >= 3 else [(0, 1)][: n - 1]
    elif kind == "complete":
        pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    elif kind == "path":
        pairs = [(i, i + 1) for i in range(n - 1)]
    else:  # gnp, possibly disconnected
        p = rng.uniform(0.0, 0.6)
        pairs = [(i, j) for i in range(n) for j in range(i + 1, n) if rng.random() < p]
    return _orient_randomly(np.array(pairs, dtype=np.int64).reshape(-1, 2), rng)


@st.composite
def graphs(draw: st.DrawFn, max_n: int = 18) -> Graph:
    kind = draw(st.sampled_from(["tree", "cycle", "complete", "path", "gnp", "gnp"]))
    n = draw(st.integers(1, max_n))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    return n, _family(kind, n, rng)


def _nx(n: int, links: NDArray[np.int64]) -> nx.Graph:
    g = nx.Graph()
    g.add_nodes_from(range(n))
    g.add_edges_from(links.tolist())
    return g


def _nx_distances(g: nx.Graph) -> NDArray[np.int64]:
    n = g.number_of_nodes()
    ref = np.full((n, n), UNREACHABLE, dtype=np.int64)
    for s, row in nx.all_pairs_shortest_path_length(g):
        for t, d in row.items():
            ref[s, t] = d
    return ref


@settings(max_examples=150, deadline=None)
@given(graphs())
def test_distances_eccentricities_diameter_match_networkx(graph: Graph) -> None:
    n, links = graph
    g = _nx(n, links)
    dist = hop_distances(n, links)
    assert dist.dtype == np.int32 and dist.shape == (n, n)
    np.testing.assert_array_equal(dist, _nx_distances(g))
    for method in ("csgraph", "kernel"):
        np.testing.assert_array_equal(hop_distances(n, links, method=method), dist)
    ecc = eccentricities(dist)
    if nx.is_connected(g):
        ref = nx.eccentricity(g)
        np.testing.assert_array_equal(ecc, [ref[i] for i in range(n)])
        assert diameter(dist) == (nx.diameter(g) if n > 1 else 0)
    else:
        assert np.all(ecc == UNREACHABLE)
        assert diameter(dist) == UNREACHABLE


@settings(max_examples=100, deadline=None)
@given(graphs(), st.data())
def test_rows_for_sources_match_full_matrix(graph: Graph, data: st.DataObject) -> None:
    n, links = graph
    sources = data.draw(st.lists(st.integers(0, n - 1), max_size=5))
    rows = hop_distances(n, links, sources=sources)
    np.testing.assert_array_equal(rows, hop_distances(n, links)[sources])


@settings(max_examples=150, deadline=None)
@given(graphs())
def test_bridges_and_connectivity_match_networkx(graph: Graph) -> None:
    n, links = graph
    g = _nx(n, links)
    ref = {frozenset(e) for e in nx.bridges(g)}
    got = bridges(n, links)
    assert got.dtype == np.bool_ and got.shape == (len(links),)
    assert got.tolist() == [frozenset(e) in ref for e in links.tolist()]
    assert is_connected(n, links) == nx.is_connected(g)


@settings(max_examples=100, deadline=None)
@given(graphs())
def test_adjacency_is_symmetric_indicator_of_links(graph: Graph) -> None:
    n, links = graph
    dense = adjacency(n, links).toarray()
    np.testing.assert_array_equal(dense, nx.to_numpy_array(_nx(n, links), nodelist=range(n)))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 6), min_size=1, max_size=12), st.data())
def test_central_node_tie_rule(ecc_list: list[int], data: st.DataObject) -> None:
    ecc = np.array(ecc_list)
    current = data.draw(st.none() | st.integers(0, len(ecc) - 1))
    minimisers = [i for i, e in enumerate(ecc_list) if e == min(ecc_list)]
    expected = current if current in minimisers else minimisers[0]
    assert central_node(ecc, current) == expected


def test_central_node_of_a_path_and_a_star() -> None:
    path = np.array([[i, i + 1] for i in range(6)])  # 7 nodes, centre 3
    assert central_node(eccentricities(hop_distances(7, path))) == 3
    star = np.array([[0, i] for i in range(1, 6)])
    assert central_node(eccentricities(hop_distances(6, star)), current=4) == 0


def test_small_cases() -> None:
    empty = np.zeros((0, 2), dtype=np.int64)
    assert hop_distances(1, empty).tolist() == [[0]]
    assert diameter(hop_distances(1, empty)) == 0
    assert is_connected(1, empty) and not is_connected(2, empty)
    assert diameter(hop_distances(2, empty)) == UNREACHABLE
    assert diameter(hop_distances(2, [[1, 0]])) == 1
    assert bridges(2, [[1, 0]]).tolist() == [True]
    assert bridges(3, empty).tolist() == []


@settings(max_examples=30, deadline=None)
@given(graphs(max_n=10))
def test_bridge_kernel_as_plain_python_matches(graph: Graph) -> None:
    # the code path used when numba is not installed
    n, links = graph
    kernel = getattr(_graph_kernels.bridge_mask, "py_func", _graph_kernels.bridge_mask)
    indptr, heads, ids, _ = _arcs(n, links)
    np.testing.assert_array_equal(kernel(indptr, heads, ids, len(links)), bridges(n, links))


def test_bridges_on_long_path_and_cycle_need_no_recursion() -> None:
    n = 20_000
    path = np.stack([np.arange(n - 1), np.arange(1, n)], axis=1)
    assert bridges(n, path).all()
    cycle = np.vstack([path, [[n - 1, 0]]])
    assert not bridges(n, cycle).any()


@pytest.mark.parametrize(
    ("n", "links", "field"),
    [
        (-1, [[0, 1]], "n"),
        (3, [[0, 3]], "links"),
        (3, [[0, 1, 2]], "links"),
        (3, [[0.5, 1.0]], "links"),
        (3, [[1, 1]], "links"),
    ],
)
def test_invalid_input_is_rejected(n: int, links: list[list[float]], field: str) -> None:
    with pytest.raises(InvalidProblemError) as err:
        adjacency(n, links)
    assert err.value.field == field


def test_central_node_of_nothing_is_rejected() -> None:
    with pytest.raises(InvalidProblemError):
        central_node(np.zeros(0, dtype=np.int32))
    with pytest.raises(InvalidProblemError):
        central_node(np.zeros(3, dtype=np.int32), current=5)
