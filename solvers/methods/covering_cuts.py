"""Separation for the covering formulation: its two row families, found and shrunk.

:mod:`solvers.methods.covering` states connectivity by directed cuts ``y(in(U)) >= 1`` over
node sets ``U`` without the root (node 0) and the diameter bound by covering rows
``x(S) >= 1`` over link sets ``S`` whose removal from the base graph leaves some pair more
than ``tau_D`` hops apart. This module finds violated rows of both families and keeps them
in a :class:`_Rows` store; it also holds :func:`repair`, which turns an uncertified keep-set
into a feasible one.

Validity. If a feasible keep-set ``z`` had ``z(S) = 0``, its graph would lie inside
``base - S``, where ``d(s, t) > tau_D``, and deleting links never shortens a path; a
connected kept graph holds a spanning arborescence rooted at 0, which meets every directed
cut. So every row generated here holds at every feasible decision.

Directed cuts. The first ones are those of the components Kruskal's algorithm forms (they
carry the dual of the minimum spanning tree). Later ones are separated exactly: ``y``
violates a cut iff the maximum flow from the root to some node is below 1, and the nodes the
root does not reach in the residual graph of that flow then form the violated ``U``.

Diameter cuts come from the farthest pairs of a rounded graph (:func:`violated_pairs`),
each shrunk to a minimal separating set by
:func:`~solvers.methods.cut_shrinking.minimal_cuts` (compiled, with a numpy twin).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_array
from scipy.sparse.csgraph import breadth_first_order, maximum_flow

from ..decremental import DecrementalEccentricity
from ..graph import eccentricities, hop_distances
from .cut_shrinking import _shrink, minimal_cuts

__all__ = ["minimal_cuts", "repair", "violated_pairs"]

_EPS = 1e-6
_FLOW_SCALE = 1_000_000
_PAIRS = 64  # violated pairs separated per round
_RANDOM_ORDERS = 2  # shrink orders beside the cost order, for more diverse cuts

Int = NDArray[np.int64]
Mask = NDArray[np.bool_]


def violated_pairs(dist: NDArray[np.int32], diameter_bound: int, most: int) -> Int:
    """Up to ``most`` pairs farther apart than the bound: each node with its farthest node.

    Pairs are unordered and distinct, the farthest (and disconnected) first.

    Examples
    --------
    >>> violated_pairs(hop_distances(4, [[0, 1], [1, 2], [2, 3]]), 2, 10).tolist()
    [[0, 3]]
    """
    ecc = eccentricities(dist)
    src = np.flatnonzero(ecc > diameter_bound)
    if src.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    tgt = np.argmax(dist[src], axis=1)
    pairs = np.unique(np.stack([np.minimum(src, tgt), np.maximum(src, tgt)], axis=1), axis=0)
    far = dist[pairs[:, 0], pairs[:, 1]]
    return pairs[np.argsort(-far, kind="stable")][:most].astype(np.int64)


@dataclass
class _Rows:
    """Generated rows ``x(X) + y(Y) >= rhs`` over the free links' x and the arcs' y."""

    k: int
    arcs: int
    entries: list[tuple[Int, Int]] = field(default_factory=list)
    seen: set[bytes] = field(default_factory=set)
    diameter_cuts: int = 0
    directed_cuts: int = 0

    def add(self, xcols: Int, ycols: Int) -> int:
        xcols, ycols = np.unique(xcols), np.unique(ycols)
        key = xcols.tobytes() + b"|" + ycols.tobytes()
        if key in self.seen:
            return 0
        self.seen.add(key)
        self.entries.append((xcols, ycols))
        if ycols.size:
            self.directed_cuts += 1
        else:
            self.diameter_cuts += 1
        return 1

    def matrices(self) -> tuple[csr_array, csr_array]:
        def block(part: int, width: int) -> csr_array:
            cols = [e[part] for e in self.entries]
            indptr = np.concatenate([[0], np.cumsum([c.size for c in cols])])
            data = np.ones(int(indptr[-1]))
            return csr_array((data, np.concatenate(cols), indptr), shape=(len(cols), width))

        return block(0, self.k), block(1, self.arcs)


@dataclass
class _Instance:
    """One covering solve's data, with the index maps the separation needs."""

    n: int
    links: Int
    cost: NDArray[np.float64]
    bound: int
    fixed: Mask
    free: Int
    column: Int  # link -> column of x (-1 for fixed links)
    arcs: tuple[Int, Int, Int]

    @property
    def tails(self) -> Int:
        return np.concatenate([self.links[:, 0], self.links[:, 1]])

    @property
    def heads(self) -> Int:
        return np.concatenate([self.links[:, 1], self.links[:, 0]])


def _entering(inst: _Instance, inside: Mask) -> Int:
    """Arcs (as y columns: link e forward is e, backward is m + e) entering ``inside``."""
    return np.flatnonzero(~inside[inst.tails] & inside[inst.heads])


def _kruskal_cuts(inst: _Instance, rows: _Rows) -> None:
    """Directed cuts of every component Kruskal's algorithm forms (or of its complement
    when it holds the root): the laminar family that supports the MST's dual."""
    n = inst.n
    label = np.arange(n)
    sets = [label == v for v in range(1, n)] + [label != 0]
    for e in np.argsort(inst.cost, kind="stable"):
        a, b = label[inst.links[e]]
        if a != b:
            label[label == b] = a
            inside = label == a
            sets.append(~inside if inside[0] else inside)
    for inside in sets:
        if inside.any():
            rows.add(np.zeros(0, np.int64), _entering(inst, inside))


def _directed_cuts(inst: _Instance, y: NDArray[np.float64], rows: _Rows, deadline: float) -> int:
    """Exact separation of ``y(in(U)) >= 1``: a maximum flow from node 0 to every node."""
    n = inst.n
    cap = np.rint(np.clip(y, 0.0, 1.0) * _FLOW_SCALE).astype(np.int32)
    graph = csr_array((cap, (inst.tails, inst.heads)), shape=(n, n))
    found = 0
    covered = np.zeros(n, dtype=bool)
    for sink in range(1, n):
        if covered[sink] or time.perf_counter() > deadline:
            continue
        flow = maximum_flow(graph, 0, sink, method="dinic")
        if flow.flow_value >= (1.0 - _EPS) * _FLOW_SCALE:
            continue
        residual = csr_array(graph - flow.flow)
        residual.data = (residual.data > 0).astype(np.float64)
        residual.eliminate_zeros()
        reach = breadth_first_order(residual, 0, directed=True, return_predecessors=False)
        inside = np.ones(n, dtype=bool)
        inside[reach] = False
        arcs = _entering(inst, inside)
        if y[arcs].sum() < 1.0 - _EPS:
            found += rows.add(np.zeros(0, np.int64), arcs)
        covered |= inside
    return found


def _diameter_cuts(
    inst: _Instance,
    keep: Mask,
    score: NDArray[np.float64],
    rows: _Rows,
    xfull: NDArray[np.float64] | None = None,
    seed: int = 0,
    deadline: float = math.inf,
    backend: str = "auto",
) -> int:
    """Minimal separating sets of the farthest pairs of the graph of ``keep``.

    Deleted links are re-added by falling ``score`` and in a few random orders. With
    ``xfull`` (LP phase) a set is kept only when it cuts the point ``xfull`` off.
    ``backend`` chooses the shrink's implementation (see :func:`minimal_cuts`).
    """
    pairs = violated_pairs(hop_distances(inst.n, inst.links[keep]), inst.bound, _PAIRS)
    if len(pairs) == 0:
        return 0
    deleted = np.flatnonzero(~keep)
    rng = np.random.default_rng(seed)
    orders = [deleted[np.argsort(-score[deleted], kind="stable")]]
    orders += [rng.permutation(deleted) for _ in range(_RANDOM_ORDERS)]
    found = 0
    for order in orders:
        for start in range(0, len(pairs), 8):  # in chunks, to stop at the deadline
            if time.perf_counter() > deadline:
                return found
            chunk = pairs[start : start + 8]
            for cut in _shrink(inst.links, inst.arcs, keep, order, chunk, inst.bound, backend):
                if xfull is None or xfull[cut].sum() < 1.0 - _EPS:
                    found += rows.add(inst.column[cut], np.zeros(0, np.int64))
    return found


def repair(
    n: int,
    links: Int,
    cost: NDArray[np.float64],
    keep: Mask,
    diameter_bound: int,
    fixed: Mask,
    prune: bool = True,
    most_pairs: int = 256,
    deadline: float = math.inf,
) -> Mask | None:
    """A kept set meeting the diameter bound built from ``keep``; None if none exists.

    Adds deleted links back one at a time, each time the one bringing the most violated
    pairs within the bound per unit cost (or, when none does alone, shortening them the
    most), until the bound holds; then, with ``prune``, deletes the kept links that are not
    ``fixed``, dearest first, while connectivity and the bound hold. Also None when the
    ``deadline`` (a ``time.perf_counter()`` value) passes first.

    Examples
    --------
    >>> ring = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    >>> out = repair(4, ring, np.array([1.0, 1, 1, 5]), np.array([1, 1, 0, 0], bool), 3,
    ...              np.zeros(4, bool))
    >>> out.tolist()
    [True, True, True, False]
    """
    tau = int(diameter_bound)
    if eccentricities(hop_distances(n, links)).max() > tau:
        return None
    out = keep | fixed
    eps = 1e-9 + 1e-3 * float(cost.mean()) if cost.size else 1.0
    while True:
        if time.perf_counter() > deadline:
            return None
        dist = np.minimum(hop_distances(n, links[out]), 2 * n).astype(np.int64)
        pi, pj = np.nonzero(np.triu(dist > tau, 1))
        if pi.size == 0:
            break
        if pi.size > most_pairs:
            pick = np.linspace(0, pi.size - 1, most_pairs).astype(np.int64)
            pi, pj = pi[pick], pj[pick]
        cand = np.flatnonzero(~out)
        a, b = links[cand, 0], links[cand, 1]
        di, dj = dist[pi], dist[pj]
        via = np.minimum(di[:, a] + dj[:, b], di[:, b] + dj[:, a]) + 1
        score = (via <= tau).sum(axis=0).astype(np.float64)
        if score.max() == 0:
            score = np.maximum(dist[pi, pj][:, None] - via, 0).sum(axis=0).astype(np.float64)
        if score.max() == 0:
            out[:] = True  # no single link helps: restore all (the base meets the bound)
            continue
        out[cand[int(np.argmax(score / (cost[cand] + eps)))]] = True
    if prune:
        cand = np.flatnonzero(out & ~fixed)
        cand = cand[np.argsort(-cost[cand], kind="stable")]
        gone = DecrementalEccentricity(n, links[out]).try_delete_many(links[cand], tau)
        out[cand[gone]] = False
    return out
