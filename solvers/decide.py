"""One entry point, :func:`decide`, over a registry of methods.

``decide`` validates the problem and the options, scores every base and candidate link once,
hands the scored problem to the method, then builds the :class:`~solvers.decision.Decision`
the same way for every method: costs and diameters before and after, the re-elected central
node (Part C of Algorithm 1) and its fallback, and a final check of the claimed status, so
that no method can return a decision that was not verified.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from .decision import Decision, Status, Timings, graph_cost, relative_gap
from .errors import InvalidProblemError, UnknownMethodError, UnknownOptionError
from .graph import UNREACHABLE, central_node, eccentricities, hop_distances
from .methods.base import (
    DecisionContext,
    MethodFn,
    MethodResult,
    MethodSpec,
    OptionSpec,
    base_graph_too_wide,
)
from .methods.greedy import GREEDY_OPTIONS, greedy
from .methods.milp import MILP_OPTIONS, milp
from .methods.mst import MST_DIAMETER_OPTIONS, mst, mst_diameter, spanning_tree_mask
from .methods.relaxation import RELAXATION_OPTIONS, relaxation
from .problem import Problem, budget_slack
from .scores import READINGS, SCORE_METHODS, link_scores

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

COMMON_OPTIONS: dict[str, OptionSpec] = {
    "reading": OptionSpec(
        "uniform", str, "Reading of the score measure: 'uniform' or 'interval'.", READINGS
    ),
    "score_method": OptionSpec(
        "exact",
        str,
        "'exact' closed forms (balls) / smoothed QMC estimates (intersections of balls), or "
        "the paper's 'montecarlo'; reading='uniform' only (the interval reading needs no "
        "samples: closed forms for balls, certified d_min and best-found d_max for "
        "intersections).",
        SCORE_METHODS,
    ),
    "score_samples": OptionSpec(
        512,
        int,
        "Samples per region (exact, intersections) or per link (montecarlo).",
        minimum=1,
        maximum=2**20,  # memory grows as samples x links: 2**20 is ~25 MB a link
    ),
    "seed": OptionSpec(
        0, int, "Seed of every random choice; same input and seed, same answer.", minimum=0
    ),
    "central_node_rule": OptionSpec(
        "reelect",
        str,
        "'reelect' the central node after the decision (Method A) or keep it 'fixed' (Method D).",
        ("reelect", "fixed"),
    ),
    "validate": OptionSpec(True, bool, "Validate the problem before solving."),
}

#: The registry: method name -> specification. Later methods register beside these.
METHODS: dict[str, MethodSpec] = {}


def register_method(
    name: str, fn: MethodFn, summary: str, options: Mapping[str, OptionSpec] | None = None
) -> None:
    """Add a method to the registry under ``name`` (replacing one of the same name).

    Parameters
    ----------
    name : str
        The name :func:`decide` takes as ``method``.
    fn : callable
        ``fn(ctx: DecisionContext) -> MethodResult``: receives the scored, indexed problem
        and the resolved options, and returns which base links it deletes and which
        candidates it adds. ``decide`` checks the claimed status (a FEASIBLE or OPTIMAL
        claim that misses the diameter bound or the budget is downgraded).
    summary : str
        One line describing the method (``GET /v1/methods`` lists it).
    options : mapping of str to OptionSpec, optional
        The method's own options, beside :data:`COMMON_OPTIONS`.

    Examples
    --------
    >>> from solvers.geometry import Region
    >>> from solvers.methods.base import MethodResult
    >>> def keep_all(ctx):
    ...     return MethodResult(deleted=np.zeros(len(ctx.problem.links), dtype=bool),
    ...                         added=np.zeros(0, dtype=np.int64))
    >>> register_method("keep_all", keep_all, "Delete nothing, add nothing.")
    >>> pb = Problem(nodes=[0, 1, 2], links=[(0, 1), (1, 2), (0, 2)], candidate_links=[],
    ...              central_node=1,
    ...              regions=[Region.ball([x, 0.0], 0.05) for x in (0.0, 0.5, 0.95)])
    >>> d = decide(pb, "keep_all")
    >>> d.method, d.status.value, d.deleted_links, d.cost_after_deletion == d.cost_before
    ('keep_all', 'FEASIBLE', (), True)
    >>> del METHODS["keep_all"]
    """
    METHODS[name] = MethodSpec(name, fn, summary, dict(options or {}))


register_method(
    "greedy",
    greedy,
    "Algorithm 1: greedy deletions under connectivity, diameter and budget "
    "tests, then confident additions.",
    GREEDY_OPTIONS,
)
register_method("mst", mst, "Method B: minimum spanning tree of the estimated costs.")
register_method(
    "mst_diameter",
    mst_diameter,
    "Method C: MST repaired to meet the diameter bound.",
    MST_DIAMETER_OPTIONS,
)
register_method(
    "milp",
    milp,
    "Exact MILP (HiGHS via CVXPY): least cost (or fewest deletions) meeting the diameter bound.",
    MILP_OPTIONS,
)
register_method(
    "relaxation",
    relaxation,
    "LP relaxation of the layered model (Clarabel): a lower bound, rounded and repaired.",
    RELAXATION_OPTIONS,
)


def method_options(method: str) -> dict[str, OptionSpec]:
    """Every option ``method`` accepts (common ones first) with its specification.

    Parameters
    ----------
    method : str
        A registered method (see :data:`METHODS`).

    Returns
    -------
    dict of str to OptionSpec
        :data:`COMMON_OPTIONS`, then the method's own options.

    Raises
    ------
    UnknownMethodError
        When ``method`` is not registered.

    Examples
    --------
    >>> sorted(set(method_options("greedy")) - set(COMMON_OPTIONS))
    ['budget_rule', 'candidate_order']
    >>> spec = method_options("greedy")["candidate_order"]
    >>> spec.default, spec.choices
    ('cost', ('cost', 'paper'))
    >>> "time_limit" in method_options("milp"), "time_limit" in method_options("greedy")
    (True, False)
    """
    if not isinstance(method, str) or method not in METHODS:
        raise UnknownMethodError(method, sorted(METHODS))
    return {**COMMON_OPTIONS, **METHODS[method].options}


def resolve_options(method: str, given: Mapping[str, Any]) -> dict[str, Any]:
    """Check ``given`` against ``method``'s options and fill in the defaults.

    Parameters
    ----------
    method : str
        A registered method.
    given : mapping
        Option values set by the caller (numpy scalars are taken as Python's).

    Returns
    -------
    dict
        Every option of :func:`method_options` (``method``), given or default.

    Raises
    ------
    UnknownMethodError
        When ``method`` is not registered.
    UnknownOptionError
        For an option ``method`` does not take, a bad value, or scoring options that do
        not fit together; the error names the option.

    Examples
    --------
    >>> opts = resolve_options("greedy", {"seed": 3})
    >>> opts["seed"], opts["candidate_order"], opts["reading"]
    (3, 'cost', 'uniform')
    >>> resolve_options("greedy", {"time_limit": 5.0})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    solvers.errors.UnknownOptionError: method 'greedy', option 'time_limit': not an option; ...
    """
    return check_options(method, method_options(method), given)


def check_options(
    who: str, specs: Mapping[str, OptionSpec], given: Mapping[str, Any]
) -> dict[str, Any]:
    """``given`` checked against ``specs`` (errors name ``who`` and the option), defaults filled.

    >>> check_options("evaluate", {"seed": COMMON_OPTIONS["seed"]}, {"seed": np.int64(3)})
    {'seed': 3}
    """
    options: dict[str, Any] = {}
    for name, value in given.items():
        if isinstance(value, np.generic):  # numpy scalars (np.bool_, np.float64) as Python's
            value = value.item()
        if name not in specs:
            raise UnknownOptionError(who, name, f"not an option; accepted: {sorted(specs)}")
        error = specs[name].check(value)
        if error:
            raise UnknownOptionError(who, name, error)
        options[name] = value
    for name, spec in specs.items():
        options.setdefault(name, spec.default)
    check_scoring(who, options)
    return options


def check_scoring(who: str, options: Mapping[str, Any]) -> None:
    """The scoring options must fit together (raises :class:`UnknownOptionError`).

    Parameters
    ----------
    who : str
        The method (or entry point) named in the error.
    options : mapping
        Resolved options; ``reading`` and ``score_method`` are read.

    Raises
    ------
    UnknownOptionError
        For the interval reading with any ``score_method`` but ``"exact"``.

    Examples
    --------
    >>> check_scoring("greedy", {"reading": "interval", "score_method": "exact"})
    >>> try:
    ...     check_scoring("greedy", {"reading": "interval", "score_method": "montecarlo"})
    ... except UnknownOptionError as exc:
    ...     print(exc.option, "|", exc.message[:53])
    score_method | the interval reading is computed from d_min and d_max
    """
    if options.get("reading") == "interval" and options.get("score_method") != "exact":
        raise UnknownOptionError(
            who,
            "score_method",
            "the interval reading is computed from d_min and d_max, without samples;"
            " score_method 'montecarlo' (with score_samples and seed) applies to"
            " reading='uniform'",
        )


def decide(problem: Problem, method: str = "greedy", **options: Any) -> Decision:
    """Decide which links to delete (E_d) and add (E_f), and the next central node.

    Parameters
    ----------
    problem : Problem
        Graph, regions and parameters of this decision period.
    method : str
        A registered method: ``"greedy"`` (Algorithm 1), ``"mst"`` (Method B),
        ``"mst_diameter"`` (Method C), ``"milp"`` (exact), ``"relaxation"`` (LP bound,
        rounded and repaired), and any registered later (see :data:`METHODS`).
    **options
        The common options (:data:`COMMON_OPTIONS`) and the method's own
        (:func:`method_options`). An unknown option raises :class:`UnknownOptionError`.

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
    opts = resolve_options(method, options)
    t_start = time.perf_counter()
    if opts["validate"]:
        problem.validate()
    t_score = time.perf_counter()
    ctx = scored_context(problem, opts)
    scoring = time.perf_counter() - t_score
    result = METHODS[method].fn(ctx)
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
    kept_sum = float(cost[~result.deleted].sum())
    cost_kept = graph_cost(kept_sum, diameter_kept < UNREACHABLE)
    cost_added = float(ctx.candidate_scores.estimated_cost[result.added].sum())
    # an infinite cost never fits, not even with no budget (budget = inf)
    limit = par.budget - par.budget_margin
    budget_met = math.isfinite(cost_kept) and cost_kept <= limit + budget_slack(cost)
    status, message = result.status, result.message
    if status in (Status.OPTIMAL, Status.FEASIBLE):
        problem_found = _violation(diameter_kept, par.diameter_bound, budget_met)
        if problem_found:
            said = f" (the method said: {message})" if message else ""
            status, message = Status.NO_SOLUTION_FOUND, problem_found + said
    if status is Status.NO_SOLUTION_FOUND and par.diameter_bound < diameter_before:
        # deleting links never shortens a path nor connects a graph (Method B, which ignores
        # the bound, ends here; a disconnected base graph only with validate=False)
        said = f" (the method said: {message})" if message else ""
        status = Status.INFEASIBLE
        message = base_graph_too_wide(diameter_before, par.diameter_bound) + said
    if status is Status.NO_SOLUTION_FOUND and diameter_before < UNREACHABLE:
        cheapest = float(cost[spanning_tree_mask(n, links, cost)].sum())
        if cheapest > limit + budget_slack(cost):  # costs are >= 0: nothing costs less
            status = Status.INFEASIBLE
            message = (
                f"no connected graph fits the budget: a minimum spanning tree, the cheapest,"
                f" costs {cheapest:.6g} > budget - budget_margin ({limit:.6g})"
            )
    total = time.perf_counter() - t_start
    return Decision(
        deleted_links=tuple(problem.link_labels(links[result.deleted], problem.links)),
        added_links=tuple(problem.link_labels(added, problem.candidate_links)),
        central_node=problem.nodes[new_central],
        fallback_central_node=problem.nodes[fallback],
        cost_before=graph_cost(float(cost.sum()), diameter_before < UNREACHABLE),
        cost_after_deletion=cost_kept,
        cost_after=graph_cost(kept_sum + cost_added, diameter_after < UNREACHABLE),
        diameter_before=_hops(diameter_before),
        diameter_after_deletion=_hops(diameter_kept),
        diameter_after=_hops(diameter_after),
        budget_met=budget_met,
        method=method,
        status=status,
        limit=result.limit,
        message=message,
        objective=result.objective,
        bound=result.bound,
        gap=relative_gap(result.objective, result.bound),
        timings=Timings(
            scoring=scoring, build=result.build_seconds, solve=result.solve_seconds, total=total
        ),
        options={k: v for k, v in opts.items() if k != "validate"},
        details={str(k): _json_value(v) for k, v in result.extra.items()},
    )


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
