"""Minimal separating link sets: the diameter rows of the covering formulation, shrunk.

Diameter cuts come from the farthest pairs of a rounded graph (see
:mod:`solvers.methods.covering_cuts`), each shrunk to a minimal separating set by
:func:`minimal_cuts`. Shrinking: with ``ds``/``dt`` the hop distances from ``s``/``t`` in
the current graph ``H`` (kept links plus those re-added so far, ``d_H(s, t) > tau_D``),
re-adding ``(u, v)`` restores a short path iff ``min(ds[u] + dt[v], ds[v] + dt[u]) + 1 <=
tau_D``, as a shortest path of ``H + (u, v)`` uses the new link at most once. A link failing
the test is re-added (BFS redone only if it shortens a distance, ``|ds[u] - ds[v]| >= 2``);
a link passing it stays in ``S`` and keeps passing since ``H`` only grows, so the final
``S`` is minimal.

Backends. The shrink runs as a compiled kernel (``backend="numba"``) or in numpy
(``"numpy"``, the reference the tests hold the kernel to; ``"auto"`` takes numba when it is
installed). The numpy path runs the BFS by frontier arrays and tests the links in runs: as
long as no re-added link shortens a distance, ``ds`` and ``dt`` stay fixed, so the test of
every link up to the next one that does is a single vectorised comparison. Why compiled:
on the five N = 50, tau_D = 8 benchmark instances (a minimum spanning tree as the keep-set,
47-49 violated pairs) one separation round takes a median 18.9 ms with numba and 797 ms in
numpy, and the covering search runs dozens of rounds.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _graph_kernels
from .._graph_kernels import njit
from ..errors import InvalidProblemError
from ..graph import link_arcs

__all__ = ["minimal_cuts"]

_BACKENDS = ("auto", "numba", "numpy")

Int = NDArray[np.int64]
Mask = NDArray[np.bool_]


@njit(cache=True)
def _bounded_bfs(
    indptr: Any, heads: Any, arc_link: Any, alive: Any, src: int, bound: int, dist: Any, queue: Any
) -> None:
    """Hop distances from ``src`` over alive links, exact up to ``bound``, else ``bound + 1``."""
    dist[:] = bound + 1
    dist[src] = 0
    queue[0] = src
    head, tail = 0, 1
    while head < tail:
        u = queue[head]
        head += 1
        if dist[u] >= bound:
            continue
        for k in range(indptr[u], indptr[u + 1]):
            v = heads[k]
            if alive[arc_link[k]] and dist[v] > dist[u] + 1:
                dist[v] = dist[u] + 1
                queue[tail] = v
                tail += 1


@njit(cache=True)
def _shrink_cuts(
    links: Any,
    indptr: Any,
    heads: Any,
    arc_link: Any,
    kept: Any,
    order: Any,
    pairs: Any,
    bound: int,
) -> Any:
    """One minimal separating set per pair: a flat array of link ids, each set ended by -1."""
    n = indptr.shape[0] - 1
    ds = np.empty(n, dtype=np.int64)
    dt = np.empty(n, dtype=np.int64)
    queue = np.empty(n, dtype=np.int64)
    out = np.empty(pairs.shape[0] * (order.shape[0] + 1), dtype=np.int64)
    k = 0
    for p in range(pairs.shape[0]):
        s, t = pairs[p, 0], pairs[p, 1]
        alive = kept.copy()
        _bounded_bfs(indptr, heads, arc_link, alive, s, bound, ds, queue)
        _bounded_bfs(indptr, heads, arc_link, alive, t, bound, dt, queue)
        for e in order:
            u, v = links[e, 0], links[e, 1]
            if min(ds[u] + dt[v], ds[v] + dt[u]) + 1 <= bound:
                out[k] = e
                k += 1
                continue
            alive[e] = True
            if abs(ds[u] - ds[v]) >= 2:
                _bounded_bfs(indptr, heads, arc_link, alive, s, bound, ds, queue)
            if abs(dt[u] - dt[v]) >= 2:
                _bounded_bfs(indptr, heads, arc_link, alive, t, bound, dt, queue)
        out[k] = -1
        k += 1
    return out[:k]


def _split(flat: Int) -> list[Int]:
    return [c[:-1] for c in np.split(flat, np.flatnonzero(flat < 0) + 1)[:-1]]


def _spread(
    arcs: tuple[Int, Int, Int], alive: Mask, dist: Int, front: Int, level: int, bound: int
) -> None:
    """Lower, in place, the distances reached from ``front`` (nodes at ``level``).

    A frontier BFS over the alive links that follows only the nodes it brings closer, so
    the same pass both builds distances from scratch and updates them after a link is
    re-added; each level is one gather of the frontier's arcs.
    """
    indptr, heads, arc_link = arcs
    while level < bound and front.size:
        starts, counts = indptr[front], indptr[front + 1] - indptr[front]
        # arc ids of every frontier node, concatenated: its start plus a running offset
        first = np.cumsum(counts) - counts
        ids = np.repeat(starts - first, counts) + np.arange(int(counts.sum()))
        reached = heads[ids[alive[arc_link[ids]]]]
        level += 1
        front = np.unique(reached[dist[reached] > level])
        dist[front] = level


def _bounded_bfs_numpy(
    indptr: Int, heads: Int, arc_link: Int, alive: Mask, src: int, bound: int
) -> Int:
    """:func:`_bounded_bfs` by frontier arrays."""
    dist = np.full(indptr.shape[0] - 1, bound + 1, dtype=np.int64)
    dist[src] = 0
    _spread((indptr, heads, arc_link), alive, dist, np.array([src], dtype=np.int64), 0, bound)
    return dist


def _readd(arcs: tuple[Int, Int, Int], alive: Mask, dist: Int, u: int, v: int, bound: int) -> None:
    """Update ``dist`` (from one source) for the re-added alive link ``(u, v)``."""
    near, far = (u, v) if dist[u] < dist[v] else (v, u)
    dist[far] = dist[near] + 1
    _spread(arcs, alive, dist, np.array([far], dtype=np.int64), int(dist[far]), bound)


def _shrink_cuts_numpy(
    links: Int,
    indptr: Int,
    heads: Int,
    arc_link: Int,
    kept: Mask,
    order: Int,
    pairs: Int,
    bound: int,
) -> list[Int]:
    """:func:`_shrink_cuts` in numpy, the links tested in runs between distance changes."""
    arcs = (indptr, heads, arc_link)
    tail, head = links[order, 0], links[order, 1]
    cuts = []
    for s, t in pairs.tolist():
        alive = kept.copy()
        ds = _bounded_bfs_numpy(*arcs, alive, s, bound)
        dt = _bounded_bfs_numpy(*arcs, alive, t, bound)
        parts = [np.zeros(0, dtype=np.int64)]
        start = 0
        while start < order.size:
            u, v = tail[start:], head[start:]
            stays = np.minimum(ds[u] + dt[v], ds[v] + dt[u]) + 1 <= bound
            redo_s = ~stays & (np.abs(ds[u] - ds[v]) >= 2)
            redo_t = ~stays & (np.abs(dt[u] - dt[v]) >= 2)
            change = np.flatnonzero(redo_s | redo_t)
            # the run ends with the first re-added link that shortens a distance
            stop = int(change[0]) + 1 if change.size else int(stays.size)
            run = order[start : start + stop]
            parts.append(run[stays[:stop]])
            alive[run[~stays[:stop]]] = True
            last = (int(u[stop - 1]), int(v[stop - 1]))
            if change.size and redo_s[stop - 1]:
                _readd(arcs, alive, ds, *last, bound)
            if change.size and redo_t[stop - 1]:
                _readd(arcs, alive, dt, *last, bound)
            start += stop
        cuts.append(np.concatenate(parts))
    return cuts


def _use_numba(backend: str) -> bool:
    if backend not in _BACKENDS:
        raise InvalidProblemError("backend", f"expected one of {_BACKENDS}, got {backend!r}")
    if backend == "numba" and not _graph_kernels.NUMBA_AVAILABLE:
        raise InvalidProblemError("backend", "numba is not installed")
    return backend == "numba" or (backend == "auto" and _graph_kernels.NUMBA_AVAILABLE)


def _shrink(
    links: Int,
    arcs: tuple[Int, Int, Int],
    keep: Mask,
    order: Int,
    pairs: Int,
    bound: int,
    backend: str,
) -> list[Int]:
    """Per pair, the minimal separating set shrunk from the deleted links in ``order``."""
    if _use_numba(backend):
        return _split(_shrink_cuts(links, *arcs, keep, order, pairs, bound))
    return _shrink_cuts_numpy(links, *arcs, keep, order, pairs, bound)


def minimal_cuts(
    n: int,
    links: Int,
    keep: Mask,
    pairs: Int,
    diameter_bound: int,
    order: Int | None = None,
    backend: str = "auto",
) -> list[Int]:
    """Minimal link sets whose removal keeps each pair more than ``diameter_bound`` apart.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : ndarray of int, shape (m, 2)
        Base links.
    keep : ndarray of bool, shape (m,)
        Kept links; each pair of ``pairs`` must be farther apart than the bound (or
        disconnected) in the kept graph.
    pairs : ndarray of int, shape (p, 2)
        The violated pairs (s, t).
    diameter_bound : int
        The hop bound tau_D.
    order : ndarray of int, optional
        The deleted links in the order they are tried for re-adding (default: index
        order); links tried first are the likeliest to leave the set.

    Returns
    -------
    list of ndarray of int
        Per pair, the ids of deleted links ``S`` such that ``links - S`` keeps the pair
        farther apart than the bound while re-adding any one link of ``S`` does not.

    Examples
    --------
    >>> ring = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [0, 5]])
    >>> keep = np.array([True, True, True, True, True, False])
    >>> [c.tolist() for c in minimal_cuts(6, ring, keep, np.array([[0, 5]]), 3)]
    [[5]]
    >>> [c.tolist() for c in minimal_cuts(6, ring, keep, np.array([[0, 5]]), 3, backend="numpy")]
    [[5]]
    """
    deleted = np.flatnonzero(~keep) if order is None else np.asarray(order, dtype=np.int64)
    arcs = link_arcs(n, links)
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    links = np.asarray(links, dtype=np.int64)
    return _shrink(links, arcs, keep.copy(), deleted, pairs, int(diameter_bound), backend)
