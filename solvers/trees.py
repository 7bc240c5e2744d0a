"""Spanning trees as masks over the link array, and links found again from node pairs.

Nodes and links as in :mod:`solvers.graph`. Trees come back as masks over the link array
(:func:`minimum_spanning_tree_mask`, :func:`bfs_tree_mask`); :func:`link_ids` and
:func:`link_mask` find links from node pairs in either orientation. The csgraph routines
behind the trees run on the links stored once each, as given: which tree is chosen among
equally good ones follows that layout, so every caller gets the same one.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.sparse import coo_array, csr_array
from scipy.sparse.csgraph import breadth_first_order, minimum_spanning_tree

from .errors import InvalidProblemError
from .graph import _check_graph

__all__ = [
    "bfs_tree_mask",
    "breadth_first_tree",
    "cheapest_layered_trees",
    "link_ids",
    "link_mask",
    "minimum_spanning_tree_mask",
]


def _pair_codes(n: int, pairs: NDArray[np.int64]) -> NDArray[np.int64]:
    """One integer per unordered pair, ``min * n + max`` (exact in int64 for n < 3e9)."""
    return pairs.min(axis=1) * n + pairs.max(axis=1)


def _check_pairs(n: int, pairs: ArrayLike) -> NDArray[np.int64]:
    """``pairs`` as an ``(p, 2)`` int64 array of node ids (a pair may repeat a node)."""
    arr = np.asarray(pairs)
    if arr.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != 2 or not np.issubdtype(arr.dtype, np.integer):
        raise InvalidProblemError("pairs", f"expected an (p, 2) integer array, got {arr.shape}")
    if arr.min() < 0 or arr.max() >= n:
        raise InvalidProblemError("pairs", f"node ids must lie in [0, {n - 1}]")
    return arr.astype(np.int64, copy=False)


def link_ids(n: int, links: ArrayLike, pairs: ArrayLike) -> NDArray[np.int64]:
    """Row of ``links`` joining each node pair (either orientation), ``-1`` for non-links.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : array_like of int, shape (m, 2)
        Undirected links, no duplicates.
    pairs : array_like of int, shape (p, 2)
        Node pairs to look up.

    Returns
    -------
    ndarray of int64, shape (p,)

    Examples
    --------
    >>> link_ids(4, [[0, 1], [2, 1], [3, 2]], [[1, 2], [3, 2], [0, 3]]).tolist()
    [1, 2, -1]
    """
    arr, wanted = _check_graph(n, links), _check_pairs(n, pairs)
    if arr.shape[0] == 0:
        return np.full(wanted.shape[0], -1, dtype=np.int64)
    codes = _pair_codes(n, arr)
    order = np.argsort(codes, kind="stable")
    keys = _pair_codes(n, wanted)
    at = np.minimum(np.searchsorted(codes[order], keys), order.size - 1)
    found = codes[order[at]] == keys
    return np.where(found, order[at], -1).astype(np.int64)


def link_mask(n: int, links: ArrayLike, pairs: ArrayLike) -> NDArray[np.bool_]:
    """Mask over ``links`` of those joining one of ``pairs`` (either orientation).

    Turns a tree given by node pairs, such as a csgraph result's nonzeros or the
    ``(v, predecessor[v])`` pairs of a traversal, into a mask over the link array.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : array_like of int, shape (m, 2)
        Undirected links.
    pairs : array_like of int, shape (p, 2)
        Node pairs; pairs that are not links are ignored.

    Returns
    -------
    ndarray of bool, shape (m,)

    Examples
    --------
    >>> link_mask(4, [[0, 1], [2, 1], [3, 2]], [[1, 2], [0, 3]]).tolist()
    [False, True, False]
    """
    arr, wanted = _check_graph(n, links), _check_pairs(n, pairs)
    return np.isin(_pair_codes(n, arr), _pair_codes(n, wanted))


def _link_matrix(n: int, links: NDArray[np.int64], weights: NDArray[np.float64]) -> csr_array:
    """Each link stored once, as given (csgraph reads it as undirected with directed=False).

    Not :func:`adjacency`: the traversal order of csgraph, and so which of several equally
    good trees it returns, follows the stored layout, and the trees of this module keep the
    layout they have always been computed on.
    """
    return coo_array((weights, (links[:, 0], links[:, 1])), shape=(n, n)).tocsr()


def breadth_first_tree(
    n: int, links: ArrayLike, root: int
) -> tuple[NDArray[np.int32], NDArray[np.int32]]:
    """Breadth-first visiting order from ``root`` and each node's parent in that search.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : array_like of int, shape (m, 2)
        Undirected links.
    root : int
        Start node.

    Returns
    -------
    order : ndarray of int32
        The nodes reachable from ``root``, in visiting order (``root`` first).
    predecessors : ndarray of int32, shape (n,)
        Parent of each node in the search tree; ``-9999`` for ``root`` and unreached nodes
        (``scipy.sparse.csgraph`` convention).

    Examples
    --------
    >>> order, pred = breadth_first_tree(4, [[0, 1], [1, 2], [0, 2]], 0)
    >>> order.tolist(), pred.tolist()
    ([0, 1, 2], [-9999, 0, 0, -9999])
    """
    arr = _check_graph(n, links)
    if not 0 <= root < n:
        raise InvalidProblemError("root", f"node {root} is not in [0, {n - 1}]")
    graph = _link_matrix(n, arr, np.ones(arr.shape[0]))
    order, pred = breadth_first_order(graph, root, directed=False)
    return order, pred


def bfs_tree_mask(n: int, links: ArrayLike, root: int) -> NDArray[np.bool_]:
    """Mask over ``links`` of the breadth-first-search tree from ``root``.

    Its depth is the eccentricity of ``root``, so from a central node its diameter is at
    most twice the radius.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : array_like of int, shape (m, 2)
        Undirected links.
    root : int
        Start node; links outside its component are never in the tree.

    Returns
    -------
    ndarray of bool, shape (m,)
        True for the links joining a node to its parent (:func:`breadth_first_tree`).

    Examples
    --------
    >>> bfs_tree_mask(4, [[0, 1], [1, 2], [2, 3], [3, 0]], 0).tolist()
    [True, True, False, True]
    """
    _, pred = breadth_first_tree(n, links, root)
    child = np.flatnonzero(pred >= 0)
    return link_mask(n, links, np.stack([child, pred[child]], axis=1))


def cheapest_layered_trees(
    links: NDArray[np.int64], cost: NDArray[np.float64], depths: NDArray[np.integer]
) -> NDArray[np.bool_]:
    """Masks over ``links`` of the cheapest trees that keep every node at its depth.

    Row ``r`` of ``depths`` holds each node's hop distance from a root set (one node, or
    the two ends of a link): every node of depth ``d > 0`` keeps the cheapest of its links
    to a node of depth ``d - 1`` (ties: the lowest link row), so the kept links are a
    shortest-path forest from the roots, the cheapest of all of them, since each node's
    choice is free. Two roots stay apart: the caller adds the link joining them. All rows
    at once, in blocks of about a million (root, link) pairs.

    Parameters
    ----------
    links : ndarray of int, shape (m, 2)
        Undirected links.
    cost : ndarray of float, shape (m,)
        Link costs.
    depths : ndarray of int, shape (r, n)
        Hop distances from each root set (0 at its roots), as from
        :func:`solvers.graph.hop_distances`; every node must be reached.

    Returns
    -------
    ndarray of bool, shape (r, m)
        One parent link per node of positive depth, per row.

    Examples
    --------
    >>> links = np.array([[0, 1], [0, 2], [1, 3], [2, 3]])
    >>> depths = np.array([[0, 1, 1, 2], [1, 0, 2, 1]])
    >>> cheapest_layered_trees(links, np.array([1.0, 1.0, 5.0, 2.0]), depths).astype(int)
    array([[1, 1, 0, 1],
           [1, 1, 1, 0]])
    """
    depths = np.atleast_2d(depths)
    rows, n = depths.shape
    m = len(links)
    masks = np.zeros((rows, m), dtype=np.bool_)
    if m == 0 or rows == 0:
        return masks
    # links by (cost, row) once: a node's first parent link in this order is its cheapest
    order = np.lexsort((np.arange(m), cost))
    ends = links[order]
    block = max(1, 1_000_000 // m)
    for lo in range(0, rows, block):
        d = depths[lo : lo + block].astype(np.int64)
        da, db = d[:, ends[:, 0]], d[:, ends[:, 1]]
        r, k = np.nonzero(np.abs(da - db) == 1)  # row-major: within a row, cheapest first
        child = np.where(da[r, k] > db[r, k], ends[k, 0], ends[k, 1])
        _, first = np.unique(r * n + child, return_index=True)
        masks[lo + r[first], order[k[first]]] = True
    return masks


def minimum_spanning_tree_mask(n: int, links: ArrayLike, weights: ArrayLike) -> NDArray[np.bool_]:
    """Mask over ``links`` of a minimum spanning tree (forest) of positive link weights.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : array_like of int, shape (m, 2)
        Undirected links, no duplicates.
    weights : array_like of float, shape (m,)
        Positive weights (a sparse matrix would drop a zero weight, and its link with it).

    Returns
    -------
    ndarray of bool, shape (m,)
        A minimum spanning forest: ``n - c`` links for ``c`` components.

    Examples
    --------
    >>> links = [[0, 1], [1, 2], [2, 0], [2, 3]]
    >>> minimum_spanning_tree_mask(4, links, [1.0, 3.0, 2.0, 1.0]).tolist()
    [True, False, True, True]
    """
    arr = _check_graph(n, links)
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (arr.shape[0],):
        raise InvalidProblemError("weights", f"expected shape ({arr.shape[0]},), got {w.shape}")
    if not np.all(w > 0):
        raise InvalidProblemError("weights", "link weights must be positive numbers")
    if arr.shape[0] == 0:
        return np.zeros(0, dtype=np.bool_)
    tree = minimum_spanning_tree(_link_matrix(n, arr, w)).tocoo()
    return link_mask(n, arr, np.stack([tree.row, tree.col], axis=1))
