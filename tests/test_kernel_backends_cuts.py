"""The covering separation's two shrink backends: identical sets, minimal and separating.

The numba kernels of :mod:`solvers.methods.covering_cuts` are held to the numpy path
(same bounded distances, same cut sets in the same order), and both to networkx.
"""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from solvers import InvalidProblemError, _graph_kernels
from solvers.decide import COMMON_OPTIONS, scored_context
from solvers.examples import random_problem
from solvers.graph import hop_distances, link_arcs
from solvers.methods.covering_cuts import (
    _diameter_cuts,
    _Instance,
    _Rows,
    minimal_cuts,
    violated_pairs,
)
from solvers.methods.cut_shrinking import _bounded_bfs, _bounded_bfs_numpy
from solvers.methods.mst import spanning_tree_mask

Int = NDArray[np.int64]
Mask = NDArray[np.bool_]

pytestmark = pytest.mark.skipif(not _graph_kernels.NUMBA_AVAILABLE, reason="needs numba")


@st.composite
def cases(draw: st.DrawFn) -> tuple[int, Int, Mask, int, Int]:
    """A graph (any, possibly disconnected), a keep-set, a bound and a re-adding order."""
    n = draw(st.integers(2, 14))
    every = list(itertools.combinations(range(n), 2))
    chosen = draw(st.lists(st.sampled_from(every), min_size=1, max_size=40, unique=True))
    links = np.array(sorted(chosen), dtype=np.int64)
    keep = np.array(draw(st.lists(st.booleans(), min_size=len(links), max_size=len(links))))
    bound = draw(st.integers(1, 5))
    order = np.array(draw(st.permutations(np.flatnonzero(~keep).tolist())), dtype=np.int64)
    return n, links, keep, bound, order.reshape(-1)


def _graph(n: int, links: Int) -> nx.Graph:
    g = nx.Graph([tuple(e) for e in links.tolist()])
    g.add_nodes_from(range(n))
    return g


def _far(n: int, links: Int, s: int, t: int, bound: int) -> bool:
    g = _graph(n, links)
    return not nx.has_path(g, s, t) or nx.shortest_path_length(g, s, t) > bound


def _far_pairs(n: int, links: Int, bound: int) -> Int:
    dist = dict(nx.all_pairs_shortest_path_length(_graph(n, links)))
    far = [(s, t) for s, t in itertools.combinations(range(n), 2) if dist[s].get(t, n) > bound]
    return np.array(far, dtype=np.int64).reshape(-1, 2)


def _both(n: int, links: Int, keep: Mask, pairs: Int, bound: int, order: Int | None) -> list[Int]:
    fast = minimal_cuts(n, links, keep, pairs, bound, order, backend="numba")
    slow = minimal_cuts(n, links, keep, pairs, bound, order, backend="numpy")
    assert len(fast) == len(slow) == len(pairs)
    for a, b in zip(fast, slow, strict=True):
        assert a.dtype == b.dtype == np.int64
        assert np.array_equal(a, b)  # same links, in the same order
    return slow


@settings(max_examples=150, deadline=None)
@given(case=cases(), src=st.integers(0, 13))
def test_bounded_bfs_backends_match_networkx(
    case: tuple[int, Int, Mask, int, Int], src: int
) -> None:
    n, links, keep, bound, _ = case
    src %= n
    indptr, heads, arc_link = link_arcs(n, links)
    fast = np.empty(n, dtype=np.int64)
    _bounded_bfs(indptr, heads, arc_link, keep, src, bound, fast, np.empty(n, dtype=np.int64))
    slow = _bounded_bfs_numpy(indptr, heads, arc_link, keep, src, bound)
    hops = nx.single_source_shortest_path_length(_graph(n, links[keep]), src)
    exact = np.array([min(hops.get(v, bound + 1), bound + 1) for v in range(n)])
    assert np.array_equal(fast, exact)
    assert np.array_equal(slow, exact)


@settings(max_examples=200, deadline=None)
@given(case=cases())
def test_backends_agree_and_cuts_are_minimal_separating(
    case: tuple[int, Int, Mask, int, Int],
) -> None:
    n, links, keep, bound, order = case
    pairs = _far_pairs(n, links[keep], bound)
    cuts = _both(n, links, keep, pairs, bound, order)
    deleted = set(np.flatnonzero(~keep).tolist())
    for (s, t), cut in zip(pairs.tolist(), cuts, strict=True):
        removed = set(cut.tolist())
        assert removed <= deleted and len(removed) == cut.size
        rest = np.array([k for k in range(len(links)) if k not in removed], dtype=np.int64)
        assert _far(n, links[rest], s, t, bound)  # separating
        for e in removed:  # minimal: re-adding any one link brings the pair within the bound
            assert not _far(n, links[np.append(rest, e)], s, t, bound)


@settings(max_examples=60, deadline=None)
@given(case=cases())
def test_backends_agree_in_index_order(case: tuple[int, Int, Mask, int, Int]) -> None:
    n, links, keep, bound, _ = case
    _both(n, links, keep, _far_pairs(n, links[keep], bound), bound, None)


def _tree_case(n: int, seed: int) -> tuple[Int, NDArray[np.float64], Mask]:
    """A random_problem's base links and costs, with its minimum spanning tree kept."""
    problem, _ = random_problem(n, seed=seed, diameter_slack=None)
    ctx = scored_context(problem, {k: s.default for k, s in COMMON_OPTIONS.items()})
    links, cost = ctx.problem.links, ctx.link_cost
    return links, cost, spanning_tree_mask(n, links, cost)


@pytest.mark.parametrize(("n", "seed", "bound"), [(20, 0, 4), (30, 1, 5), (40, 2, 6)])
def test_backends_agree_on_spanning_trees(n: int, seed: int, bound: int) -> None:
    links, cost, keep = _tree_case(n, seed)
    pairs = violated_pairs(hop_distances(n, links[keep]), bound, 64)
    assert len(pairs) > 0
    deleted = np.flatnonzero(~keep)
    rng = np.random.default_rng(seed)
    for order in (deleted[np.argsort(-cost[deleted], kind="stable")], rng.permutation(deleted)):
        cuts = _both(n, links, keep, pairs, bound, order)
        for (s, t), cut in zip(pairs.tolist(), cuts, strict=True):
            rest = np.setdiff1d(np.arange(len(links)), cut)
            assert _far(n, links[rest], s, t, bound)


@pytest.mark.parametrize(("n", "seed", "bound"), [(25, 3, 5), (35, 4, 6)])
def test_diameter_cut_rows_agree(n: int, seed: int, bound: int) -> None:
    links, cost, keep = _tree_case(n, seed)
    fixed = np.zeros(len(links), dtype=bool)
    free = np.flatnonzero(~fixed)
    inst = _Instance(n, links, cost, bound, fixed, free, free.copy(), link_arcs(n, links))
    rows = {}
    for backend in ("numba", "numpy"):
        rows[backend] = _Rows(free.size, 2 * len(links))
        found = _diameter_cuts(inst, keep, cost, rows[backend], seed=seed, backend=backend)
        assert found == len(rows[backend].entries) > 0
    fast, slow = rows["numba"].entries, rows["numpy"].entries
    assert len(fast) == len(slow)
    for (xa, ya), (xb, yb) in zip(fast, slow, strict=True):
        assert np.array_equal(xa, xb) and np.array_equal(ya, yb)


def test_unknown_backend_is_an_error() -> None:
    ring = np.array([[0, 1], [1, 2], [2, 3], [0, 3]])
    keep = np.array([True, True, True, False])
    with pytest.raises(InvalidProblemError, match="backend"):
        minimal_cuts(4, ring, keep, np.array([[0, 3]]), 2, backend="cuda")
