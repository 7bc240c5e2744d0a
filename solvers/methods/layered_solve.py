"""Exact decision by the layered model with source generation, and its helpers.

The full layered model (:mod:`solvers.methods.layered`) bounds the eccentricity of every
node; the loop here starts from a few sources (:func:`initial_sources`) and adds the nodes
whose eccentricity in the kept graph exceeds tau_D. A model over a subset of sources keeps a
subset of the full model's rows, so it is a relaxation: its optimum and dual bound are lower
bounds on every feasible decision, and its answer, once it passes the BFS check, is optimal
for the full model. :func:`~solvers.methods.rounding.repair_keep` turns a failing answer
into a certified incumbent.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..decision import Limit, Status
from ..graph import central_node, eccentricities, hop_distances
from ..parameters import budget_slack
from ..trees import bfs_tree_mask
from .base import base_graph_too_wide
from .layered import build_layered
from .mip import FormulationResult, certify, highs_tolerance, solve_highs
from .rounding import repair_keep

__all__ = ["fit_sources", "initial_sources", "solve_layered", "violated_nodes"]


def initial_sources(n: int, dist: NDArray[np.integer]) -> NDArray[np.int64]:
    """The ends of one diameter path of the base graph, then its central node.

    In that order (the most constrained first), without repeats.

    Examples
    --------
    >>> initial_sources(4, hop_distances(4, [[0, 1], [1, 2], [2, 3]])).tolist()
    [0, 3, 1]
    """
    ecc = eccentricities(dist)
    a = int(np.argmax(ecc))
    b = int(np.argmax(dist[a]))
    order = [a, b, central_node(ecc)]
    return np.array(list(dict.fromkeys(order)), dtype=np.int64)


@dataclass
class _Rounds:
    """State of the source-generation loop: timings, best bound and certified incumbent."""

    objective: str
    cost: NDArray[np.float64]
    extra: dict[str, Any]
    compile_seconds: float = 0.0
    solve_seconds: float = 0.0
    rounds: int = 0
    bound: float | None = None
    best: NDArray[np.bool_] | None = None
    best_value: float = math.inf

    def value(self, keep: NDArray[np.bool_]) -> float:
        """The minimised objective: kept cost, or the number of deleted links."""
        if self.objective == "keep_most":
            return float((~keep).sum())
        return float(self.cost[keep].sum())

    def offer(self, keep: NDArray[np.bool_]) -> None:
        """Record a certified decision if it beats the incumbent."""
        value = self.value(keep)
        if value < self.best_value:
            self.best, self.best_value = keep, value

    def tolerance(self, rel_gap: float, value: float) -> float:
        """How far HiGHS's answer of ``value`` may lie above the optimum when it says OPTIMAL."""
        if self.objective == "keep_most":
            return 0.0  # deletions are integers, bounded by the ceiling
        return highs_tolerance(rel_gap, value)

    def proven(self, rel_gap: float) -> bool:
        """Whether the incumbent meets the bound within the tolerance of HiGHS's answers."""
        if self.best is None or self.bound is None:
            return False
        slack = self.best_value - self.bound
        return slack <= self.tolerance(rel_gap, self.best_value) * (1 + 1e-9) + 1e-12

    def raise_bound(self, bound: float | None) -> None:
        if bound is not None:
            self.bound = bound if self.bound is None else max(self.bound, bound)

    def finish(
        self,
        status: Status,
        keep: NDArray[np.bool_] | None = None,
        limit: Limit = Limit.NONE,
        message: str = "",
    ) -> FormulationResult:
        value = None if keep is None else self.value(keep)
        bound = self.bound
        if status is Status.OPTIMAL and value is not None:
            bound = value if bound is None else min(bound, value)
        return FormulationResult(
            keep,
            status,
            limit,
            value,
            bound,
            self.compile_seconds,
            self.solve_seconds,
            self.rounds,
            message,
            self.extra,
        )

    def stop(self, limit: Limit, message: str = "") -> FormulationResult:
        """Early end: the incumbent (FEASIBLE) or NO_SOLUTION_FOUND, with the bound so far."""
        limit = Limit.OTHER if limit is Limit.NONE else limit
        if self.best is None:
            message = message or "time limit reached before any certified decision"
            return self.finish(Status.NO_SOLUTION_FOUND, None, limit, message)
        return self.finish(Status.FEASIBLE, self.best, limit, message)


def solve_layered(
    n: int,
    links: ArrayLike,
    cost: ArrayLike,
    diameter_bound: int,
    fixed: ArrayLike,
    budget_limit: float,
    objective: str = "cost",
    tree: bool = False,
    aggregated: bool = True,
    time_limit: float = 10.0,
    mip_rel_gap: float = 1e-6,
    strict: bool = True,
) -> FormulationResult:
    """Exact decision by the layered MILP with source generation, certified by BFS.

    Each round solves the model for the current sources with HiGHS (a relaxation of the
    full model, so its optimum and dual bound are valid lower bounds), checks the answer
    by BFS and adds every node whose eccentricity in the kept graph exceeds tau_D. The
    answer of the first round that passes the check is optimal for the full model. With
    objective "cost" (not in tree mode) each failing answer is also repaired into a
    certified incumbent (:func:`repair_keep`), which ends the loop early when it meets the
    round's bound within ``mip_rel_gap``. ``objective``/``bound`` are the kept cost for
    "cost" and the number of deleted links for "keep_most" (both minimised); ``extra``
    holds the final ``sources``, ``aggregated`` and ``strict``. ``time_limit`` covers all
    rounds; ``compile_seconds`` sums the sparse-matrix build and CVXPY's compile time.

    Examples
    --------
    >>> import numpy as np
    >>> links = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]])
    >>> cost = np.array([1.0, 1.0, 1.0, 1.0, 3.0])
    >>> r = solve_layered(4, links, cost, 2, np.zeros(5, bool), np.inf)
    >>> r.status.value, r.objective, r.keep.tolist()
    ('OPTIMAL', 4.0, [True, True, True, True, False])
    """
    t_start = time.perf_counter()
    lk = np.asarray(links, dtype=np.int64).reshape(-1, 2)
    cost_arr = np.asarray(cost, dtype=np.float64)
    fix = np.asarray(fixed, dtype=bool)
    m, tau = lk.shape[0], int(diameter_bound)
    base_dist = hop_distances(n, lk)
    base_diameter = int(base_dist.max()) if n else 0
    extra = {"aggregated": aggregated, "strict": strict, "sources": []}
    state = _Rounds(objective, cost_arr, extra)
    if base_diameter > tau:
        return state.finish(Status.INFEASIBLE, message=base_graph_too_wide(base_diameter, tau))
    if n < 2 or m == 0:
        return state.finish(Status.OPTIMAL, np.ones(m, dtype=bool))
    incumbent = _initial_incumbent(n, lk, cost_arr, fix, tau, budget_limit, objective, tree)
    if incumbent is not None:
        state.offer(incumbent)
    sources = initial_sources(n, base_dist)
    exact = []  # the budget row as the certificate checks it
    if math.isfinite(budget_limit):
        exact.append((cost_arr, budget_limit + budget_slack(cost_arr)))
    while True:
        state.extra["sources"] = sources.tolist()
        t_round = time.perf_counter()
        remaining = time_limit - (t_round - t_start)
        if remaining <= 0.0:
            return state.stop(Limit.TIME)
        model = build_layered(
            n,
            lk,
            cost_arr,
            tau,
            sources,
            fix,
            budget_limit,
            objective,
            tree,
            aggregated,
            strict=strict,
        )
        built = time.perf_counter() - t_round
        out = solve_highs(model.problem, model.x, remaining - built, mip_rel_gap, exact_rows=exact)
        state.rounds += 1
        state.compile_seconds += built + out.compile_seconds
        state.solve_seconds += out.solve_seconds
        if out.bound is not None:
            # keep_most minimises -kept, so m + bound bounds the (integral) deletions
            keep_most = objective == "keep_most"
            bound = out.bound
            if out.objective is not None and not keep_most:
                # valid only within HiGHS's tolerances of its own answer
                bound = min(bound, out.objective - state.tolerance(mip_rel_gap, out.objective))
            state.raise_bound(math.ceil(bound + m - 1e-6) if keep_most else bound)
        if out.status is Status.INFEASIBLE:
            return state.finish(
                Status.INFEASIBLE,
                # the budget's value is the caller's to state: this model may be scaled
                message="no kept graph meets the diameter bound within the budget",
            )
        if out.x is None:
            return state.stop(out.limit, out.message)
        keep = out.x | fix
        cert = certify(n, lk, keep, cost_arr, budget_limit)
        if cert.ok(tau) and (not tree or int(keep.sum()) == n - 1):
            state.offer(keep)  # the incumbent may be better, within HiGHS's tolerances
            if out.status is Status.OPTIMAL or state.proven(mip_rel_gap):
                return state.finish(Status.OPTIMAL, state.best)
            return state.stop(out.limit, out.message)
        deadline = t_start + time_limit
        if objective == "cost" and not tree and time.perf_counter() < deadline:
            repaired = repair_keep(n, lk, cost_arr, keep, fix, tau, deadline=deadline)
            if repaired is not None and certify(n, lk, repaired, cost_arr, budget_limit).ok(tau):
                state.offer(repaired)
        ecc = eccentricities(hop_distances(n, lk[keep]))
        new = np.setdiff1d(np.flatnonzero(ecc > tau), sources)
        if state.proven(mip_rel_gap):
            return state.finish(Status.OPTIMAL, state.best)
        if out.status is not Status.OPTIMAL or new.size == 0:
            failed = "budget - budget_margin" if not cert.budget_met else "its own sources"
            return state.stop(out.limit, out.message or f"an answer failed the check: {failed}")
        sources = np.union1d(sources, new)


def _initial_incumbent(
    n: int,
    links: NDArray[np.int64],
    cost: NDArray[np.float64],
    fixed: NDArray[np.bool_],
    tau: int,
    budget_limit: float,
    objective: str,
    tree: bool,
) -> NDArray[np.bool_] | None:
    """A certified decision to fall back on: greedy deletions, all links, or a BFS tree."""
    if tree:
        dist = hop_distances(n, links)
        keep = bfs_tree_mask(n, links, central_node(eccentricities(dist)))
    elif objective == "keep_most" and float(cost.sum()) <= budget_limit + budget_slack(cost):
        keep = np.ones(len(links), dtype=bool)
    else:
        found = repair_keep(n, links, cost, np.ones(len(links), dtype=bool), fixed, tau)
        if found is None:
            return None
        keep = found
    return keep if certify(n, links, keep, cost, budget_limit).ok(tau) else None


def violated_nodes(n: int, kept: NDArray[np.int64], tau: int) -> NDArray[np.int64]:
    """Nodes with eccentricity above ``tau`` in ``kept``, the most far-off pairs first.

    >>> violated_nodes(4, np.array([[0, 1], [1, 2], [2, 3]]), 2).tolist()
    [0, 3]
    """
    far = (hop_distances(n, kept) > tau).sum(axis=1)
    order = np.argsort(-far, kind="stable")
    return order[far[order] > 0]


def fit_sources(
    candidates: NDArray[np.int64],
    sources: NDArray[np.int64],
    sizes: NDArray[np.int64],
    cap: int,
) -> NDArray[np.int64]:
    """``sources`` plus the candidates, in order, that keep the LP within ``cap``.

    The first candidate is always taken when ``sources`` is empty, so no round is empty.

    >>> fit_sources(np.array([2, 0, 1]), np.zeros(0, np.int64), np.array([5, 4, 9]), 14).tolist()
    [0, 2]
    """
    chosen = set(sources.tolist())
    total = int(sizes[sources].sum()) if sources.size else 0
    for v in candidates.tolist():
        if v in chosen or (chosen and total + int(sizes[v]) > cap):
            continue
        chosen.add(v)
        total += int(sizes[v])
    return np.array(sorted(chosen), dtype=np.int64)
