"""One entry point, :func:`decide`, over a registry of methods.

``decide`` validates the problem and the options (against the registry of
:mod:`solvers.registry`, whose names are re-exported here), scores every base and candidate
link once, hands the scored problem to the method, then builds the
:class:`~solvers.decision.Decision` the same way for every method: costs and diameters before
and after, the re-elected central node (Part C of Algorithm 1) and its fallback, and a final
check of the claimed status, so that no method can return a decision that was not verified.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from .decision import Decision, Limit, Status, Timings, graph_cost, relative_gap
from .errors import InvalidProblemError, UnknownMethodError
from .graph import UNREACHABLE, central_node, eccentricities, hop_distances
from .methods.base import (
    DecisionContext,
    MethodResult,
    base_graph_too_wide,
)
from .methods.mst import spanning_tree_mask
from .parameters import budget_slack
from .problem import Problem
from .registry import (
    COMMON_OPTIONS,
    METHODS,
    check_options,
    check_scoring,
    method_options,
    register_method,
    resolve_options,
)
from .scores import link_scores

__all__ = [
    "COMMON_OPTIONS",
    "METHODS",
    "check_options",
    "check_scoring",
    "decide",
    "method_options",
    "register_method",
    "resolve_options",
    "scored_context",
]


def decide(
    problem: Problem,
    method: str = "greedy",
    *,
    finish_by: float | None = None,
    waited: float = 0.0,
    **options: Any,
) -> Decision:
    """Decide which links to delete (E_d) and add (E_f), and the next central node.

    Parameters
    ----------
    problem : Problem
        Graph, regions and parameters of this decision period.
    method : str, default "greedy"
        A registered method: ``"greedy"`` (Algorithm 1), ``"mst"`` (Method B),
        ``"mst_diameter"`` (Method C), ``"milp"`` (exact), ``"relaxation"`` (LP bound,
        rounded and repaired), and any registered later (see :data:`METHODS`).
    **options
        The common options (:data:`COMMON_OPTIONS`) and the method's own
        (:func:`method_options`). An unknown option raises :class:`UnknownOptionError`.
    finish_by : float, optional
        A :func:`time.monotonic` instant by which the whole call should be done. A method
        with a ``time_limit`` (which counts from the method's start, scoring excluded) then
        gets at most the time left once the links are scored (at least 0.001 s); the
        decision records the ``time_limit`` asked for. The HTTP service passes its hard
        deadline here, so that slow scoring (say Monte Carlo with many samples) shortens
        the search instead of making the answer late.
    waited : float, default 0.0
        Seconds of the time before the call that the caller spent waiting (say for a
        solver slot); when ``finish_by`` cuts the limit, the decision's message says how
        much of the lost time was this wait.

    Returns
    -------
    Decision
        The same type for every method, with a documented :class:`Status`.

    Examples
    --------
    >>> from solvers.examples import example_problem
    >>> d = decide(example_problem(), "greedy")
    >>> d.status.value, d.diameter_after_deletion <= 8
    ('FEASIBLE', True)
    """
    if not isinstance(method, str) or method not in METHODS:
        raise UnknownMethodError(method, sorted(METHODS))
    if not isinstance(problem, Problem):
        raise InvalidProblemError(
            "problem", f"must be a solvers.Problem, got {type(problem).__name__}"
        )
    if finish_by is not None and not math.isfinite(finish_by):
        raise ValueError(f"finish_by must be a finite time.monotonic() instant, got {finish_by}")
    if not (math.isfinite(waited) and waited >= 0):
        raise ValueError(f"waited must be a non-negative number of seconds, got {waited}")
    opts = resolve_options(method, options)
    t_start = time.perf_counter()
    if opts["validate"]:
        problem.validate()
    t_score = time.perf_counter()
    ctx = scored_context(problem, opts)
    scoring = time.perf_counter() - t_score
    cut = None
    if finish_by is not None and "time_limit" in opts:
        asked = float(opts["time_limit"])
        remaining = finish_by - time.monotonic()
        left = max(min(asked, remaining), _LEAST_TIME)
        if left < 0.95 * asked:  # not the usual few milliseconds
            before = max(asked - remaining - scoring, 0.0)  # from finish_by's start to the call
            cut = (left, before)
        ctx = replace(ctx, options={**ctx.options, "time_limit": left})
    result = METHODS[method].fn(ctx)
    if cut is not None:  # the record shows the limit asked for: say what the method got
        queue = f" {waited:.3g} s of it waiting for a solver slot," if waited > 0.01 else ""
        note = (
            f"time_limit cut to {cut[0]:.3g} s, what finish_by left of it ({cut[1]:.3g} s"
            f" had passed before the call,{queue} scoring took {scoring:.3g} s)"
        )
        result.message = f"{result.message}; {note}" if result.message else note
    return _finish(problem, ctx, result, method, opts, scoring, t_start)


def scored_context(problem: Problem, options: Mapping[str, Any]) -> DecisionContext:
    """Score every base and candidate link of a validated problem once.

    ``options`` must hold the common scoring options (``reading``, ``score_method``,
    ``score_samples``, ``seed``), as :data:`COMMON_OPTIONS` defines them.

    Parameters
    ----------
    problem : Problem
        A validated problem.
    options : mapping
        Resolved options (see :func:`resolve_options`); kept in the context for the method.

    Returns
    -------
    DecisionContext
        The indexed problem (its ``diameter_bound`` lowered to ``n - 1`` when larger, which
        constrains nothing more) with the scores of its base links and of its candidate
        links, in the order of ``ctx.problem.links`` and ``ctx.problem.candidate_links``.

    Examples
    --------
    >>> from solvers.geometry import Region
    >>> pb = Problem(nodes=[0, 1, 2], links=[(0, 1), (1, 2), (0, 2)], candidate_links=[],
    ...              central_node=1,
    ...              regions=[Region.ball([x, 0.0], 0.05) for x in (0.0, 0.5, 0.95)])
    >>> ctx = scored_context(pb, resolve_options("greedy", {}))
    >>> ctx.problem.links.tolist(), ctx.link_cost.round(3).tolist()
    ([[0, 1], [1, 2], [0, 2]], [0.0, 0.0, 0.4])
    >>> ctx.problem.parameters.diameter_bound  # 8 by default, above n - 1
    2

    The link (0, 2) is certainly longer than ``rho_m R = 0.6`` and within ``R``: its cost
    is the largest, ``c_max R (1 - rho_m) = 0.4``.
    """
    idx = problem.indexed()
    par = idx.parameters
    # A connected graph on n nodes has diameter <= n - 1, so any larger bound says the same
    # and would only size models (layers, hop arrays) for nothing, or overflow them.
    loosest = max(idx.n - 1, 1)
    if par.diameter_bound > loosest:
        par = replace(par, diameter_bound=loosest)
        idx = replace(idx, parameters=par)
    pairs = np.concatenate([idx.links, idx.candidate_links])
    scores = link_scores(
        idx.regions,
        pairs,
        par.communication_radius,
        par.rho_m,
        par.alpha,
        par.c_max,
        reading=options["reading"],
        method=options["score_method"],
        samples=options["score_samples"],
        seed=options["seed"],
    )
    m = len(idx.links)
    return DecisionContext(
        idx, _take(scores, slice(0, m)), _take(scores, slice(m, None)), dict(options)
    )


# the smallest time_limit the methods take (their OptionSpec minimum)
_LEAST_TIME = 0.001


def _take(scores: Any, part: slice) -> Any:
    return type(scores)(**{k: v[part] for k, v in vars(scores).items()})


def _finish(
    problem: Problem,
    ctx: DecisionContext,
    result: MethodResult,
    method: str,
    opts: Mapping[str, Any],
    scoring: float,
    t_start: float,
) -> Decision:
    """Part C and the common bookkeeping; verifies the method's claimed status."""
    idx = ctx.problem
    par = idx.parameters
    n, links = idx.n, idx.links
    cost = ctx.link_cost
    kept = links[~result.deleted]
    added = ctx.problem.candidate_links[result.added]
    ecc_kept = result.kept_eccentricities
    if ecc_kept is None:
        ecc_kept = eccentricities(hop_distances(n, kept))
    if len(added):
        ecc_after = eccentricities(hop_distances(n, np.concatenate([kept, added])))
    else:
        ecc_after = ecc_kept
    diameter_before = result.diameter_before
    if diameter_before is None:
        diameter_before = int(eccentricities(hop_distances(n, links)).max()) if n else 0
    current = idx.central_node
    if opts["central_node_rule"] == "fixed":
        new_central = fallback = current
    else:
        fallback = central_node(ecc_kept, current)
        new_central = central_node(ecc_after, current)
    diameter_kept = int(ecc_kept.max())
    diameter_after = int(ecc_after.max())
    # exactly rounded sums (fsum): deleting links never raises a cost, even by one ulp
    kept_sum = math.fsum(cost[~result.deleted])
    cost_kept = graph_cost(kept_sum, diameter_kept < UNREACHABLE)
    added_cost = ctx.candidate_scores.estimated_cost[result.added]
    # an infinite cost never fits, not even with no budget (budget = inf)
    limit = par.budget - par.budget_margin
    budget_met = math.isfinite(cost_kept) and cost_kept <= limit + budget_slack(cost)
    status, message, limit_hit, bound = result.status, result.message, result.limit, result.bound
    if status in (Status.OPTIMAL, Status.FEASIBLE):
        problem_found = _violation(diameter_kept, par.diameter_bound, budget_met)
        if problem_found:
            said = f" (the method said: {message})" if message else ""
            status, message = Status.NO_SOLUTION_FOUND, problem_found + said
    if status is Status.NO_SOLUTION_FOUND and par.diameter_bound < diameter_before:
        # deleting links never shortens a path nor connects a graph (Method B, which ignores
        # the bound, ends here; a disconnected base graph only with validate=False); the
        # method's own words, not the check's above, which this explanation supersedes
        said = f" (the method said: {result.message})" if result.message else ""
        status = Status.INFEASIBLE
        message = base_graph_too_wide(diameter_before, par.diameter_bound) + said
    if status is Status.NO_SOLUTION_FOUND and diameter_before < UNREACHABLE:
        cheapest = math.fsum(cost[spanning_tree_mask(n, links, cost)])
        if cheapest > limit + budget_slack(cost):  # costs are >= 0: nothing costs less
            status = Status.INFEASIBLE
            message = (
                f"no connected graph fits the budget: a minimum spanning tree, the cheapest,"
                f" costs {cheapest:.6g} > budget - budget_margin ({limit:.6g})"
            )
    if status is Status.INFEASIBLE and result.status is not Status.INFEASIBLE:
        # proven here, whatever stopped the method: a proof reports no limit, and a lower
        # bound on the cost of decisions that do not exist says nothing
        limit_hit, bound = Limit.NONE, None
    objective = result.objective
    if status in (Status.OPTIMAL, Status.FEASIBLE) and objective is not None:
        # Methods sum costs their own way, the decision exactly (fsum): the same kept graph
        # came out an ulp apart, and a bound (a tree's exact cost) an ulp above the objective
        if opts.get("objective", "cost") == "cost" and math.isclose(objective, cost_kept):
            objective = cost_kept
        if bound is not None and objective < bound <= objective + 1e-12 * max(1.0, objective):
            bound = objective
    if status not in (Status.OPTIMAL, Status.FEASIBLE):
        # no solution, so no objective value: the cost of what came back (nothing deleted,
        # or a graph that breaks a constraint) is in cost_after_deletion, and a gap between
        # it and a bound said 0.00% beside NO_SOLUTION_FOUND
        objective = None
    total = time.perf_counter() - t_start
    return Decision(
        deleted_links=tuple(problem.link_labels(links[result.deleted], problem.links)),
        added_links=tuple(problem.link_labels(added, problem.candidate_links)),
        central_node=problem.nodes[new_central],
        fallback_central_node=problem.nodes[fallback],
        cost_before=graph_cost(math.fsum(cost), diameter_before < UNREACHABLE),
        cost_after_deletion=cost_kept,
        cost_after=graph_cost(
            math.fsum(np.concatenate([cost[~result.deleted], added_cost])),
            diameter_after < UNREACHABLE,
        ),
        diameter_before=_hops(diameter_before),
        diameter_after_deletion=_hops(diameter_kept),
        diameter_after=_hops(diameter_after),
        budget_met=budget_met,
        method=method,
        status=status,
        limit=limit_hit,
        message=message,
        objective=objective,
        bound=bound,
        gap=relative_gap(objective, bound),
        timings=Timings(
            scoring=scoring, build=result.build_seconds, solve=result.solve_seconds, total=total
        ),
        options={k: v for k, v in opts.items() if k != "validate"},
        details=_details(result.extra, problem.nodes),
    )


def _details(extra: Mapping[str, Any], nodes: Sequence[Any]) -> dict[str, Any]:
    """A method's ``extra`` as JSON data, node indices (``sources``) as the problem's labels."""
    details = {str(k): _json_value(v) for k, v in extra.items()}
    if isinstance(details.get("sources"), list):
        details["sources"] = [nodes[int(i)] for i in details["sources"]]
    return details


def _json_value(value: Any) -> Any:
    """``value`` as plain JSON data: numpy scalars and arrays as Python's, inf and nan as None.

    >>> _json_value({"a": np.int64(2), "b": [np.float64("inf"), 0.5], "c": np.arange(2)})
    {'a': 2, 'b': [None, 0.5], 'c': [0, 1]}
    """
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, Mapping):
        return {str(k): _json_value(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_value(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _hops(diameter: int) -> int | None:
    """A hop diameter, None for a disconnected graph (not the internal sentinel)."""
    return None if diameter >= UNREACHABLE else diameter


def _violation(diameter: int, bound: int, budget_met: bool) -> str:
    """Every reason a decision claimed feasible is not ('' when it is)."""
    reasons = []
    if diameter >= UNREACHABLE:
        reasons.append("the graph after deletion is disconnected")
    elif diameter > bound:
        reasons.append(f"the graph after deletion has diameter {diameter} > diameter_bound {bound}")
    if not budget_met:
        reasons.append("the estimated cost after deletion exceeds budget - budget_margin")
    return "; ".join(reasons)
