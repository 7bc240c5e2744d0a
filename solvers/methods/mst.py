"""The paper's baselines: Method B (MST) and Method C (MST with the diameter bound).

Method B keeps a minimum spanning tree of the estimated link costs and deletes the rest,
with no regard to the diameter. Method C starts from the same tree and repairs its
diameter the way the paper describes: while the tree is too deep, try every swap of a link
on the current diameter path for a non-tree link reconnecting the two halves, and take the
swap giving the smallest diameter (ties: the smallest cost increase, then the lowest link
ids), all candidates priced at once from the tree's hop matrix. When no swap shortens
the diameter, fall back to the cheapest breadth-first-search tree within the bound grown
from a node or from a link (each node keeping its cheapest link one layer up), and keep
the base graph only when none is within it.
"""

from __future__ import annotations

import itertools
import time

import numpy as np
from numpy.typing import NDArray

from ..decision import Limit, Status
from ..graph import eccentricities, hop_distances
from ..trees import (
    breadth_first_tree,
    cheapest_layered_trees,
    link_ids,
    minimum_spanning_tree_mask,
)
from .base import DecisionContext, MethodResult, OptionSpec, base_graph_too_wide

__all__ = ["MST_DIAMETER_OPTIONS", "mst", "mst_diameter", "spanning_tree_mask"]

MST_DIAMETER_OPTIONS = {
    "max_swaps": OptionSpec(
        1000, int, "Most diameter-path swaps Method C tries before falling back.", minimum=0
    ),
}


def spanning_tree_mask(
    n: int, links: NDArray[np.int64], cost: NDArray[np.float64]
) -> NDArray[np.bool_]:
    """Mask over ``links`` of a minimum spanning tree of the estimated costs.

    A minimum spanning tree depends only on the order of the weights, so the tree is
    computed on the costs' ranks (1 for the cheapest, equal costs sharing one): positive,
    as the sparse matrix needs (it would drop a zero-cost link), and exact at any scale.
    A shift such as ``cost - cost.min() + 1`` rounded away differences below about 1e-16
    and, with link costs of 1e-20, kept a stretched link over a free one.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : ndarray of int, shape (m, 2)
        Base links, no duplicates.
    cost : ndarray of float, shape (m,)
        Estimated link costs (any sign; zero costs are fine).

    Returns
    -------
    ndarray of bool, shape (m,)
        The kept links: a minimum spanning forest, all False for fewer than two nodes.

    Examples
    --------
    >>> links = np.array([[0, 1], [1, 2], [0, 2]])
    >>> spanning_tree_mask(3, links, np.array([0.0, 0.5, 0.2])).tolist()
    [True, False, True]
    """
    if n <= 1 or len(links) == 0:
        return np.zeros(len(links), dtype=bool)
    _, rank = np.unique(cost, return_inverse=True)
    return minimum_spanning_tree_mask(n, links, rank.astype(np.float64) + 1.0)


def _tree_diameter_path(n: int, tree_links: NDArray[np.int64]) -> tuple[int, list[int]]:
    """Diameter of a tree and the node sequence of one longest path (double sweep)."""
    order, _ = breadth_first_tree(n, tree_links, 0)
    far = int(order[-1])
    order, pred = breadth_first_tree(n, tree_links, far)
    end = int(order[-1])
    path = [end]
    while path[-1] != far:
        path.append(int(pred[path[-1]]))
    return len(path) - 1, path


def _tree_diameter(n: int, tree_links: NDArray[np.int64]) -> int:
    return _tree_diameter_path(n, tree_links)[0]


def mst(ctx: DecisionContext) -> MethodResult:
    """Method B: keep a minimum spanning tree of the estimated costs, no additions.

    Parameters
    ----------
    ctx : DecisionContext
        The scored problem; only ``link_cost`` and the graph are used.

    Returns
    -------
    MethodResult
        Every link off the tree deleted; the diameter bound is not enforced.

    Examples
    --------
    >>> from solvers.decide import decide
    >>> from solvers.examples import example_problem
    >>> pb = example_problem()
    >>> len(decide(pb, "mst").deleted_links) == len(pb.links) - (len(pb.nodes) - 1)
    True
    """
    pb = ctx.problem
    t0 = time.perf_counter()
    keep = spanning_tree_mask(pb.n, pb.links, ctx.link_cost)
    return MethodResult(
        deleted=~keep,
        added=np.zeros(0, dtype=np.int64),
        objective=float(ctx.link_cost[keep].sum()),
        solve_seconds=time.perf_counter() - t0,
        message="minimum spanning tree; the diameter bound is not enforced",
    )


def mst_diameter(ctx: DecisionContext) -> MethodResult:
    """Method C: the MST repaired by diameter-path swaps, with the BFS-tree fallback.

    Parameters
    ----------
    ctx : DecisionContext
        The scored problem; option ``max_swaps`` caps the swaps.

    Returns
    -------
    MethodResult
        A spanning tree within the diameter bound when one is found (FEASIBLE), otherwise
        nothing deleted; INFEASIBLE when the base graph itself is too wide.
        ``extra["swaps"]`` counts the swaps made.

    Examples
    --------
    >>> from solvers.decide import decide
    >>> from solvers.examples import example_problem
    >>> d = decide(example_problem(), "mst_diameter")
    >>> d.status.value, d.diameter_after_deletion <= 8
    ('FEASIBLE', True)
    """
    pb = ctx.problem
    n, links, cost = pb.n, pb.links, ctx.link_cost
    bound = pb.parameters.diameter_bound
    t0 = time.perf_counter()
    hops = hop_distances(n, links)
    base_diameter = int(eccentricities(hops).max()) if n else 0
    if base_diameter > bound:  # deleting links never shortens a path
        return MethodResult(
            deleted=np.zeros(len(links), dtype=bool),
            added=np.zeros(0, dtype=np.int64),
            status=Status.INFEASIBLE,
            message=base_graph_too_wide(base_diameter, bound),
            objective=float(cost.sum()),
            solve_seconds=time.perf_counter() - t0,
            diameter_before=base_diameter,
            extra={"swaps": 0},
        )
    keep = spanning_tree_mask(n, links, cost)
    message = ""
    swaps, cap, stalled = 0, int(ctx.options["max_swaps"]), False
    diam, path = _tree_diameter_path(n, links[keep]) if n > 1 else (0, [0])
    while diam > bound and swaps < cap:
        best = _best_swap(n, links, cost, keep, path)
        if best is None or best[0] >= diam:
            stalled = True
            break
        _, _, f, g = best
        keep[f], keep[g] = False, True
        swaps += 1
        diam, path = _tree_diameter_path(n, links[keep])
    status, limit = Status.FEASIBLE, Limit.NONE
    if diam > bound:
        # the swaps ended without meeting the bound: no improving swap, or the cap
        why = f"swaps stalled after {swaps}" if stalled else f"max_swaps ({cap}) reached"
        limit = Limit.NONE if stalled else Limit.ITERATION
        fallback = _layered_fallback(n, links, cost, hops, bound, pb.central_node)
        if fallback is not None:
            keep, diam, root = fallback
            message = f"{why}; fell back to the cheapest BFS tree within the bound ({root})"
        else:
            # the base graph meets the bound (checked above): keeping it all is a decision
            message = (
                f"no spanning tree found with diameter <= {bound} ({why} at diameter {diam}; "
                f"no BFS tree from a node or a link meets it); nothing deleted, the base "
                f"graph meets the bound"
            )
            keep, diam = np.ones(len(links), dtype=bool), base_diameter
    else:
        message = f"{swaps} diameter-path swaps"
    return MethodResult(
        deleted=~keep,
        added=np.zeros(0, dtype=np.int64),
        status=status,
        limit=limit,
        message=message,
        objective=float(cost[keep].sum()),
        solve_seconds=time.perf_counter() - t0,
        diameter_before=base_diameter,
        extra={"swaps": swaps},
    )


def _best_swap(
    n: int,
    links: NDArray[np.int64],
    cost: NDArray[np.float64],
    keep: NDArray[np.bool_],
    path: list[int],
) -> tuple[int, float, int, int] | None:
    """The best (diameter, cost increase, removed, added) swap on the diameter path.

    Removing tree link ``f = (a, b)`` splits the tree into the side ``A`` of ``a`` and the
    side ``B`` of ``b``; a tree path inside one side never uses ``f``, so the tree's hop
    matrix gives the hop distances within each side. Adding ``g = (u, v)``, ``u`` in ``A``
    and ``v`` in ``B``, makes a tree whose longest path stays in one side or crosses ``g``
    once, so its diameter is ``max(diam_A, diam_B, ecc_A[u] + 1 + ecc_B[v])``: one hop
    matrix per call prices every candidate of every path link.
    """
    tree_hops = hop_distances(n, links[keep]).astype(np.int64)
    ends = np.array(path, dtype=np.int64)
    path_links = link_ids(n, links, np.stack([ends[:-1], ends[1:]], axis=1))
    outside = np.flatnonzero(~keep)
    best: tuple[int, float, int, int] | None = None
    for f, a, b in zip(path_links.tolist(), path[:-1], path[1:], strict=True):
        side = tree_hops[a] < tree_hops[b]  # nodes left on a's side once f is removed
        in_u, in_v = side[links[outside, 0]], side[links[outside, 1]]
        crossing = in_u != in_v
        if not crossing.any():
            continue
        g = outside[crossing]
        # ecc_A[w] for w in A (and ecc_B for w in B): the farthest node of the same side
        ecc_a = np.where(side[None, :], tree_hops, -1).max(axis=1)
        ecc_b = np.where(side[None, :], -1, tree_hops).max(axis=1)
        diam_ab = max(int(ecc_a[side].max()), int(ecc_b[~side].max()))
        u = np.where(in_u[crossing], links[g, 0], links[g, 1])  # the endpoint in A
        v = np.where(in_u[crossing], links[g, 1], links[g, 0])
        diam = np.maximum(ecc_a[u] + 1 + ecc_b[v], diam_ab)
        rise = cost[g] - cost[f]
        k = int(np.lexsort((g, rise, diam))[0])
        key = (int(diam[k]), float(rise[k]), int(f), int(g[k]))
        if best is None or key < best:
            best = key
    return best


def _layered_fallback(
    n: int,
    links: NDArray[np.int64],
    cost: NDArray[np.float64],
    hops: NDArray[np.int32],
    bound: int,
    central: int,
) -> tuple[NDArray[np.bool_], int, str] | None:
    """The cheapest BFS tree within the bound, grown from a node or from a link.

    A BFS tree from node ``r`` has depth ``ecc(r)``, so diameter at most ``2 ecc(r)``; one
    from link ``(u, v)`` (both ends at depth 0, the link kept) at most ``2 d + 1`` with
    ``d`` the larger distance of a node to the nearer end. An unweighted graph's spanning
    tree of least diameter is among these trees, so when some spanning tree meets an odd
    bound that the central node's tree misses, a link root finds it (a reviewer's 8-node
    team of diameter 3: the base graph was kept whole while a 3-hop tree existed). Each
    candidate keeps the cheapest parent link per node (:func:`cheapest_layered_trees`), the
    candidates are tried in order of cost (ties: the central node, the other nodes, then
    the links, by index), and the first within the bound is taken. None when no candidate
    meets it (a 6-cycle has diameter 3, each of its spanning trees 5).
    """
    if n <= 1:
        return None
    # candidate roots: nodes first (the central node leading), then links; a candidate is
    # its roots' row of depths and the link joining two roots (-1 for a node)
    nodes = np.array([central, *(v for v in range(n) if v != central)])
    node_ecc = hops[nodes].max(axis=1)
    link_far = np.concatenate(
        [_link_depths(hops, links, ks).max(axis=1) for ks in _blocks(len(links), n)]
        or [np.zeros(0, dtype=hops.dtype)]
    )
    # a tree from r has a path of ecc(r) hops from r; from a link, one of `far` hops
    use_nodes = np.flatnonzero(node_ecc <= bound)
    use_links = np.flatnonzero(link_far <= bound)
    joins = np.concatenate([np.full(len(use_nodes), -1), use_links])
    settled = np.concatenate(
        [2 * node_ecc[use_nodes] <= bound, 2 * link_far[use_links] + 1 <= bound]
    )
    if not settled.any():  # no spanning tree meets the bound (the least diameter is settled)
        return None

    def depths_of(rows: NDArray[np.int64]) -> NDArray[np.integer]:
        is_node = rows < len(use_nodes)
        out = np.empty((len(rows), n), dtype=hops.dtype)
        out[is_node] = hops[nodes[use_nodes[rows[is_node]]]]
        out[~is_node] = _link_depths(hops, links, joins[rows[~is_node]])
        return out

    def trees_of(rows: NDArray[np.int64]) -> tuple[NDArray[np.bool_], NDArray[np.integer]]:
        depths = depths_of(rows)
        trees = cheapest_layered_trees(links, cost, depths)
        linked = np.flatnonzero(joins[rows] >= 0)
        trees[linked, joins[rows[linked]]] = True
        return trees, depths

    # Blocks of candidates keep the memory near 1e6 (candidate, link or node) entries: all
    # (n + m) trees at once took 3 GB at n = 250 with every pair linked. numpy's own sums,
    # not BLAS: the same choice among near-equal trees on every machine.
    prices = np.empty(len(joins))
    for rows in _blocks(len(joins), max(len(links), n)):
        prices[rows] = np.where(trees_of(rows)[0], cost, 0.0).sum(axis=1)
    # only a tree no dearer than the cheapest settled one can win: measure just those
    cheapest_settled = prices[settled].min()
    measure = np.flatnonzero(~settled & (prices <= cheapest_settled))
    fits = settled.copy()
    for part in _blocks(len(measure), max(len(links), n)):
        rows = measure[part]
        trees, depths = trees_of(rows)
        fits[rows] = _layered_tree_diameters(n, links, trees, depths, joins[rows]) <= bound
    chosen = np.flatnonzero(fits)
    i = int(chosen[np.argmin(prices[chosen])])  # the first of the cheapest, in candidate order
    trees, depths = trees_of(np.array([i]))
    diameter = int(_layered_tree_diameters(n, links, trees, depths, joins[i : i + 1])[0])
    join = int(joins[i])
    root = f"link {tuple(links[join].tolist())}" if join >= 0 else f"node {nodes[use_nodes[i]]}"
    return trees[0], diameter, root


def _blocks(count: int, width: int, entries: int = 1_000_000) -> list[NDArray[np.int64]]:
    """``range(count)`` in consecutive blocks of about ``entries / width`` indices."""
    step = max(1, entries // max(width, 1))
    return [np.arange(lo, min(lo + step, count)) for lo in range(0, count, step)]


def _link_depths(
    hops: NDArray[np.int32], links: NDArray[np.int64], rows: NDArray[np.int64]
) -> NDArray[np.int32]:
    """Each node's hop distance to the nearer end of each of the links ``rows``."""
    return np.minimum(hops[links[rows, 0]], hops[links[rows, 1]])


def _layered_tree_diameters(
    n: int,
    links: NDArray[np.int64],
    trees: NDArray[np.bool_],
    depths: NDArray[np.integer],
    joins: NDArray[np.int64],
) -> NDArray[np.int64]:
    """Diameter of each tree from :func:`cheapest_layered_trees` (plus its link ``joins``).

    Bottom-up over the layers, all trees at once: a node's height is one more than its
    highest child's, and a longest path turns at the node where its two highest child
    branches meet, or crosses the link joining two roots. Array code over (tree, node)
    pairs: a graph search per candidate took most of the fallback's time.
    """
    rows = len(trees)
    r, k = np.nonzero(trees)
    keep = k != joins[r]
    r, k = r[keep], k[keep]
    a, b = links[k, 0], links[k, 1]
    da, db = depths[r, a], depths[r, b]
    deeper = da > db
    child, parent = np.where(deeper, a, b), np.where(deeper, b, a)
    layer = np.maximum(da, db)
    top = np.zeros((rows, n), dtype=np.int64)  # height of each node in each tree
    second = np.zeros((rows, n), dtype=np.int64)  # height through its second-highest child
    by_layer = np.argsort(-layer, kind="stable")  # deepest layer first
    ends = np.searchsorted(-layer[by_layer], np.arange(-int(layer.max(initial=0)), 0), "right")
    for start, end in itertools.pairwise([0, *ends.tolist()]):
        at = by_layer[start:end]
        reach = top[r[at], child[at]] + 1
        key = r[at] * n + parent[at]
        order = np.lexsort((-reach, key))
        key, reach = key[order], reach[order]
        first = np.ones(len(key), dtype=np.bool_)
        first[1:] = key[1:] != key[:-1]
        runner = np.zeros(len(key), dtype=np.bool_)
        runner[1:] = ~first[1:] & first[:-1]
        top.flat[key[first]] = reach[first]
        second.flat[key[runner]] = reach[runner]
    diameters = (top + second).max(axis=1, initial=0)
    joined = np.flatnonzero(joins >= 0)
    u, v = links[joins[joined], 0], links[joins[joined], 1]
    diameters[joined] = np.maximum(diameters[joined], top[joined, u] + 1 + top[joined, v])
    return diameters
