"""Exact eccentricities under link deletions (the paper's "New central node selection").

Deleting link (u, v) can only lengthen shortest paths, and only from a source ``s`` for
which the far endpoint (say ``v``, with ``d(s, v) = d(s, u) + 1``) has no other neighbour
one hop nearer to ``s``; every other source keeps all its distances. For an affected
source the nodes whose distance grows form the set ``A``: the far endpoint, then, level by
level, every node all of whose parents lie in ``A``. Only ``A`` is re-settled, by a BFS
whose entry points are the unaffected neighbours of ``A``. The eccentricity becomes
``max(ecc[s], max new distance over A)``; nodes of ``A`` that cannot be reached again are
cut off (the link was a bridge) and get :data:`~solvers.graph.UNREACHABLE`.

This is the shortest-path-count argument of the paper made local: "every shortest path
uses the link" is decided from parent sets instead of path counts, and the new single
source distances are recomputed for ``A`` only rather than for the whole graph. The test
of a deletion against a diameter bound stops at the first distance above the bound.

Backends: ``"numba"`` runs compiled kernels on a mutable padded neighbour list;
``"numpy"`` finds the affected sources with vectorised comparisons and reruns
``scipy.sparse.csgraph`` BFS from them. Both are exact and give identical results.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _kernels
from .errors import InvalidProblemError
from .graph import _arcs, _check_graph, central_node, eccentricities, hop_distances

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
        if backend == "numba" and not _kernels.NUMBA_AVAILABLE:
            raise InvalidProblemError("backend", "numba is not installed")
        if backend == "auto":
            backend = "numba" if _kernels.NUMBA_AVAILABLE else "numpy"
        self.backend = backend
        self.n = int(n)
        self._links = _check_graph(n, links)
        self._alive = np.ones(self._links.shape[0], dtype=np.bool_)
        self._index = {
            (min(a, b), max(a, b)): k for k, (a, b) in enumerate(self._links.tolist())
        }
        if len(self._index) != self._links.shape[0]:
            raise InvalidProblemError("links", "duplicate links")
        if backend == "numba":
            self._nbr, self._deg = self._neighbour_rows()
            self.dist = _kernels.all_pairs_hops(self._nbr, self._deg)
        else:
            self._nbrs = [set[int]() for _ in range(self.n)]
            for a, b in self._links.tolist():
                self._nbrs[a].add(b)
                self._nbrs[b].add(a)
            self.dist = hop_distances(self.n, self._links)
        self.ecc = eccentricities(self.dist)
        self._diameter = int(self.ecc.max()) if self.n else 0

    def _neighbour_rows(self) -> tuple[NDArray[np.int32], NDArray[np.int32]]:
        """Padded neighbour rows ``nbr[i, :deg[i]]`` for the numba kernels."""
        indptr, heads, _, tails = _arcs(self.n, self._links)
        deg = np.diff(indptr).astype(np.int32)
        width = max(int(deg.max()) if self.n else 0, 1)
        nbr = np.full((self.n, width), -1, dtype=np.int32)
        nbr[tails, np.arange(tails.shape[0]) - indptr[tails]] = heads
        return nbr, deg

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

    def delete(self, u: int, v: int) -> None:
        """Delete (u, v) unconditionally; disconnected pairs become ``UNREACHABLE``."""
        self._run(u, v, _kernels.UNREACHABLE, strict=False, commit=True)

    @staticmethod
    def _bound(diameter_bound: int) -> int:
        # a disconnected result must fail even for an absurdly large bound
        return min(int(diameter_bound), _kernels.UNREACHABLE - 1)

    def _run(self, u: int, v: int, bound: int, *, strict: bool, commit: bool) -> bool:
        key = (u, v) if u < v else (v, u)
        k = self._index.get(key, -1)
        if k < 0 or not self._alive[k]:
            raise InvalidProblemError("links", f"({u}, {v}) is not a current link")
        if self.backend == "numba":
            diam = _kernels.delete_link(
                self._nbr, self._deg, self.dist, self.ecc, key[0], key[1], bound, strict, commit
            )
        else:
            diam = self._delete_numpy(key[0], key[1], k, bound, strict, commit)
        if diam < 0:
            return False
        if commit:
            self._alive[k] = False
            self._diameter = int(diam)
        return True

    def _delete_numpy(
        self, u: int, v: int, k: int, bound: int, strict: bool, commit: bool
    ) -> int:
        """Vectorised reference path: same contract as ``_kernels.delete_link``."""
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
