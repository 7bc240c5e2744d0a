"""Hop distances, eccentricities, diameter, central node, connectivity and bridges.

Nodes are the integers ``0 .. n-1``; links are an ``(m, 2)`` integer array of undirected
links (either orientation, no self-loops, no duplicates). Hop distances are ``int32``, with
:data:`UNREACHABLE` for pairs in different components, so the eccentricity of a node of a
disconnected graph, and the diameter of that graph, are :data:`UNREACHABLE` as well.

Spanning trees as link masks, and links found from node pairs: :mod:`solvers.trees`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.sparse import csr_array
from scipy.sparse.csgraph import (
    connected_components,
    shortest_path,
)

from . import _graph_kernels
from ._graph_kernels import UNREACHABLE
from .errors import InvalidProblemError

__all__ = [
    "UNREACHABLE",
    "adjacency",
    "bridges",
    "central_node",
    "diameter",
    "eccentricities",
    "hop_distances",
    "is_connected",
    "link_arcs",
    "neighbour_rows",
]


def _check_graph(n: int, links: ArrayLike) -> NDArray[np.int64]:
    """Return ``links`` as an ``(m, 2)`` int64 array after shape and range checks."""
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
        raise InvalidProblemError("n", f"number of nodes must be a non-negative integer, got {n!r}")
    arr = np.asarray(links)
    if arr.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InvalidProblemError("links", f"expected an (m, 2) array, got shape {arr.shape}")
    if not np.issubdtype(arr.dtype, np.integer):
        raise InvalidProblemError("links", f"node ids must be integers, got dtype {arr.dtype}")
    if arr.min() < 0 or arr.max() >= n:
        raise InvalidProblemError("links", f"node ids must lie in [0, {n - 1}]")
    if np.any(arr[:, 0] == arr[:, 1]):
        raise InvalidProblemError("links", "self-loops are not links")
    return arr.astype(np.int64, copy=False)


def _arcs(
    n: int, links: NDArray[np.int64]
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """:func:`link_arcs` of links already checked by :func:`_check_graph`."""
    m = links.shape[0]
    tails = np.concatenate([links[:, 0], links[:, 1]])
    heads = np.concatenate([links[:, 1], links[:, 0]])
    ids = np.concatenate([np.arange(m, dtype=np.int64), np.arange(m, dtype=np.int64)])
    # stable, so within a node the arcs stay in link order, first orientations first
    order = np.argsort(tails, kind="stable")
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(tails, minlength=n), out=indptr[1:])
    return indptr, heads[order], ids[order]


def link_arcs(
    n: int, links: ArrayLike
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Both orientations of every link grouped by tail: the compiled kernels' CSR layout.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : array_like of int, shape (m, 2)
        Undirected links.

    Returns
    -------
    indptr : ndarray of int64, shape (n + 1,)
        The arcs leaving node ``u`` are ``indptr[u]:indptr[u + 1]``.
    heads, link_ids : ndarray of int64, shape (2 m,)
        Head node and link row of each arc. A node's arcs list the links where it is the
        first node, in link order, then those where it is the second.

    Examples
    --------
    >>> indptr, heads, ids = link_arcs(3, [[1, 0], [1, 2]])
    >>> indptr.tolist(), heads.tolist(), ids.tolist()
    ([0, 1, 3, 4], [1, 0, 2, 1], [0, 0, 1, 1])
    """
    indptr, heads, ids = _arcs(n, _check_graph(n, links))
    return indptr, heads, ids


def adjacency(n: int, links: ArrayLike) -> csr_array:
    """Symmetric 0/1 adjacency matrix (float64 entries, ready for ``csgraph`` and Laplacians).

    Parameters
    ----------
    n : int
        Number of nodes.
    links : array_like of int, shape (m, 2)
        Undirected links.

    Returns
    -------
    scipy.sparse.csr_array
        ``A[i, j] = A[j, i] = 1`` for every link (i, j).

    Examples
    --------
    >>> adjacency(3, [[0, 1], [2, 1]]).toarray().astype(int).tolist()
    [[0, 1, 0], [1, 0, 1], [0, 1, 0]]
    """
    indptr, heads, _ = link_arcs(n, links)
    data = np.ones(heads.shape[0], dtype=np.float64)
    mat = csr_array((data, heads, indptr), shape=(n, n))
    mat.sort_indices()
    return mat


def neighbour_rows(n: int, links: ArrayLike) -> tuple[NDArray[np.int32], NDArray[np.int32]]:
    """Padded neighbour rows ``nbr[i, :deg[i]]`` (``-1`` beyond), the compiled kernels' layout.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : array_like of int, shape (m, 2)
        Undirected links.

    Returns
    -------
    nbr : ndarray of int32, shape (n, max(max degree, 1))
        Row ``i`` lists the neighbours of ``i`` in :func:`link_arcs` order.
    deg : ndarray of int32, shape (n,)
        Degrees.

    Examples
    --------
    >>> nbr, deg = neighbour_rows(3, [[0, 1], [2, 1]])
    >>> nbr.tolist(), deg.tolist()
    ([[1, -1], [0, 2], [1, -1]], [1, 2, 1])
    """
    indptr, heads, _ = link_arcs(n, links)
    deg = np.diff(indptr).astype(np.int32)
    tails = np.repeat(np.arange(n), deg)
    width = max(int(deg.max()) if n else 0, 1)
    nbr = np.full((n, width), -1, dtype=np.int32)
    nbr[tails, np.arange(tails.shape[0]) - indptr[tails]] = heads
    return nbr, deg


def hop_distances(
    n: int, links: ArrayLike, sources: ArrayLike | None = None, method: str = "auto"
) -> NDArray[np.int32]:
    """Breadth-first hop counts, all pairs or rows of ``sources``.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : array_like of int, shape (m, 2)
        Undirected links.
    sources : array_like of int, optional
        Rows to compute; all nodes when omitted.
    method : {"auto", "csgraph", "kernel"}
        ``"csgraph"``: ``scipy.sparse.csgraph.shortest_path``, the reference. ``"kernel"``:
        the compiled bit-parallel BFS (all pairs only, about 15x faster at n = 1000).
        ``"auto"`` takes the kernel for all pairs when numba is available.

    Returns
    -------
    ndarray of int32, shape (len(sources), n)
        ``d[k, j]`` = hops from ``sources[k]`` to ``j``; :data:`UNREACHABLE` when disconnected.

    Examples
    --------
    >>> hop_distances(4, [[0, 1], [1, 2]]).tolist()[0] == [0, 1, 2, UNREACHABLE]
    True
    """
    if method not in ("auto", "csgraph", "kernel"):
        raise InvalidProblemError("method", f"expected auto, csgraph or kernel, got {method!r}")
    rows = np.arange(n) if sources is None else np.atleast_1d(np.asarray(sources, dtype=np.int64))
    if rows.size and (rows.min() < 0 or rows.max() >= n):
        raise InvalidProblemError("sources", f"node ids must lie in [0, {n - 1}]")
    if rows.size == 0 or n == 0:
        return np.zeros((rows.size, n), dtype=np.int32)
    use_kernel = sources is None and (
        method == "kernel" or (method == "auto" and _graph_kernels.NUMBA_AVAILABLE)
    )
    if use_kernel:
        return np.asarray(_graph_kernels.all_pairs_hops(*neighbour_rows(n, links)), dtype=np.int32)
    hops = shortest_path(adjacency(n, links), directed=False, unweighted=True, indices=rows)
    out = np.full(hops.shape, UNREACHABLE, dtype=np.int32)
    finite = np.isfinite(hops)
    out[finite] = hops[finite]
    return out


def eccentricities(dist: NDArray[np.integer]) -> NDArray[np.int32]:
    """Eccentricity of each node: the row maxima of the hop matrix.

    Parameters
    ----------
    dist : ndarray of int, shape (n, n)
        Hop distances, e.g. from :func:`hop_distances`.

    Returns
    -------
    ndarray of int32, shape (n,)
        :data:`UNREACHABLE` for every node when the graph is disconnected.

    Examples
    --------
    >>> eccentricities(hop_distances(3, [[0, 1], [1, 2]])).tolist()
    [2, 1, 2]
    """
    dist = np.asarray(dist)
    if dist.shape[0] == 0:
        return np.zeros(0, dtype=np.int32)
    return dist.max(axis=1).astype(np.int32, copy=False)


def diameter(dist: NDArray[np.integer]) -> int:
    """Diameter: the largest hop distance (0 for fewer than two nodes).

    Parameters
    ----------
    dist : ndarray of int, shape (n, n)
        Hop distances.

    Returns
    -------
    int
        :data:`UNREACHABLE` when the graph is disconnected.

    Examples
    --------
    >>> diameter(hop_distances(4, [[0, 1], [1, 2], [2, 3]]))
    3
    """
    dist = np.asarray(dist)
    return int(dist.max()) if dist.size else 0


def central_node(ecc: NDArray[np.integer], current: int | None = None) -> int:
    """Node of least eccentricity, with a deterministic tie rule.

    Parameters
    ----------
    ecc : ndarray of int, shape (n,)
        Eccentricities, n >= 1.
    current : int, optional
        The present central node; it is kept when it is among the minimisers, so the
        role does not move between equally good nodes.

    Returns
    -------
    int
        ``current`` if it minimises the eccentricity, else the lowest minimising index.

    Examples
    --------
    >>> ecc = np.array([2, 1, 1, 2])
    >>> central_node(ecc), central_node(ecc, current=2), central_node(ecc, current=3)
    (1, 2, 1)
    """
    ecc = np.asarray(ecc)
    if ecc.size == 0:
        raise InvalidProblemError("ecc", "the central node of an empty graph is undefined")
    best = int(np.argmin(ecc))
    if current is not None:
        if not 0 <= current < ecc.size:
            raise InvalidProblemError("current", f"node {current} is not in [0, {ecc.size - 1}]")
        if ecc[current] == ecc[best]:
            return int(current)
    return best


def is_connected(n: int, links: ArrayLike) -> bool:
    """Whether every pair of nodes is joined by a path (true for n <= 1).

    Parameters
    ----------
    n : int
        Number of nodes.
    links : array_like of int, shape (m, 2)
        Undirected links.

    Returns
    -------
    bool

    Examples
    --------
    >>> is_connected(3, [[0, 1]]), is_connected(3, [[0, 1], [1, 2]])
    (False, True)
    """
    if n <= 1:
        _check_graph(n, links)
        return True
    count, _ = connected_components(adjacency(n, links), directed=False)
    return int(count) == 1


def bridges(n: int, links: ArrayLike) -> NDArray[np.bool_]:
    """Mask of the links whose removal disconnects their component (iterative, O(n + m)).

    A link keeps the graph connected when deleted exactly when it is not a bridge, which
    replaces the paper's Laplacian test (lambda_2 > 0) for single deletions.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : array_like of int, shape (m, 2)
        Undirected links.

    Returns
    -------
    ndarray of bool, shape (m,)
        True where the link is a bridge.

    Examples
    --------
    >>> bridges(4, [[0, 1], [1, 2], [2, 0], [2, 3]]).tolist()
    [False, False, False, True]
    """
    arr = _check_graph(n, links)
    if arr.shape[0] == 0:
        return np.zeros(0, dtype=np.bool_)
    indptr, heads, ids = _arcs(n, arr)
    return np.asarray(_graph_kernels.bridge_mask(indptr, heads, ids, arr.shape[0]), dtype=np.bool_)
