"""Decremental eccentricities against full recomputation, for both backends."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from solvers.decremental import DecrementalEccentricity
from solvers.errors import InvalidProblemError
from solvers.graph import UNREACHABLE, central_node, diameter, eccentricities, hop_distances

BACKENDS = ["numba", "numpy"]
Graph = tuple[int, NDArray[np.int64]]


def _random_graph(n: int, extra: float, rng: np.random.Generator, connected: bool) -> Graph:
    """A random tree (if ``connected``) plus random extra links, randomly oriented."""
    pairs = {(int(rng.integers(0, i)), i) for i in range(1, n)} if connected else set()
    for i in range(n):
        for j in range(i + 1, n):
            if rng.random() < extra:
                pairs.add((i, j))
    links = np.array(sorted(pairs), dtype=np.int64).reshape(-1, 2)
    flip = rng.random(len(links)) < 0.5
    links[flip] = links[flip][:, ::-1]
    return n, links[rng.permutation(len(links))]


def _geometric_graph(n: int, degree: float, rng: np.random.Generator) -> Graph:
    """Largest component of a random geometric graph in the unit cube."""
    pos = rng.random((n, 3))
    radius = (3 * degree / (4 * np.pi * n)) ** (1 / 3)
    close = np.linalg.norm(pos[:, None] - pos[None], axis=-1) <= radius
    i, j = np.nonzero(np.triu(close, 1))
    links = np.stack([i, j], axis=1)
    dist = hop_distances(n, links)
    keep = dist[np.argmax((dist < UNREACHABLE).sum(1))] < UNREACHABLE
    relabel = np.cumsum(keep) - 1
    inside = keep[links[:, 0]] & keep[links[:, 1]]
    return int(keep.sum()), relabel[links[inside]]


def _check_exact(de: DecrementalEccentricity) -> None:
    ref = hop_distances(de.n, de.links())
    np.testing.assert_array_equal(de.dist, ref)
    np.testing.assert_array_equal(de.ecc, eccentricities(ref))
    assert de.diameter() == diameter(ref)


def _without(links: NDArray[np.int64], u: int, v: int) -> NDArray[np.int64]:
    hit = ((links[:, 0] == u) & (links[:, 1] == v)) | ((links[:, 0] == v) & (links[:, 1] == u))
    assert hit.sum() == 1
    return links[~hit]


graph_params = st.tuples(
    st.integers(1, 22), st.floats(0.0, 0.35), st.integers(0, 2**32 - 1), st.booleans()
)


@pytest.mark.parametrize("backend", BACKENDS)
@settings(max_examples=60, deadline=None)
@given(params=graph_params)
def test_every_deletion_matches_recomputation(backend: str, params: tuple) -> None:
    n, extra, seed, connected = params
    rng = np.random.default_rng(seed)
    n, links = _random_graph(n, extra, rng, connected)
    de = DecrementalEccentricity(n, links, backend=backend)
    _check_exact(de)
    for k in rng.permutation(len(links)):  # down to the empty graph: every bridge too
        de.delete(int(links[k, 0]), int(links[k, 1]))
        _check_exact(de)
    assert len(de.links()) == 0


@pytest.mark.parametrize("backend", BACKENDS)
@settings(max_examples=60, deadline=None)
@given(params=graph_params, slack=st.integers(-1, 3))
def test_try_delete_and_deletion_keeps_agree_with_recomputation(
    backend: str, params: tuple, slack: int
) -> None:
    n, extra, seed, connected = params
    rng = np.random.default_rng(seed)
    n, links = _random_graph(n, extra, rng, connected)
    de = DecrementalEccentricity(n, links, backend=backend)
    bound = de.diameter() + slack if de.diameter() < UNREACHABLE else n
    for k in rng.permutation(len(links)):
        u, v = int(links[k, 0]), int(links[k, 1])
        before = de.links()
        after = hop_distances(n, _without(before, u, v))
        expected = bool(diameter(after) <= bound)
        dist_before = de.dist.copy()
        assert de.deletion_keeps(u, v, bound) == expected
        np.testing.assert_array_equal(de.dist, dist_before)
        assert len(de.links()) == len(before)
        assert de.try_delete(u, v, bound) == expected
        assert len(de.links()) == len(before) - expected
        _check_exact(de)
        if expected:
            assert de.diameter() <= bound


@settings(max_examples=40, deadline=None)
@given(params=graph_params, slack=st.integers(0, 3), mixed=st.booleans())
def test_backends_agree_step_by_step(params: tuple, slack: int, mixed: bool) -> None:
    n, extra, seed, connected = params
    rng = np.random.default_rng(seed)
    n, links = _random_graph(n, extra, rng, connected)
    fast = DecrementalEccentricity(n, links, backend="numba")
    slow = DecrementalEccentricity(n, links, backend="numpy")
    bound = fast.diameter() + slack
    for k in rng.permutation(len(links)):
        u, v = int(links[k, 0]), int(links[k, 1])
        if mixed and rng.random() < 0.3:
            fast.delete(u, v)
            slow.delete(u, v)
        else:
            assert fast.try_delete(u, v, bound) == slow.try_delete(u, v, bound)
        np.testing.assert_array_equal(fast.dist, slow.dist)
        np.testing.assert_array_equal(fast.ecc, slow.ecc)
        np.testing.assert_array_equal(fast.links(), slow.links())
        assert fast.central_node() == slow.central_node()


@pytest.mark.parametrize("backend", BACKENDS)
@settings(max_examples=40, deadline=None)
@given(params=graph_params, slack=st.integers(0, 3))
def test_batch_equals_the_loop(backend: str, params: tuple, slack: int) -> None:
    n, extra, seed, connected = params
    rng = np.random.default_rng(seed)
    n, links = _random_graph(n, extra, rng, connected)
    loop = DecrementalEccentricity(n, links, backend=backend)
    batch = DecrementalEccentricity(n, links, backend=backend)
    bound = loop.diameter() + slack
    order = links[rng.permutation(len(links))]
    expected = [loop.try_delete(int(u), int(v), bound) for u, v in order]
    assert batch.try_delete_many(order, bound).tolist() == expected
    np.testing.assert_array_equal(batch.dist, loop.dist)
    np.testing.assert_array_equal(batch.ecc, loop.ecc)
    np.testing.assert_array_equal(batch.links(), loop.links())
    assert batch.diameter() == loop.diameter()


def test_greedy_on_a_geometric_graph_stays_exact() -> None:
    rng = np.random.default_rng(7)
    n, links = _geometric_graph(300, 7.0, rng)
    de = DecrementalEccentricity(n, links, backend="numba")
    _check_exact(de)
    bound = de.diameter() + 2
    decisions = []
    for i, k in enumerate(rng.permutation(len(links))):
        decisions.append(de.try_delete(int(links[k, 0]), int(links[k, 1]), bound))
        if i % 100 == 0:
            _check_exact(de)
    _check_exact(de)
    assert de.diameter() <= bound
    assert 0 < sum(decisions) < len(links)
    # what is left is minimal: every remaining link is needed for the bound
    kept = de.links()
    for u, v in kept.tolist():
        assert diameter(hop_distances(n, _without(kept, u, v))) > bound
        assert not de.deletion_keeps(u, v, bound)


@pytest.mark.parametrize("backend", BACKENDS)
def test_central_node_follows_deletions(backend: str) -> None:
    # a 6-cycle with chord (0, 3): deleting the chord keeps 0 central (tie rule)
    links = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [0, 3]])
    de = DecrementalEccentricity(6, links, backend=backend)
    assert de.central_node() == central_node(eccentricities(hop_distances(6, links)))
    de.delete(3, 0)
    assert de.ecc.tolist() == [3] * 6
    assert de.central_node(current=4) == 4
    de.delete(2, 3)  # now the path 3-4-5-0-1-2: centres 5 and 0
    assert de.central_node() == 0
    assert de.central_node(current=5) == 5
    assert de.central_node(current=4) == 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_disconnecting_and_tiny_graphs(backend: str) -> None:
    de = DecrementalEccentricity(2, np.array([[1, 0]]), backend=backend)
    assert de.diameter() == 1
    assert not de.try_delete(0, 1, diameter_bound=10**9)  # a bridge never passes
    de.delete(0, 1)
    assert de.dist.tolist() == [[0, UNREACHABLE], [UNREACHABLE, 0]]
    assert de.diameter() == UNREACHABLE
    single = DecrementalEccentricity(1, np.zeros((0, 2), dtype=np.int64), backend=backend)
    assert single.diameter() == 0 and single.central_node() == 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_tests_on_an_already_violating_graph_fail(backend: str) -> None:
    links = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]])
    de = DecrementalEccentricity(4, links, backend=backend)
    assert de.diameter() == 2
    assert not de.deletion_keeps(0, 2, diameter_bound=1)
    assert de.deletion_keeps(0, 2, diameter_bound=2)


def test_bad_requests_are_rejected() -> None:
    links = np.array([[0, 1], [1, 2]])
    with pytest.raises(InvalidProblemError):
        DecrementalEccentricity(3, links, backend="fortran")
    with pytest.raises(InvalidProblemError):
        DecrementalEccentricity(3, np.array([[0, 1], [1, 0]]))
    de = DecrementalEccentricity(3, links)
    with pytest.raises(InvalidProblemError):
        de.try_delete(0, 2, 5)
    de.delete(0, 1)
    with pytest.raises(InvalidProblemError):
        de.delete(1, 0)
    with pytest.raises(InvalidProblemError):
        de.try_delete_many([[1, 2], [0, 1]], 5)
    with pytest.raises(InvalidProblemError):
        de.try_delete_many([[1, 2], [2, 1]], 5)
    assert de.links().tolist() == [[1, 2]]
