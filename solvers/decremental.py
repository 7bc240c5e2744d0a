"""Exact eccentricities under link deletions (the paper's "New central node selection").

Deleting link (u, v) can only lengthen shortest paths, and only from a source ``s`` for
which the far endpoint (say ``v``, with ``d(s, v) = d(s, u) + 1``) has no other neighbour
one hop nearer to ``s``; every other source keeps all its distances. This is the paper's
"every shortest path uses the deleted edge" test, decided from parent sets instead of
shortest-path counts. Call S the affected sources with far endpoint ``v`` and T those with
far endpoint ``u``: every pair whose distance changes joins S to T (if all shortest
``s``-``x`` paths cross the link from ``u`` to ``v``, then ``x`` sees ``u`` as the far
endpoint), so sweeping the smaller side finds every change and the other side's rows are
filled in by symmetry.

For a source ``s`` of the swept side, the nodes whose distance grows form the set ``A``:
the far endpoint, then, level by level, every node all of whose parents lie in ``A``. Most
of them grow by exactly one hop (a same-level neighbour outside ``A``, or a parent that
grows by one); only the others are re-settled, by a BFS entering ``A`` from its unaffected
neighbours. ``ecc[s]`` becomes ``max(ecc[s], largest new distance)``. A bridge is
recognised directly (the two sides then fill the component and no other link joins
them); deleting it sets every pair across to :data:`~solvers.graph.UNREACHABLE`.

Testing a deletion against a diameter bound stops at the first distance above the bound;
sources of large eccentricity are tried first because they are the ones that fail. The
worst case stays quadratic per deletion (all pairs may change), as the paper notes; the
work is proportional to the number of pairs whose distance changes.

Backends: ``"numba"`` runs the compiled kernels of :mod:`solvers._graph_kernels` and
:mod:`solvers._decremental_kernels` on a mutable padded neighbour list; ``"numpy"`` finds
the affected sources with vectorised comparisons and reruns ``scipy.sparse.csgraph`` BFS
from them (a slow, independent reference). Both are exact and give identical results.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _decremental_kernels, _graph_kernels
from .errors import InvalidProblemError
from .graph import _check_graph, central_node, eccentricities, hop_distances, neighbour_rows

__all__ = ["DecrementalEccentricity"]

_BACKENDS = ("auto", "numba", "numpy")


class DecrementalEccentricity:
    """Hop distances and eccentricities of a graph kept exact while links are deleted.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : array_like of int, shape (m, 2)
        Undirected links (no self-loops or duplicates).
    backend : {"auto", "numba", "numpy"}
        ``"auto"`` uses numba when it is importable.

    Attributes
    ----------
    n : int
        Number of nodes.
    backend : str
        The backend in use, ``"numba"`` or ``"numpy"``.
    dist : ndarray of int32, shape (n, n)
        Current hop distances (:data:`~solvers.graph.UNREACHABLE` when disconnected).
    ecc : ndarray of int32, shape (n,)
        Current eccentricities.

    Examples
    --------
    >>> de = DecrementalEccentricity(4, [[0, 1], [1, 2], [2, 3], [3, 0]], backend="numpy")
    >>> de.diameter(), de.try_delete(0, 1, diameter_bound=2), de.try_delete(0, 1, 3)
    (2, False, True)
    >>> de.ecc.tolist(), de.central_node(), de.links().tolist()
    ([3, 3, 2, 2], 2, [[1, 2], [2, 3], [3, 0]])
    """

    dist: NDArray[np.int32]
    ecc: NDArray[np.int32]

    def __init__(self, n: int, links: ArrayLike, backend: str = "auto") -> None:
        if backend not in _BACKENDS:
            raise InvalidProblemError("backend", f"expected one of {_BACKENDS}, got {backend!r}")
        if backend == "numba" and not _graph_kernels.NUMBA_AVAILABLE:
            raise InvalidProblemError("backend", "numba is not installed")
        if backend == "auto":
            backend = "numba" if _graph_kernels.NUMBA_AVAILABLE else "numpy"
        self.backend = backend
        self.n = int(n)
        self._links = _check_graph(n, links)
        self._alive = np.ones(self._links.shape[0], dtype=np.bool_)
        self._index = {(min(a, b), max(a, b)): k for k, (a, b) in enumerate(self._links.tolist())}
        if len(self._index) != self._links.shape[0]:
            raise InvalidProblemError("links", "duplicate links")
        if backend == "numba":
            self._nbr, self._deg = neighbour_rows(self.n, self._links)
            self.dist = _graph_kernels.all_pairs_hops(self._nbr, self._deg)
            # scratch space of the kernels, allocated once
            self._work = np.empty((_decremental_kernels.WORK_ROWS, self.n), dtype=np.int32)
            self._log = np.empty((3, 4 * self.n + 16), dtype=np.int32)
        else:
            self._nbrs = [set[int]() for _ in range(self.n)]
            for a, b in self._links.tolist():
                self._nbrs[a].add(b)
                self._nbrs[b].add(a)
            self.dist = hop_distances(self.n, self._links, method="csgraph")
        self.ecc = eccentricities(self.dist)
        self._diameter = int(self.ecc.max()) if self.n else 0

    def diameter(self) -> int:
        """Current diameter (:data:`~solvers.graph.UNREACHABLE` if disconnected)."""
        return self._diameter

    def central_node(self, current: int | None = None) -> int:
        """Current central node; see :func:`solvers.graph.central_node` for the tie rule."""
        return central_node(self.ecc, current)

    def links(self) -> NDArray[np.int64]:
        """Links still present, in their input order and orientation."""
        return self._links[self._alive]

    def deletion_keeps(self, u: int, v: int, diameter_bound: int) -> bool:
        """Whether the graph without (u, v) is connected with diameter <= ``diameter_bound``.

        Nothing is modified. Exact for any current graph: when the current diameter
        already exceeds the bound (or the graph is disconnected) the answer is False.
        """
        return self._run(u, v, self._bound(diameter_bound), strict=True, commit=False)

    def try_delete(self, u: int, v: int, diameter_bound: int) -> bool:
        """Delete (u, v) if the graph stays connected with diameter <= ``diameter_bound``.

        Returns whether the link was deleted; ``dist``/``ecc`` are updated when it was.
        """
        return self._run(u, v, self._bound(diameter_bound), strict=True, commit=True)

    def try_delete_many(self, pairs: ArrayLike, diameter_bound: int) -> NDArray[np.bool_]:
        """:meth:`try_delete` on each link of ``pairs`` in turn, in one compiled loop.

        Same decisions and final state as the Python loop, without its per-call overhead.
        The links must be distinct current links. Returns the mask of deleted ones.

        Examples
        --------
        >>> de = DecrementalEccentricity(4, [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]])
        >>> de.try_delete_many([[0, 2], [0, 1], [2, 3]], diameter_bound=3).tolist()
        [True, True, False]
        """
        arr = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        keys = np.sort(arr, axis=1)
        ks = np.array(
            [self._index.get(key, -1) for key in map(tuple, keys.tolist())], dtype=np.int64
        )
        if ks.size and (ks.min() < 0 or not self._alive[ks].all()):
            bad = arr[(ks < 0) | ~self._alive[np.maximum(ks, 0)]][0].tolist()
            raise InvalidProblemError("pairs", f"{tuple(bad)} is not a current link")
        if np.unique(ks).size != ks.size:
            raise InvalidProblemError("pairs", "a link is listed twice")
        bound = self._bound(diameter_bound)
        if self.backend == "numba":
            deleted = _decremental_kernels.delete_links(
                self._nbr, self._deg, self.dist, self.ecc, self._work, self._log, keys, bound
            )
        else:
            deleted = np.zeros(ks.size, dtype=np.bool_)
            for i, ((a, b), k) in enumerate(zip(keys.tolist(), ks.tolist(), strict=True)):
                diam = self._delete_numpy(a, b, k, bound, True, True)
                if diam >= 0:  # the next deletion's test reads these: set them now
                    deleted[i] = True
                    self._alive[k] = False
                    self._diameter = diam
        self._alive[ks[deleted]] = False  # the kernel's deletions (no-op for numpy's)
        self._diameter = int(self.ecc.max()) if self.n else 0
        return np.asarray(deleted, dtype=np.bool_)

    def delete(self, u: int, v: int) -> None:
        """Delete (u, v) unconditionally; disconnected pairs become ``UNREACHABLE``."""
        self._run(u, v, _graph_kernels.UNREACHABLE, strict=False, commit=True)

    @staticmethod
    def _bound(diameter_bound: int) -> int:
        # a disconnected result must fail even for an absurdly large bound
        return min(int(diameter_bound), _graph_kernels.UNREACHABLE - 1)

    def _run(self, u: int, v: int, bound: int, *, strict: bool, commit: bool) -> bool:
        u, v = int(u), int(v)  # one compiled signature whatever integer type comes in
        key = (u, v) if u < v else (v, u)
        k = self._index.get(key, -1)
        if k < 0 or not self._alive[k]:
            raise InvalidProblemError("links", f"({u}, {v}) is not a current link")
        if self.backend == "numba":
            diam = _decremental_kernels.delete_link(
                self._nbr,
                self._deg,
                self.dist,
                self.ecc,
                self._work,
                self._log,
                key[0],
                key[1],
                bound,
                strict,
                commit,
            )
        else:
            diam = self._delete_numpy(key[0], key[1], k, bound, strict, commit)
        if diam < 0:
            return False
        if commit:
            self._alive[k] = False
            self._diameter = int(diam)
        return True

    def _delete_numpy(self, u: int, v: int, k: int, bound: int, strict: bool, commit: bool) -> int:
        """Vectorised reference path: same contract as ``_decremental_kernels.delete_link``."""
        if strict and self._diameter > bound:
            return -1
        dist = self.dist
        du, dv = dist[u], dist[v]
        nu = np.fromiter(self._nbrs[u] - {v}, dtype=np.int64)
        nv = np.fromiter(self._nbrs[v] - {u}, dtype=np.int64)
        # far endpoint v for s (d(s,v) = d(s,u) + 1) and no other parent of v: affected
        far_v = (dv == du + 1) & ~(dist[nv] == du).any(axis=0)
        far_u = (du == dv + 1) & ~(dist[nu] == dv).any(axis=0)
        affected = np.flatnonzero(far_v | far_u)
        diam = self._diameter
        if affected.size:
            alive = self._alive.copy()
            alive[k] = False
            rows = hop_distances(self.n, self._links[alive], sources=affected)
            new_ecc = rows.max(axis=1)
            diam = max(diam, int(new_ecc.max()))
            if strict and diam > bound:
                return -1
        if commit:
            self._nbrs[u].discard(v)
            self._nbrs[v].discard(u)
            if affected.size:
                # every changed pair (s, x) has both ends affected, so rows keep symmetry
                dist[affected] = rows
                self.ecc[affected] = new_ecc
        return diam
