"""Small problems and graphs, and a brute force over link subsets, shared by test files."""

from __future__ import annotations

import itertools
from dataclasses import replace
from typing import Any

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from solvers import Parameters, Problem, Region
from solvers.scores import link_scores

__all__ = [
    "Table",
    "brute_force",
    "feasibility_table",
    "nx_graph",
    "point_problem",
    "random_graph",
]


def point_problem(
    pos: list[tuple[float, float]], links: list[tuple[int, int]], **par: Any
) -> Problem:
    """Point regions in the plane z = 0: a link costs 0 up to rho_m R, and c_max R (1 - rho_m)
    beyond it (its distance is certain)."""
    return Problem(
        nodes=list(range(len(pos))),
        links=links,
        candidate_links=[],
        central_node=0,
        regions=[Region.ball([x, y, 0.0], 0.0) for x, y in pos],
        parameters=Parameters(**par),
    )


def random_graph(n: int, extra: int, rng: np.random.Generator) -> NDArray[np.int64]:
    """A connected graph: a random tree plus ``extra`` random further links."""
    edges = {(int(rng.integers(0, v)), v) for v in range(1, n)}
    pool = [e for e in itertools.combinations(range(n), 2) if e not in edges]
    for k in rng.choice(len(pool), size=min(extra, len(pool)), replace=False):
        edges.add(pool[int(k)])
    return np.array(sorted(edges), dtype=np.int64)


def nx_graph(n: int, links: NDArray[np.int64]) -> nx.Graph:
    g = nx.Graph()
    g.add_nodes_from(range(n))
    g.add_edges_from(map(tuple, links.tolist()))
    return g


Table = tuple[NDArray[np.bool_], NDArray[np.bool_], int]


def feasibility_table(n: int, links: NDArray[np.int64], tau: int) -> Table:
    """Every subset of links (rows), whether it is connected with diameter <= tau, and n."""
    m = len(links)
    masks = ((np.arange(2**m)[:, None] >> np.arange(m)) & 1).astype(bool)
    ok = np.zeros(len(masks), dtype=bool)
    for i, keep in enumerate(masks):
        if keep.sum() >= n - 1:
            g = nx_graph(n, links[keep])
            ok[i] = nx.is_connected(g) and nx.diameter(g) <= tau
    return masks, ok, n


def brute_force(
    table: Table,
    cost: NDArray[np.float64],
    budget: float,
    objective: str,
    tree: bool,
) -> float | None:
    """Best objective over all link subsets (kept cost, or deletions), None if infeasible."""
    masks, ok, n = table
    totals = masks.astype(float) @ cost
    good = ok & (totals <= budget + 1e-9)
    if tree:
        good &= masks.sum(axis=1) == n - 1
    if not good.any():
        return None
    if objective == "cost":
        return float(totals[good].min())
    return float((~masks[good]).sum(axis=1).min())


def greedy_scores(problem: Problem) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(base link costs, candidate confidences) in the problem's indexed order."""
    idx = problem.indexed()
    par = problem.parameters
    args = (par.communication_radius, par.rho_m, par.alpha, par.c_max)
    base = link_scores(idx.regions, idx.links, *args)
    cand = link_scores(idx.regions, idx.candidate_links, *args)
    return base.estimated_cost, cand.confidence_score


def reference_decision(problem: Problem, order: str, rule: str = "final") -> Any:
    """The reference greedy (networkx, benchmarks.reference_greedy) on the core's scores."""
    from benchmarks.reference_greedy import reference_greedy

    idx = problem.indexed()
    cost, confidence = greedy_scores(problem)
    indexed = replace(
        problem,
        links=problem.link_labels(idx.links),
        candidate_links=problem.link_labels(idx.candidate_links),
    )
    return reference_greedy(
        indexed,
        candidate_order=order,
        budget_rule=rule,
        scores=(cost, confidence, np.zeros(len(confidence))),
    )
