"""The covering formulation of the exact decision, solved by row generation.

Model. A binary ``x_e`` per base link (1 = keep) and, to state connectivity strongly, a
continuous ``y_a`` per arc (both orientations of every link) with ``y_uv + y_vu <= x_e``: a
fractional arborescence rooted at node 0, held by the directed cuts ``y(in(U)) >= 1`` for
every node set ``U`` without the root. These cuts describe the dominant of the arborescence
polytope (Edmonds), so the connectivity part of the relaxation is as tight as the minimum
spanning tree, where the undirected cuts ``x(delta(U)) >= 1`` lose up to a factor 2. The
diameter bound is the covering family ``x(S) >= 1`` over every link set ``S`` whose removal
from the base graph leaves some pair more than ``tau_D`` hops apart. Besides: fixed links
(presolve), the budget row when finite, ``sum x = n - 1`` in tree mode (``>=`` otherwise,
valid for every connected graph) and, once an incumbent exists, ``objective <= incumbent``.

Both families are exponential, so rows are generated. First the directed cuts of the
components Kruskal's algorithm forms (they carry the dual of the minimum spanning tree, so
the first relaxation already reaches the MST cost). LP phase: solve the relaxation, separate
directed cuts exactly by a maximum flow from the root to every node, and diameter cuts from
the graphs of links with ``x >= theta``. MIP phase: solve the MIP, certify its solution by
BFS, shrink the deleted links to minimal separating sets for the farthest violated pairs,
repeat until a solution certifies or the incumbent meets the bound.

Validity: if a feasible keep-set ``z`` had ``z(S) = 0``, its graph would lie inside
``base - S``, where ``d(s, t) > tau_D``, and deleting links never shortens a path; a
connected kept graph holds a spanning arborescence meeting every directed cut. So every
round's model is a relaxation of the true problem: its optimum and dual bound are lower
bounds on every feasible decision, and a certified optimal solution of it is optimal for
the true problem (within the relative gap).

Shrinking. With ``ds``/``dt`` the hop distances from ``s``/``t`` in the current graph ``H``
(kept links plus those re-added so far, ``d_H(s, t) > tau_D``), re-adding ``(u, v)`` restores
a short path iff ``min(ds[u] + dt[v], ds[v] + dt[u]) + 1 <= tau_D``, as a shortest path of
``H + (u, v)`` uses the new link at most once. A link failing the test is re-added (BFS
redone only if it shortens a distance, ``|ds[u] - ds[v]| >= 2``); a link passing it stays in
``S`` and keeps passing since ``H`` only grows, so the final ``S`` is minimal.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_array
from scipy.sparse.csgraph import breadth_first_order, maximum_flow

from .._graph_kernels import njit
from ..decision import Limit, Status
from ..decremental import DecrementalEccentricity
from ..graph import UNREACHABLE, eccentricities, hop_distances
from .mip import FormulationResult, certify, solve_highs

__all__ = ["minimal_cuts", "repair", "solve_covering", "violated_pairs"]

_EPS = 1e-6
_FLOW_SCALE = 1_000_000
_THETAS = (0.5, _EPS)  # thresholds of the LP phase's rounded graphs
_PAIRS = 64  # violated pairs separated per round
_RANDOM_ORDERS = 2  # shrink orders beside the cost order, for more diverse cuts
_LOOSE_GAP = 0.05  # MIP rounds before the first certified solution only feed separation
_LP_ROUNDS = 50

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


def _arc_lists(n: int, links: Int) -> tuple[Int, Int, Int]:
    """Both orientations of every link sorted by tail: (indptr, heads, link id of each arc)."""
    m = links.shape[0]
    tails = np.concatenate([links[:, 0], links[:, 1]])
    order = np.argsort(tails, kind="stable")
    heads = np.concatenate([links[:, 1], links[:, 0]])[order].astype(np.int64)
    arc_link = np.concatenate([np.arange(m), np.arange(m)])[order].astype(np.int64)
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(tails, minlength=n), out=indptr[1:])
    return indptr, heads, arc_link


def _split(flat: Int) -> list[Int]:
    return [c[:-1] for c in np.split(flat, np.flatnonzero(flat < 0) + 1)[:-1]]


def minimal_cuts(
    n: int, links: Int, keep: Mask, pairs: Int, diameter_bound: int, order: Int | None = None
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
    """
    deleted = np.flatnonzero(~keep) if order is None else np.asarray(order, dtype=np.int64)
    arcs = _arc_lists(n, links)
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    return _split(_shrink_cuts(links, *arcs, keep.copy(), deleted, pairs, int(diameter_bound)))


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
) -> int:
    """Minimal separating sets of the farthest pairs of the graph of ``keep``.

    Deleted links are re-added by falling ``score`` and in a few random orders. With
    ``xfull`` (LP phase) a set is kept only when it cuts the point ``xfull`` off.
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
            for cut in _split(_shrink_cuts(inst.links, *inst.arcs, keep, order, chunk, inst.bound)):
                if xfull is None or xfull[cut].sum() < 1.0 - _EPS:
                    found += rows.add(inst.column[cut], np.zeros(0, np.int64))
    return found


def _problem(
    inst: _Instance,
    rows: _Rows,
    weight: NDArray[np.float64],
    budget_rhs: float | None,
    tree: bool,
    integer: bool,
    upper: float | None,
) -> tuple[Any, Any, Any]:
    """The current model as a CVXPY problem, with its x (free links) and y (arcs)."""
    import cvxpy as cp

    k, m = inst.free.size, len(inst.links)
    x = cp.Variable(k, boolean=integer)
    y = cp.Variable(2 * m, nonneg=True)
    select = csr_array((np.ones(k), (inst.free, np.arange(k))), shape=(m, k))
    cons = [y[:m] + y[m:] <= select @ x + inst.fixed.astype(np.float64)]
    if not integer:
        cons += [x >= 0, x <= 1]
    if rows.entries:
        ax, ay = rows.matrices()
        cons.append(ax @ x + ay @ y >= 1)
    if budget_rhs is not None:
        cons.append(inst.cost[inst.free] @ x <= budget_rhs)
    target = inst.n - 1 - int(inst.fixed.sum())
    cons.append(cp.sum(x) == target if tree else cp.sum(x) >= target)
    if upper is not None:
        cons.append(weight @ x <= upper)
    return cp.Problem(cp.Minimize(weight @ x), cons), x, y


def solve_covering(
    n: int,
    links: Int,
    cost: NDArray[np.float64],
    diameter_bound: int,
    fixed: Mask,
    budget_limit: float,
    objective: str = "cost",
    tree: bool = False,
    time_limit: float = 10.0,
    mip_rel_gap: float = 1e-6,
) -> FormulationResult:
    """Exact decision by row generation on the covering model, certified by BFS.

    Parameters
    ----------
    n, links, cost
        Nodes, base links (m, 2) and their estimated costs.
    diameter_bound : int
        tau_D.
    fixed : ndarray of bool, shape (m,)
        Links every optimum keeps (presolve, e.g. :func:`~solvers.methods.mip.fixed_links`).
    budget_limit : float
        ``budget - budget_margin`` (``inf``: no budget row).
    objective : {"cost", "keep_most"}
        Minimise the kept cost, or the number of deleted links.
    tree : bool
        Exactly ``n - 1`` kept links.
    time_limit, mip_rel_gap : float
        Wall-clock limit over all rounds, and the relative gap that proves optimality.

    Returns
    -------
    FormulationResult
        ``keep`` certified (or None); ``objective``/``bound`` in the units of
        ``objective`` (kept cost, or deleted links); ``extra`` counts rounds and rows.

    Examples
    --------
    >>> links = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]])
    >>> cost = np.array([1.0, 1.0, 1.0, 1.0, 3.0])
    >>> r = solve_covering(4, links, cost, 2, np.zeros(5, bool), math.inf)
    >>> r.status.value, r.objective, r.keep.tolist()
    ('OPTIMAL', 4.0, [True, True, True, True, False])
    """
    search = _Search(n, links, cost, int(diameter_bound), fixed, budget_limit, objective, tree)
    search.deadline = search.t0 + float(time_limit)
    search.gap = float(mip_rel_gap)
    base_diameter = int(eccentricities(hop_distances(n, links)).max()) if n else 0
    if base_diameter > diameter_bound:
        reason = "disconnected" if base_diameter >= UNREACHABLE else f"of diameter {base_diameter}"
        search.status = Status.INFEASIBLE
        search.message = (
            f"the base graph is {reason}, above diameter_bound {diameter_bound}; "
            "no deletion can meet the bound"
        )
    elif search.inst.free.size == 0 or n < 2:
        search.offer(np.ones(len(links), dtype=bool))
        search.bound = search.best_value
        if search.best is None:
            search.infeasible()
    else:
        search.lp_phase()
        if search.status is not Status.INFEASIBLE:
            search.mip_phase()
    return search.result()


class _Search:
    """State of the row generation: rows, incumbent, best bound, timings."""

    def __init__(
        self,
        n: int,
        links: Int,
        cost: NDArray[np.float64],
        bound: int,
        fixed: Mask,
        budget_limit: float,
        objective: str,
        tree: bool,
    ) -> None:
        self.t0 = time.perf_counter()
        self.deadline, self.gap = math.inf, 0.0
        m = len(links)
        free = np.flatnonzero(~fixed)
        column = np.full(m, -1, dtype=np.int64)
        column[free] = np.arange(free.size)
        self.inst = _Instance(n, links, cost, bound, fixed, free, column, _arc_lists(n, links))
        self.rows = _Rows(free.size, 2 * m)
        self.objective, self.tree, self.budget_limit = objective, tree, budget_limit
        fixed_cost = float(cost[fixed].sum())
        if objective == "cost":
            self.weight, self.base = cost[free], fixed_cost
        else:  # minimise the deletions k - sum(x) through -sum(x)
            self.weight, self.base = -np.ones(free.size), float(free.size)
        self.budget_rhs = budget_limit - fixed_cost if math.isfinite(budget_limit) else None
        self.build_s = self.solve_s = 0.0
        self.lp_rounds = self.mip_rounds = 0
        self.bound: float | None = None
        self.status, self.limit, self.message = Status.NO_SOLUTION_FOUND, Limit.NONE, ""
        self.best: Mask | None = None
        self.best_value = math.inf

    def value(self, keep: Mask) -> float:
        if self.objective == "cost":
            return float(self.inst.cost[keep].sum())
        return float((~keep).sum())

    def tolerance(self) -> float:
        """How much a better solution must beat the incumbent by to matter."""
        if self.objective == "cost":
            return max(self.gap * abs(self.best_value), 1e-9)
        return 1.0 - _EPS  # deletions are integers

    def raise_bound(self, bound: float) -> None:
        if self.objective != "cost":
            bound = math.ceil(bound - _EPS)
        # under the cut-off row a bound speaks of better solutions only; none is below best
        bound = min(bound, self.best_value)
        self.bound = bound if self.bound is None else max(self.bound, bound)

    def closed(self) -> bool:
        if self.best is None or self.bound is None:
            return False
        return self.best_value - self.bound <= self.tolerance() * (1 + 1e-9) + 1e-12

    def offer(self, keep: Mask | None) -> None:
        """Take ``keep`` as incumbent if it certifies and beats the current one."""
        inst = self.inst
        if keep is None or (self.tree and int(keep.sum()) != inst.n - 1):
            return
        cert = certify(inst.n, inst.links, keep, inst.cost, self.budget_limit)
        if cert.ok(inst.bound) and self.value(keep) < self.best_value:
            self.best, self.best_value = keep, self.value(keep)

    def infeasible(self) -> None:
        self.status = Status.INFEASIBLE
        what = "spanning tree" if self.tree else "kept graph"
        budget = ""
        if self.budget_rhs is not None:
            budget = f" within budget - budget_margin ({self.budget_limit:.6g})"
        self.message = f"no {what} meets diameter_bound {self.inst.bound}{budget}"
        if budget:
            self.message += "; the budget is below the cheapest graph meeting the bound"

    def _solve(self, integer: bool, gap: float) -> tuple[Any, Any, Any, Any]:
        t = time.perf_counter()
        upper = None
        if self.best is not None:
            upper = self.best_value - self.base - self.tolerance()
        prob, x, y = _problem(
            self.inst, self.rows, self.weight, self.budget_rhs, self.tree, integer, upper
        )
        built = time.perf_counter() - t
        out = solve_highs(prob, x, self.deadline - time.perf_counter(), gap)
        self.build_s += built + out.compile_seconds
        self.solve_s += out.solve_seconds
        return prob, x, y, out

    def lp_phase(self) -> None:
        """Relaxation rounds with exact directed-cut and heuristic diameter separation."""
        inst = self.inst
        _kruskal_cuts(inst, self.rows)
        xfull = None
        while self.lp_rounds < _LP_ROUNDS and time.perf_counter() < self.deadline:
            prob, x, y, out = self._solve(False, self.gap)
            self.lp_rounds += 1
            if out.status is Status.INFEASIBLE:
                self.infeasible()
                return
            if out.status is not Status.OPTIMAL or x.value is None or y.value is None:
                return
            self.raise_bound(self.base + float(prob.value))
            xfull = np.ones(len(inst.links))
            xfull[inst.free] = np.clip(x.value, 0.0, 1.0)
            found = _directed_cuts(inst, np.asarray(y.value), self.rows, self.deadline)
            for theta in _THETAS:
                found += _diameter_cuts(
                    inst, xfull >= theta, xfull, self.rows, xfull, deadline=self.deadline
                )
            if found == 0:
                break
        if xfull is not None:
            self._repair(xfull >= 0.5)

    def _repair(self, keep: Mask) -> None:
        if not self.tree:
            inst = self.inst
            prune = self.objective == "cost"
            self.offer(
                repair(
                    inst.n,
                    inst.links,
                    inst.cost,
                    keep,
                    inst.bound,
                    inst.fixed,
                    prune,
                    deadline=self.deadline,
                )
            )

    def mip_phase(self) -> None:
        """MIP rounds: certify each solution, separate minimal diameter cuts, repeat."""
        inst = self.inst
        gap = max(self.gap, _LOOSE_GAP)
        while not self.closed():
            if time.perf_counter() >= self.deadline:
                self.limit = Limit.TIME
                return
            _, _, y, out = self._solve(True, gap)
            self.mip_rounds += 1
            if out.bound is not None:
                self.raise_bound(self.base + out.bound)
            if out.status is Status.INFEASIBLE:
                if self.best is None:
                    self.infeasible()
                else:  # nothing beats the incumbent by more than the tolerance
                    self.raise_bound(self.best_value - self.tolerance())
                return
            if out.x is None:
                self.limit, self.message = out.limit, out.message
                if out.status is Status.NUMERICAL_ERROR:
                    self.status = out.status
                return
            keep = inst.fixed.copy()
            keep[inst.free] = out.x
            if eccentricities(hop_distances(inst.n, inst.links[keep])).max() <= inst.bound:
                before = self.best_value
                self.offer(keep)
                if self.best_value == before:
                    self.status = Status.NUMERICAL_ERROR
                    self.message = "a certified solution failed the budget or the cut-off"
                    return
                gap = self.gap
                continue  # the next round, at the target gap, closes the gap or improves
            self._repair(keep)
            if out.status is not Status.OPTIMAL:
                self.limit, self.message = out.limit, out.message
                return
            found = _diameter_cuts(
                inst, keep, inst.cost, self.rows, seed=self.mip_rounds, deadline=self.deadline
            )
            if y.value is not None:
                found += _directed_cuts(inst, np.asarray(y.value), self.rows, self.deadline)
            if found == 0 and time.perf_counter() >= self.deadline:
                self.limit = Limit.TIME
                return
            if found == 0:
                self.status = Status.NUMERICAL_ERROR
                self.message = "no violated row found for an uncertified solution"
                return

    def result(self) -> FormulationResult:
        status, limit = self.status, self.limit
        if status is Status.NUMERICAL_ERROR and self.best is not None:
            status, limit = Status.FEASIBLE, Limit.OTHER
        elif status is Status.NO_SOLUTION_FOUND and self.best is not None:
            status = Status.OPTIMAL if self.closed() else Status.FEASIBLE
        extra = {
            "lp_rounds": self.lp_rounds,
            "mip_rounds": self.mip_rounds,
            "diameter_cuts": self.rows.diameter_cuts,
            "directed_cuts": self.rows.directed_cuts,
        }
        return FormulationResult(
            None if status is Status.INFEASIBLE else self.best,
            status,
            limit if status is not Status.OPTIMAL else Limit.NONE,
            None if self.best is None else self.best_value,
            self.bound,
            self.build_s,
            self.solve_s,
            self.lp_rounds + self.mip_rounds,
            self.message,
            extra,
        )
