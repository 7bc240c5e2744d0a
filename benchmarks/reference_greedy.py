"""A straightforward Algorithm 1: networkx graphs and Monte Carlo scores.

This is the yardstick the fast implementation is measured against (and, fed the same
scores, checked against in the tests): every deletion candidate is tested by copying the
graph, asking networkx whether it is connected and for its diameter, and the scores are
plain Monte Carlo estimates with rejection sampling, the way the paper evaluates them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from solvers.geometry import Region
from solvers.problem import Link, Problem

__all__ = ["ReferenceDecision", "montecarlo_scores", "reference_greedy"]


@dataclass(frozen=True)
class ReferenceDecision:
    deleted_links: list[Link]
    added_links: list[Link]
    central_node: object
    fallback_central_node: object


def _sample(region: Region, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
    """Uniform points in the region by rejection from its smallest ball."""
    k = int(np.argmin(region.radii))
    c, r = region.centres[k], float(region.radii[k])
    if r == 0.0:
        return np.repeat(c[None, :], n, axis=0)
    out: list[NDArray[np.float64]] = []
    got = 0
    while got < n:
        x = rng.normal(size=(2 * n, region.dim))
        x /= np.linalg.norm(x, axis=1, keepdims=True)
        x *= r * rng.random((2 * n, 1)) ** (1.0 / region.dim)
        x += c
        x = x[region.contains(x)]
        out.append(x)
        got += len(x)
    return np.concatenate(out)[:n]


def montecarlo_scores(
    problem: Problem, pairs: Sequence[Link], samples: int = 1000, seed: int = 0
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(estimated cost, confidence score) of every pair by plain Monte Carlo."""
    par = problem.parameters
    R = par.communication_radius
    rng = np.random.default_rng(seed)
    region = dict(zip(problem.nodes, problem.regions, strict=True))
    cost = np.empty(len(pairs))
    confidence = np.empty(len(pairs))
    for k, (u, v) in enumerate(pairs):
        d = np.linalg.norm(
            _sample(region[u], samples, rng) - _sample(region[v], samples, rng), axis=1
        )
        within = np.count_nonzero(d <= R)
        risk = np.count_nonzero((d > par.rho_m * R) & (d <= R)) / within if within else 1.0
        cost[k] = par.c_max * R * (1.0 - par.rho_m) * risk
        confidence[k] = np.count_nonzero(d < par.rho_m * R) / samples
    return cost, confidence


def _central(graph: nx.Graph, current: object) -> object:
    ecc = nx.eccentricity(graph)
    best = min(ecc.values())
    if ecc[current] == best:
        return current
    order = {v: i for i, v in enumerate(graph.nodes)}
    return min((v for v, e in ecc.items() if e == best), key=order.__getitem__)


def reference_greedy(
    problem: Problem,
    samples: int = 1000,
    seed: int = 0,
    candidate_order: str = "cost",
    budget_rule: str = "final",
    scores: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]] | None = None,
) -> ReferenceDecision:
    """Algorithm 1 with networkx and Monte Carlo scores.

    ``scores`` = (base link costs, candidate confidences, unused) replaces the Monte Carlo
    estimates, so that the decision logic can be compared with identical inputs.
    """
    par = problem.parameters
    links = list(problem.links)
    base = {frozenset(e) for e in links}
    candidates = [e for e in problem.candidate_links if frozenset(e) not in base]
    if scores is None:
        cost, _ = montecarlo_scores(problem, links, samples, seed)
        _, confidence = montecarlo_scores(problem, candidates, samples, seed + 1)
    else:
        cost, confidence = scores[0], scores[1]
    graph = nx.Graph()
    graph.add_nodes_from(problem.nodes)
    graph.add_edges_from(links)
    # the listing's loop over node indices i, then j; it breaks the cost order's ties too
    index = problem.index_of
    pair = [tuple(sorted((index[u], index[v]))) for u, v in links]
    order = sorted(range(len(links)), key=lambda k: pair[k])
    if candidate_order == "cost":
        order.sort(key=lambda k: -cost[k])  # stable: ties stay in index order
    deleted: list[Link] = []
    remaining = float(np.sum(cost))
    limit = par.budget - par.budget_margin
    feasible_start = nx.diameter(graph) <= par.diameter_bound
    for k in order if feasible_start else []:
        if cost[k] < par.cost_threshold:
            continue
        if budget_rule == "paper" and remaining - cost[k] > limit:
            continue
        trial = graph.copy()
        trial.remove_edge(*links[k])
        if nx.is_connected(trial) and nx.diameter(trial) <= par.diameter_bound:
            graph = trial
            deleted.append(links[k])
            remaining -= float(cost[k])
    fallback = _central(graph, problem.central_node)
    added = [e for e, c in zip(candidates, confidence, strict=True) if c >= 1.0 - par.p - 1e-12]
    graph.add_edges_from(added)
    return ReferenceDecision(deleted, added, _central(graph, problem.central_node), fallback)
