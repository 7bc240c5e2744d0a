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
    adjacency,
    bridges,
    central_node,
    diameter,
    eccentricities,
    hop_distances,
    is_connected,
    link_arcs,
    neighbour_rows,
)
from solvers.trees import (
    bfs_tree_mask,
    breadth_first_tree,
    link_ids,
    link_mask,
    minimum_spanning_tree_mask,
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
    indptr, heads, ids = link_arcs(n, links)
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


# --- arcs, link look-up and spanning trees ---------------------------------------------------


@settings(max_examples=100, deadline=None)
@given(graphs())
def test_link_arcs_layout_matches_brute_force(graph: Graph) -> None:
    n, links = graph
    indptr, heads, ids = link_arcs(n, links)
    assert indptr.dtype == heads.dtype == ids.dtype == np.int64
    nbr, deg = neighbour_rows(n, links)
    for u in range(n):
        # the documented order: links where u comes first, then where it comes second
        ref = [(int(b), e) for e, (a, b) in enumerate(links) if a == u]
        ref += [(int(a), e) for e, (a, b) in enumerate(links) if b == u]
        arcs = slice(indptr[u], indptr[u + 1])
        assert list(zip(heads[arcs].tolist(), ids[arcs].tolist(), strict=True)) == ref
        assert nbr[u, : deg[u]].tolist() == [h for h, _ in ref]
        assert np.all(nbr[u, deg[u] :] == -1)


@settings(max_examples=100, deadline=None)
@given(graphs(), st.data())
def test_link_ids_and_mask_match_brute_force(graph: Graph, data: st.DataObject) -> None:
    n, links = graph
    node = st.integers(0, n - 1)
    pairs = np.array(data.draw(st.lists(st.tuples(node, node), max_size=8)), dtype=np.int64)
    if len(links):  # some real links, in either orientation
        rows = data.draw(st.lists(st.integers(0, len(links) - 1), max_size=5))
        flip = data.draw(st.lists(st.booleans(), min_size=len(rows), max_size=len(rows)))
        real = np.array(
            [links[r][::-1] if f else links[r] for r, f in zip(rows, flip, strict=True)],
            dtype=np.int64,
        )
        pairs = np.concatenate([pairs.reshape(-1, 2), real.reshape(-1, 2)])
    pairs = pairs.reshape(-1, 2)
    index = {frozenset(e): k for k, e in enumerate(links.tolist())}
    ref_ids = [index.get(frozenset(p), -1) for p in pairs.tolist()]
    assert link_ids(n, links, pairs).tolist() == ref_ids
    wanted = {frozenset(p) for p in pairs.tolist()}
    got = link_mask(n, links, pairs)
    assert got.dtype == np.bool_
    assert got.tolist() == [frozenset(e) in wanted for e in links.tolist()]


@settings(max_examples=150, deadline=None)
@given(graphs(), st.data())
def test_bfs_tree_is_a_shortest_path_tree_of_the_roots_component(
    graph: Graph, data: st.DataObject
) -> None:
    n, links = graph
    root = data.draw(st.integers(0, n - 1))
    g = _nx(n, links)
    depth = nx.single_source_shortest_path_length(g, root)
    order, pred = breadth_first_tree(n, links, root)
    assert order[0] == root and sorted(order.tolist()) == sorted(depth)
    assert [depth[v] for v in order.tolist()] == sorted(depth.values())
    for v in range(n):
        if v == root or v not in depth:
            assert pred[v] < 0
        else:
            assert g.has_edge(v, int(pred[v])) and depth[int(pred[v])] == depth[v] - 1
    keep = bfs_tree_mask(n, links, root)
    assert keep.dtype == np.bool_ and keep.shape == (len(links),)
    tree = _nx(n, links[keep])
    assert tree.number_of_edges() == len(depth) - 1
    assert nx.is_tree(tree.subgraph(depth)) if len(depth) > 1 else not keep.any()
    # every node sits in the tree at its graph distance from the root: depth <= radius bound
    assert nx.single_source_shortest_path_length(tree, root) == depth


@settings(max_examples=150, deadline=None)
@given(graphs(), st.data())
def test_minimum_spanning_tree_mask_matches_networkx(graph: Graph, data: st.DataObject) -> None:
    n, links = graph
    ties = data.draw(st.booleans())  # few distinct weights: many equally good trees
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    weights = rng.integers(1, 4, len(links)) * 1.0 if ties else rng.random(len(links)) + 0.1
    keep = minimum_spanning_tree_mask(n, links, weights)
    g = _nx(n, links)
    for (a, b), w in zip(links.tolist(), weights.tolist(), strict=True):
        g[a][b]["weight"] = w
    ref = nx.minimum_spanning_tree(g)
    forest = _nx(n, links[keep])
    assert nx.is_forest(forest)
    assert forest.number_of_edges() == n - nx.number_connected_components(g)
    assert float(weights[keep].sum()) == pytest.approx(ref.size(weight="weight"), abs=1e-9)


def test_tree_helpers_reject_bad_input() -> None:
    links = np.array([[0, 1], [1, 2]])
    with pytest.raises(InvalidProblemError) as err:
        link_ids(3, links, [[0, 3]])
    assert err.value.field == "pairs"
    with pytest.raises(InvalidProblemError) as err:
        link_mask(3, links, [[0, 1, 2]])
    assert err.value.field == "pairs"
    with pytest.raises(InvalidProblemError) as err:
        breadth_first_tree(3, links, 3)
    assert err.value.field == "root"
    for weights in ([1.0, 0.0], [1.0, np.nan], [1.0]):
        with pytest.raises(InvalidProblemError) as err:
            minimum_spanning_tree_mask(3, links, weights)
        assert err.value.field == "weights"
    empty = np.zeros((0, 2), dtype=np.int64)
    assert link_ids(3, empty, [[0, 1]]).tolist() == [-1]
    assert minimum_spanning_tree_mask(3, empty, np.zeros(0)).tolist() == []
    assert bfs_tree_mask(1, empty, 0).tolist() == []
