"""Method C's vectorised swap pricing against the per-candidate reference and networkx.

``_reference_best_swap`` and ``_reference_mst_diameter`` restate the implementation that
priced every swap by building the swapped tree and sweeping it twice; the vectorised
:func:`solvers.methods.mst._best_swap` must pick the same swap (same diameter, cost rise,
removed and added link, so the same tie-breaking) and Method C the same decision.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy.sparse import coo_array
from scipy.sparse.csgraph import breadth_first_order

from solvers.decide import COMMON_OPTIONS, scored_context
from solvers.decision import Limit, Status
from solvers.examples import random_problem
from solvers.graph import eccentricities, hop_distances
from solvers.methods.base import DecisionContext, MethodResult, base_graph_too_wide
from solvers.methods.mst import (
    _best_swap,
    _layered_fallback,
    _tree_diameter_path,
    mst_diameter,
    spanning_tree_mask,
)

Int = NDArray[np.int64]


# --- the reference: one swapped tree built and swept per candidate --------------------------


def _ref_tree_diameter(n: int, tree_links: Int) -> int:
    graph = coo_array(
        (np.ones(len(tree_links)), (tree_links[:, 0], tree_links[:, 1])), shape=(n, n)
    ).tocsr()
    order = breadth_first_order(graph, 0, directed=False, return_predecessors=False)
    far = int(order[-1])
    hops = np.full(n, -1)
    order, pred = breadth_first_order(graph, far, directed=False)
    hops[far] = 0
    for v in order[1:]:
        hops[v] = hops[pred[v]] + 1
    return int(hops.max())


def _ref_component(n: int, links: Int, start: int) -> NDArray[np.bool_]:
    graph = coo_array((np.ones(len(links)), (links[:, 0], links[:, 1])), shape=(n, n)).tocsr()
    order = breadth_first_order(graph, start, directed=False, return_predecessors=False)
    mask = np.zeros(n, dtype=bool)
    mask[order] = True
    return mask


def _reference_best_swap(
    n: int, links: Int, cost: NDArray[np.float64], keep: NDArray[np.bool_], path: list[int]
) -> tuple[int, float, int, int] | None:
    index = {(int(min(i, j)), int(max(i, j))): k for k, (i, j) in enumerate(links)}
    outside = np.flatnonzero(~keep)
    keep = keep.copy()
    best: tuple[int, float, int, int] | None = None
    for a, b in itertools.pairwise(path):
        f = index[(min(a, b), max(a, b))]
        keep[f] = False
        side = _ref_component(n, links[keep], a)
        crossing = outside[side[links[outside, 0]] != side[links[outside, 1]]]
        for g in crossing:
            keep[g] = True
            key = (_ref_tree_diameter(n, links[keep]), float(cost[g] - cost[f]), int(f), int(g))
            keep[g] = False
            if best is None or key < best:
                best = key
        keep[f] = True
    return best


def _reference_mst_diameter(ctx: DecisionContext) -> MethodResult:
    """The former Method C driver (no timings), over the reference swap pricing."""
    pb = ctx.problem
    n, links, cost = pb.n, pb.links, ctx.link_cost
    bound = pb.parameters.diameter_bound
    base_diameter = int(eccentricities(hop_distances(n, links)).max()) if n else 0
    if base_diameter > bound:
        return MethodResult(
            deleted=np.zeros(len(links), dtype=bool),
            added=np.zeros(0, dtype=np.int64),
            status=Status.INFEASIBLE,
            message=base_graph_too_wide(base_diameter, bound),
            objective=float(cost.sum()),
            diameter_before=base_diameter,
            extra={"swaps": 0},
        )
    keep = spanning_tree_mask(n, links, cost)
    swaps, cap, stalled = 0, int(ctx.options["max_swaps"]), False
    diam, path = _tree_diameter_path(n, links[keep]) if n > 1 else (0, [0])
    while diam > bound and swaps < cap:
        best = _reference_best_swap(n, links, cost, keep, path)
        if best is None or best[0] >= diam:
            stalled = True
            break
        keep[best[2]], keep[best[3]] = False, True
        swaps += 1
        diam, path = _tree_diameter_path(n, links[keep])
    limit = Limit.NONE
    if diam > bound:
        why = f"swaps stalled after {swaps}" if stalled else f"max_swaps ({cap}) reached"
        limit = Limit.NONE if stalled else Limit.ITERATION
        fallback = _reference_fallback(n, links, cost, bound, pb.central_node)
        if fallback is not None:
            keep, root = fallback
            message = f"{why}; fell back to the cheapest BFS tree within the bound ({root})"
        else:
            message = (
                f"no spanning tree found with diameter <= {bound} ({why} at diameter {diam}; "
                f"no BFS tree from a node or a link meets it); nothing deleted, the base "
                f"graph meets the bound"
            )
            keep = np.ones(len(links), dtype=bool)
    else:
        message = f"{swaps} diameter-path swaps"
    return MethodResult(
        deleted=~keep,
        added=np.zeros(0, dtype=np.int64),
        limit=limit,
        message=message,
        objective=float(cost[keep].sum()),
        diameter_before=base_diameter,
        extra={"swaps": swaps},
    )


def _reference_fallback(
    n: int, links: Int, cost: NDArray[np.float64], bound: int, central: int
) -> tuple[NDArray[np.bool_], str] | None:
    """Every node's and every link's cheapest shortest-path tree, built link by link in
    networkx; the cheapest within the bound (ties: the central node, the other nodes, the
    links, in order)."""
    graph = nx.Graph()
    graph.add_nodes_from(range(n))
    for k, (i, j) in enumerate(links.tolist()):
        graph.add_edge(i, j, row=k)
    roots: list[tuple[list[int], int, str]] = [([central], -1, f"node {central}")]
    roots += [([v], -1, f"node {v}") for v in range(n) if v != central]
    roots += [([int(i), int(j)], k, f"link {(int(i), int(j))}") for k, (i, j) in enumerate(links)]
    best: tuple[float, int, NDArray[np.bool_], str] | None = None
    for rank, (sources, join, name) in enumerate(roots):
        depth = nx.multi_source_dijkstra_path_length(graph, sources, weight=lambda *_: 1)
        keep = np.zeros(len(links), dtype=bool)
        if join >= 0:
            keep[join] = True
        for v in range(n):
            ups = [graph.edges[v, u]["row"] for u in graph[v] if depth[u] == depth[v] - 1]
            if ups:
                keep[min(ups, key=lambda k: (cost[k], k))] = True
        tree = nx.Graph([tuple(e) for e in links[keep].tolist()])
        tree.add_nodes_from(range(n))
        assert nx.is_tree(tree)
        price = float(cost[keep].sum())
        if nx.diameter(tree) <= bound and (best is None or (price, rank) < best[:2]):
            best = (price, rank, keep, name)
    return None if best is None else (best[2], best[3])


# --- instances --------------------------------------------------------------------------------


def _graph_case(seed: int, n: int, extra: int) -> Int:
    """A random connected graph: a random recursive tree plus ``extra`` other links."""
    rng = np.random.default_rng(seed)
    tree = {(int(rng.integers(0, v)), v) for v in range(1, n)}
    others = [(i, j) for i in range(n) for j in range(i + 1, n) if (i, j) not in tree]
    chosen = [others[k] for k in rng.permutation(len(others))[:extra]]
    return np.array(sorted(tree | set(chosen)), dtype=np.int64)


def _costs(rng: np.random.Generator, m: int, tied: bool) -> NDArray[np.float64]:
    # few distinct values make ties in both the diameter and the cost rise common
    return rng.integers(0, 3, m).astype(np.float64) if tied else rng.random(m)


def _nx_tree_diameter(n: int, tree_links: Int) -> int:
    g = nx.Graph([tuple(e) for e in tree_links.tolist()])
    g.add_nodes_from(range(n))
    assert nx.is_tree(g)
    return int(nx.diameter(g))


# --- tests --------------------------------------------------------------------------------------


@settings(max_examples=80, deadline=None)
@given(
    seed=st.integers(0, 100_000),
    n=st.integers(2, 14),
    extra=st.integers(0, 25),
    tied=st.booleans(),
)
def test_best_swap_matches_reference_and_networkx(
    seed: int, n: int, extra: int, tied: bool
) -> None:
    links = _graph_case(seed, n, extra)
    cost = _costs(np.random.default_rng(seed + 1), len(links), tied)
    keep = spanning_tree_mask(n, links, cost)
    for _ in range(4):  # follow a few swaps, whether or not they shorten the tree
        _, path = _tree_diameter_path(n, links[keep])
        got = _best_swap(n, links, cost, keep.copy(), path)
        assert got == _reference_best_swap(n, links, cost, keep, path)
        # brute force with networkx over every path link and every reconnecting link
        brute = []
        for a, b in itertools.pairwise(path):
            f = int(np.flatnonzero((links.min(1) == min(a, b)) & (links.max(1) == max(a, b)))[0])
            for g in np.flatnonzero(~keep):
                trial = keep.copy()
                trial[f], trial[g] = False, True
                tree = nx.Graph([tuple(e) for e in links[trial].tolist()])
                tree.add_nodes_from(range(n))
                if nx.is_tree(tree):
                    brute.append((int(nx.diameter(tree)), float(cost[g] - cost[f]), f, int(g)))
        assert got == (min(brute) if brute else None)
        if got is None:
            break
        keep[got[2]], keep[got[3]] = False, True
        assert _nx_tree_diameter(n, links[keep]) == got[0]


def _same(a: MethodResult, b: MethodResult) -> None:
    assert np.array_equal(a.deleted, b.deleted)
    assert np.array_equal(a.added, b.added)
    assert (a.status, a.limit, a.message) == (b.status, b.limit, b.message)
    assert (a.objective, a.diameter_before, a.extra) == (b.objective, b.diameter_before, b.extra)


_SIZES = [8, 10, 13, 16, 20, 24, 30, 36, 44, 52, 60]


@pytest.mark.parametrize("n", _SIZES)
def test_method_c_decisions_match_reference(n: int) -> None:
    options = {**{k: s.default for k, s in COMMON_OPTIONS.items()}, "max_swaps": 1000}
    for seed in range(3):
        problem, _ = random_problem(n, seed=seed, diameter_slack=0)
        ctx = scored_context(problem, options)
        base = ctx.problem.parameters.diameter_bound
        for bound, cap in itertools.product((base - 1, base, base + 1, base + 3), (1000, 2)):
            par = replace(ctx.problem.parameters, diameter_bound=max(bound, 1))
            trial = replace(
                ctx,
                problem=replace(ctx.problem, parameters=par),
                options={**options, "max_swaps": cap},
            )
            got = mst_diameter(trial)
            _same(got, _reference_mst_diameter(trial))
            kept = ctx.problem.links[~got.deleted]
            if got.status is Status.FEASIBLE and got.message.endswith("diameter-path swaps"):
                assert _nx_tree_diameter(n, kept) <= par.diameter_bound


def test_swaps_run_on_a_large_instance() -> None:
    # the instance the vectorisation was for: several swaps before the fallback
    problem, _ = random_problem(200)
    options = {**{k: s.default for k, s in COMMON_OPTIONS.items()}, "max_swaps": 1000}
    ctx = scored_context(problem, options)
    got = mst_diameter(ctx)
    assert got.extra["swaps"] > 0
    _same(got, _reference_mst_diameter(ctx))


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 100_000),
    n=st.integers(2, 8),
    extra=st.integers(0, 6),
    slack=st.integers(-1, 2),
)
def test_fallback_finds_a_tree_whenever_one_meets_the_bound(
    seed: int, n: int, extra: int, slack: int
) -> None:
    # The least diameter of a spanning tree of an unweighted graph is that of a BFS tree
    # from a node or a link: so the fallback gives up (keeps the base graph) only when no
    # spanning tree at all meets the bound, checked here over every spanning tree.
    links = _graph_case(seed, n, extra)
    cost = _costs(np.random.default_rng(seed + 1), len(links), tied=seed % 2 == 0)
    hops = hop_distances(n, links)
    bound = max(1, int(hops.max()) + slack)
    got = _layered_fallback(n, links, cost, hops, bound, seed % n)
    widths = []
    for rows in itertools.combinations(range(len(links)), n - 1):
        tree = nx.Graph([tuple(e) for e in links[list(rows)].tolist()])
        tree.add_nodes_from(range(n))
        if nx.is_tree(tree):
            widths.append(nx.diameter(tree))
    assert (got is not None) == (min(widths) <= bound)
    if got is not None:
        keep, diam, _ = got
        assert keep.sum() == n - 1 and _nx_tree_diameter(n, links[keep]) == diam <= bound


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 100_000),
    n=st.integers(2, 14),
    extra=st.integers(0, 25),
    scale=st.sampled_from([1e-300, 1e-20, 1e-12, 1.0, 1e12, 1e300]),
)
def test_minimum_spanning_tree_at_any_cost_scale(
    seed: int, n: int, extra: int, scale: float
) -> None:
    # Method B's tree (and decide's INFEASIBLE proof, built on it) must be minimal whatever
    # the cost unit: shifting the costs by 1 rounded away differences below 1e-16.
    links = _graph_case(seed, n, extra)
    cost = _costs(np.random.default_rng(seed + 1), len(links), tied=seed % 2 == 0) * scale
    keep = spanning_tree_mask(n, links, cost)
    graph = nx.Graph()
    for (i, j), c in zip(links.tolist(), cost.tolist(), strict=True):
        graph.add_edge(i, j, weight=c)
    tree = nx.minimum_spanning_tree(graph)
    best = sum(w for *_, w in tree.edges(data="weight"))
    assert keep.sum() == n - 1
    assert float(cost[keep].sum()) == pytest.approx(best, rel=1e-12, abs=0.0)


def test_tiny_costs_prove_nothing_false() -> None:
    # a reviewer's triangle: two free links and one stretched, budget 0; with c_max 1e-20
    # Method B kept the stretched link and decide called the budget INFEASIBLE
    from solvers import Problem, Region, decide
    from solvers.parameters import Parameters

    spots = [(0.0, 0.0), (0.5, 0.0), (0.95, 0.0)]
    for c_max in (1.0, 1e-20):
        par = Parameters(c_max=c_max, diameter_bound=2, budget=0.0, cost_threshold=0.8 * c_max)
        problem = Problem(
            nodes=[0, 1, 2], links=[(0, 2), (0, 1), (1, 2)], candidate_links=[],
            central_node=1, regions=[Region.ball(list(s), 0.01) for s in spots], parameters=par,
        )  # fmt: skip
        tree = decide(problem, "mst")
        assert tree.status is Status.FEASIBLE and tree.deleted_links == ((0, 2),), c_max
        assert tree.cost_after_deletion == 0.0
        assert decide(problem, "greedy").status is not Status.INFEASIBLE
        assert decide(problem, "milp").status is Status.OPTIMAL


@pytest.mark.parametrize("bound", [1, 2])
def test_fallback_memory_stays_bounded_on_a_dense_team(bound: int) -> None:
    # every pair linked: (n + m) candidate trees over m links held at once took 3 GB at
    # n = 250 (a reviewer's case); in blocks the fallback's own arrays stay near 1e6 entries
    import tracemalloc

    n = 160
    links = np.array(list(itertools.combinations(range(n), 2)), dtype=np.int64)
    cost = np.random.default_rng(0).random(len(links))
    hops = hop_distances(n, links)
    tracemalloc.start()
    try:
        got = _layered_fallback(n, links, cost, hops, bound, 0)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert (got is None) == (bound == 1)  # a complete graph's trees have diameter >= 2
    if got is not None:
        assert got[1] == 2 and got[0].sum() == n - 1  # a star
    assert peak < 100e6, peak  # the whole-array version needed about 1 GB here
