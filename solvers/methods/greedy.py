"""Algorithm 1 of the paper: greedy deletions, confident additions, re-election.

Part A walks the deletion candidates (base links whose estimated cost reaches
``cost_threshold``) in a fixed order and deletes one when the cumulative graph
``E - E_d - e`` stays connected with diameter ``<= diameter_bound`` and, under the paper's
budget rule, its estimated cost stays within ``budget - budget_margin``. Connectivity and
diameter are tested together by the decremental eccentricity structure: a bridge shows up
as an unreachable pair, so neither lambda_2 nor a separate bridge search is needed.

Part B adds every candidate link whose confidence score is at least ``1 - p``; candidates
are never base links, so a link deleted in this decision is never re-added. Part C (the
re-election of the central node) is common to all methods and done by ``decide``.
"""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import NDArray

from ..decision import Status
from ..decremental import DecrementalEccentricity
from ..parameters import budget_slack
from .base import DecisionContext, MethodResult, OptionSpec, base_graph_too_wide

__all__ = ["GREEDY_OPTIONS", "confident_additions", "deletion_order", "greedy"]

GREEDY_OPTIONS = {
    "candidate_order": OptionSpec(
        "cost",
        str,
        "Order of Part A's deletion candidates: 'cost' (descending estimated cost, ties in "
        "node-index order) or 'paper' (the listing's node-index order: by i, then j). "
        "Neither depends on the order the links are given in.",
        choices=("cost", "paper"),
    ),
    "budget_rule": OptionSpec(
        "final",
        str,
        "'final': delete while the diameter bound holds and report whether the final graph "
        "meets the budget; 'paper': accept a deletion only if the remaining estimated cost "
        "is within budget - budget_margin (the listing's literal test).",
        choices=("final", "paper"),
    ),
}


def deletion_order(
    cost: NDArray[np.float64], threshold: float, order: str, links: NDArray[np.int64]
) -> NDArray[np.int64]:
    """Indices of the deletion candidates (cost >= threshold) in the order Part A visits them.

    ``links`` are the (i < j) index rows. The listing loops over i, then j; that order
    breaks the cost order's ties too, so E_d does not depend on how the links were listed.

    >>> deletion_order(np.array([1.0, 2.0, 1.0]), 0.0, "cost", np.array([[1, 2], [0, 2], [0, 1]]))
    array([1, 2, 0])
    """
    eligible = np.flatnonzero(cost >= threshold)
    i, j = links[eligible, 0], links[eligible, 1]
    keys = (j, i) if order == "paper" else (j, i, -cost[eligible])  # last key sorts first
    return eligible[np.lexsort(keys)]


def confident_additions(ctx: DecisionContext) -> NDArray[np.int64]:
    """Part B: the candidate links whose confidence score is at least ``1 - p``.

    Parameters
    ----------
    ctx : DecisionContext
        The scored problem (see :func:`solvers.decide.scored_context`).

    Returns
    -------
    ndarray of int
        Indices into ``ctx.problem.candidate_links``, ascending.

    Examples
    --------
    >>> from solvers import Problem, Region
    >>> from solvers.decide import resolve_options, scored_context
    >>> spots = [(0.0, 0.0), (0.5, 0.0), (0.95, 0.0), (0.9, 0.25)]
    >>> pb = Problem(nodes=[0, 1, 2, 3], links=[(0, 1), (1, 2), (0, 2), (1, 3)],
    ...              candidate_links=[(2, 3), (0, 3)], central_node=1,
    ...              regions=[Region.ball(c, 0.05) for c in spots])
    >>> ctx = scored_context(pb, resolve_options("greedy", {}))
    >>> ctx.candidate_scores.confidence_score.round(3).tolist()  # p = 0.1: needs >= 0.9
    [1.0, 0.0]
    >>> ctx.problem.candidate_links[confident_additions(ctx)].tolist()
    [[2, 3]]
    """
    p = ctx.problem.parameters.p
    return np.flatnonzero(ctx.candidate_scores.confidence_score >= 1.0 - p - 1e-12)


def greedy(ctx: DecisionContext) -> MethodResult:
    """Algorithm 1, Parts A and B, on the scored problem.

    This is the ``"greedy"`` method of :func:`solvers.decide`, which scores the problem,
    calls it, then re-elects the central node (Part C) and checks the result.

    Parameters
    ----------
    ctx : DecisionContext
        The scored problem, with the options ``candidate_order`` and ``budget_rule``
        (:data:`GREEDY_OPTIONS`) resolved.

    Returns
    -------
    MethodResult
        The deletion mask over ``ctx.problem.links``, the confident additions, and the
        status: FEASIBLE; INFEASIBLE when the base graph already exceeds the diameter
        bound (nothing is deleted); NO_SOLUTION_FOUND when the kept graph misses the budget.

    Examples
    --------
    >>> from solvers import Problem, Region, decide
    >>> from solvers.decide import resolve_options, scored_context
    >>> spots = [(0.0, 0.0), (0.5, 0.0), (0.95, 0.0), (0.9, 0.25)]
    >>> pb = Problem(nodes=[0, 1, 2, 3], links=[(0, 1), (1, 2), (0, 2), (1, 3)],
    ...              candidate_links=[(2, 3), (0, 3)], central_node=1,
    ...              regions=[Region.ball(c, 0.05) for c in spots])
    >>> ctx = scored_context(pb, resolve_options("greedy", {}))
    >>> ctx.link_cost.round(3).tolist()
    [0.0, 0.0, 0.4, 0.0]
    >>> result = greedy(ctx)
    >>> result.deleted.tolist(), result.added.tolist(), result.status.value
    ([False, False, True, False], [0], 'FEASIBLE')

    The stretched link (0, 2) goes; deleting any other would disconnect the graph. The
    same decision through :func:`solvers.decide`, in node labels:

    >>> d = decide(pb, "greedy")
    >>> d.deleted_links, d.added_links, d.diameter_after_deletion
    (((0, 2),), ((2, 3),), 2)
    """
    pb = ctx.problem
    par = pb.parameters
    cost = ctx.link_cost
    t0 = time.perf_counter()
    ecc = DecrementalEccentricity(pb.n, pb.links)
    diameter_before = ecc.diameter()
    deleted = np.zeros(len(pb.links), dtype=bool)
    status, message = Status.FEASIBLE, ""
    limit = par.budget - par.budget_margin
    slack = budget_slack(cost)
    if diameter_before > par.diameter_bound:
        status = Status.INFEASIBLE
        message = base_graph_too_wide(diameter_before, par.diameter_bound)
    else:
        order = deletion_order(cost, par.cost_threshold, ctx.options["candidate_order"], pb.links)
        if ctx.options["budget_rule"] == "paper":
            # Each test depends on the running cost, so the candidates go one at a time.
            remaining = float(cost.sum())
            for e in order:
                if remaining - cost[e] > limit + slack:
                    continue
                if ecc.try_delete(int(pb.links[e, 0]), int(pb.links[e, 1]), par.diameter_bound):
                    deleted[e] = True
                    remaining -= float(cost[e])
        elif len(order):
            deleted[order] = ecc.try_delete_many(pb.links[order], par.diameter_bound)
        remaining = float(cost[~deleted].sum())
        if remaining > limit + slack:
            status = Status.NO_SOLUTION_FOUND
            message = (
                f"the estimated cost after deletion ({remaining:.6g}) exceeds budget - "
                f"budget_margin ({limit:.6g}); the deletions keep connectivity and the "
                "diameter bound"
            )
    added = confident_additions(ctx)
    elapsed = time.perf_counter() - t0
    objective = float(cost[~deleted].sum())
    return MethodResult(
        deleted=deleted,
        added=added,
        status=status,
        message=message,
        objective=objective,
        solve_seconds=elapsed,
        diameter_before=diameter_before,
        kept_eccentricities=ecc.ecc,
    )
