"""The exact method ``milp``: the decision as a mixed-integer program solved by HiGHS.

Five formulations share this entry point: ``"covering"`` (the binary covering model with an
arborescence for connectivity, :mod:`solvers.methods.covering`), ``"center"`` (tree mode
only: the compact centre-based model of the diameter-constrained spanning tree,
:mod:`solvers.methods.center`), ``"center_split"`` (tree mode only: that model once per
candidate centre, pruned by the LP bounds, :mod:`solvers.methods.center_split`), and the
hop-indexed models ``"layered"`` (aggregated linking rows) and ``"layered_plain"``
(:mod:`solvers.methods.layered`). The default ``"auto"`` takes ``"center_split"`` in tree
mode; otherwise ``"covering"`` with most of the time limit and, when that does not close the
gap, the optimal tree as a further incumbent (every tree meeting the bound is a feasible
decision, often a cheap one), then ``"covering"`` again for whatever time is left, with that
tree as its cut-off from the start.

Every one returns a decision certified by BFS (connected, diameter <= tau_D, within
budget - budget_margin); the optimisation decides only the deletions, and the additions
follow the confidence rule of Algorithm 1 (Part B), as they cannot break the diameter bound.
The candidate order and the cost threshold c_bar of Algorithm 1 do not apply: the exact
methods may delete any link.

Objectives: ``"cost"`` minimises the estimated cost of the kept graph; ``"keep_most"``
minimises the number of deleted links (keeps the most) under the budget; ``objective`` and
``bound`` of the decision are in those units. ``tree=True`` keeps exactly ``n - 1`` links:
the diameter-constrained minimum spanning tree, an exact Method C.

When the time limit stops the search, the best certified decision among the formulation's
incumbent and the heuristics (Algorithm 1 with the cost order and the final budget rule;
Method C in tree mode) is returned as FEASIBLE with the best lower bound proven so far
(every round solves a relaxation), or NO_SOLUTION_FOUND (nothing deleted) without one.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..decision import Limit, Status, relative_gap
from ..errors import UnknownOptionError
from ..graph import eccentricities, hop_distances
from .base import DecisionContext, MethodResult, OptionSpec, base_graph_too_wide
from .center import solve_center_tree
from .center_split import solve_center_split
from .covering import solve_covering
from .greedy import confident_additions, greedy
from .mip import (
    MIP_OPTIONS,
    FormulationResult,
    certify,
    fixed_links,
    optimal_spanning_tree,
)
from .mst import mst_diameter, spanning_tree_mask
from .solver_stack import load_solver_stack

__all__ = ["FORMULATIONS", "MILP_OPTIONS", "check_milp_options", "milp"]

FORMULATIONS = ("auto", "covering", "center", "center_split", "layered", "layered_plain")

MILP_OPTIONS = {
    "formulation": OptionSpec(
        "auto",
        str,
        "'auto' (center_split in tree mode, else covering, the optimal tree, covering "
        "again), 'covering' (covering cuts and an arborescence, row generation), 'center' "
        "(tree mode only: centre-based compact model), 'center_split' (tree mode only: the "
        "same model once per candidate centre, in the order of their LP bounds), 'layered' "
        "(hop-indexed, aggregated linking rows) or 'layered_plain' (hop-indexed, plain rows).",
        FORMULATIONS,
    ),
    "objective": OptionSpec(
        "cost",
        str,
        "'cost': minimise the estimated cost kept; 'keep_most': delete the fewest links "
        "within the budget.",
        ("cost", "keep_most"),
    ),
    "tree": OptionSpec(
        False, bool, "Keep exactly n - 1 links: the diameter-constrained minimum spanning tree."
    ),
    **MIP_OPTIONS,
}

# In "auto" general mode: the covering search's share of the time limit, the least time
# worth giving the tree model afterwards, and the least time worth resuming the covering
# search with the optimal tree as its incumbent (whatever the limit leaves).
_COVERING_SHARE = 0.6
_MIN_TREE_SECONDS = 0.05
_MIN_RESUME_SECONDS = 0.5

# The fallback runs before the searches, inside the time limit: Method C's swaps (0.09 s
# at N = 400, 1.1 s at N = 1000, measured) would take much of it, so it keeps its MST and
# BFS-tree steps only.
_FALLBACK_SWAPS = 0


def check_milp_options(options: Mapping[str, Any]) -> None:
    """The combinations ``milp`` refuses: a tree-only formulation outside tree mode.

    Raises
    ------
    UnknownOptionError
        Naming ``formulation``.

    Examples
    --------
    >>> check_milp_options({"formulation": "center", "tree": True})
    >>> check_milp_options({"formulation": "center", "tree": False})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    solvers.errors.UnknownOptionError: method 'milp', option 'formulation': 'center' solves ...
    """
    formulation = options.get("formulation", "auto")
    if formulation in ("center", "center_split") and not options.get("tree", False):
        raise UnknownOptionError(
            "milp", "formulation", f"'{formulation}' solves tree mode only (tree=True)"
        )


def milp(ctx: DecisionContext) -> MethodResult:
    """The exact decision (see the module docstring) on the scored problem.

    Examples
    --------
    >>> from solvers import decide
    >>> from solvers.examples import random_problem
    >>> problem, _ = random_problem(12, seed=1)
    >>> d = decide(problem, "milp")
    >>> d.status.value, d.gap is not None and d.gap <= 1e-6
    ('OPTIMAL', True)
    """
    load_solver_stack()
    t0 = time.perf_counter()
    pb, opts = ctx.problem, ctx.options
    n, links, cost = pb.n, pb.links, ctx.link_cost
    par = pb.parameters
    tau = int(par.diameter_bound)
    budget_limit = par.budget - par.budget_margin
    objective, tree, formulation = opts["objective"], bool(opts["tree"]), opts["formulation"]
    time_limit = float(opts["time_limit"])
    auto = formulation == "auto"
    if auto:
        formulation = "center_split" if tree else "covering"
    check_milp_options(opts)  # resolve_options has done so; a direct call may not have
    added = confident_additions(ctx)
    base_ecc = eccentricities(hop_distances(n, links)) if n else np.zeros(0, np.int32)
    diameter_before = int(base_ecc.max()) if n else 0
    nothing = np.zeros(len(links), dtype=bool)
    if diameter_before > tau:
        return MethodResult(
            deleted=nothing,
            added=added,
            status=Status.INFEASIBLE,
            message=base_graph_too_wide(diameter_before, tau),
            diameter_before=diameter_before,
            kept_eccentricities=base_ecc,
            extra={"formulation": formulation, "rounds": 0, "cuts": 0},
        )
    # auto only: a named formulation still runs, since comparison studies measure it
    mst = optimal_spanning_tree(n, links, cost, tau, budget_limit) if auto else None
    if mst is not None and objective == "cost":
        mst_cost = math.fsum(cost[mst])
        return MethodResult(
            deleted=~mst,
            added=added,
            status=Status.OPTIMAL,
            message="a minimum spanning tree meets the diameter bound and the budget",
            objective=mst_cost,
            bound=mst_cost,
            diameter_before=diameter_before,
            extra={"formulation": formulation, "rounds": 0, "cuts": 0, "presolve": "mst"},
        )
    # the heuristics' fallback first: it is the answer when the limit stops every search,
    # and computed last it ran past the limit (0.2 s for a team of 1000 robots)
    fallbacks = _fallbacks(ctx)
    fixed = fixed_links(n, links, cost, keep_zero_cost=not tree)
    remaining = max(time_limit - (time.perf_counter() - t0), 1e-3)
    share = _COVERING_SHARE if auto and not tree else 1.0
    res = _solve(ctx, formulation, fixed, budget_limit, share * remaining)
    keep, status, limit, message = res.keep, res.status, res.limit, res.message
    others: dict[str, NDArray[np.bool_]] = {}  # earlier decisions by who found them
    if auto and not tree and status not in (Status.OPTIMAL, Status.INFEASIBLE):
        left = time_limit - (time.perf_counter() - t0)
        if left > _MIN_TREE_SECONDS:
            scale = par.max_link_cost
            t = solve_center_split(n, links, cost / scale, tau, budget_limit / scale, "cost", left)
            res.compile_seconds += t.compile_seconds
            res.solve_seconds += t.solve_seconds
            if t.keep is not None:
                others["the optimal tree's"] = t.keep
            left = time_limit - (time.perf_counter() - t0)
            if left > _MIN_RESUME_SECONDS:
                # the time left goes back to the covering search, with the cheaper of the
                # optimal tree and its own incumbent as cut-off (none if neither exists: it
                # used to return early then, with the rest of the limit unused)
                own = keep if status is Status.FEASIBLE else None
                if own is not None:  # kept for the final choice whatever the resume returns
                    others["the formulation's"] = own
                found = [k for k in (t.keep, own) if k is not None]
                cutoff = min(found, key=lambda k: _value(k, cost, objective)) if found else None
                res = _resume(ctx, res, fixed, budget_limit, left, cutoff)
                keep, status, limit, message = res.keep, res.status, res.limit, res.message
    if status not in (Status.OPTIMAL, Status.INFEASIBLE):
        keep, status, message = _best_incumbent(ctx, res, budget_limit, others, fallbacks)
    if status is Status.INFEASIBLE and not message:
        message = "the budget is below the cheapest graph meeting the diameter bound"
    value = _value(keep, cost, objective) if keep is not None else None
    bound = None if status is Status.INFEASIBLE else res.bound
    if status is Status.OPTIMAL and value is not None:
        bound = value if bound is None else min(bound, value)
    if status is not Status.INFEASIBLE and objective == "cost":
        # no connected graph costs less than a minimum spanning tree (costs are >= 0), as
        # the relaxation reports too: the bound when the solver proved none, and a floor
        # under one a solver's tolerance put below it
        mst_cost = math.fsum(cost[spanning_tree_mask(n, links, cost)])
        bound = mst_cost if bound is None else max(bound, mst_cost)
    gap = relative_gap(value, bound)
    if status is Status.FEASIBLE and gap is not None and gap <= float(opts["mip_rel_gap"]):
        status, limit, message = Status.OPTIMAL, Limit.NONE, ""  # e.g. the MST itself
    if status in (Status.FEASIBLE, Status.NO_SOLUTION_FOUND) and limit is Limit.NONE:
        # no proof, and the formulation named no limit (HiGHS's answer failed the exact
        # check with no time left to retry, say): the clock when it is spent, else OTHER
        spent = time.perf_counter() - t0 >= time_limit
        limit = Limit.TIME if spent else Limit.OTHER
    extra = dict(res.extra)
    cuts = int(extra.get("diameter_cuts", 0)) + int(extra.get("directed_cuts", 0))
    extra.update(formulation=formulation, rounds=res.rounds, cuts=cuts)
    return MethodResult(
        deleted=nothing if keep is None else ~keep,
        added=added,
        status=status,
        limit=Limit.NONE if status is Status.OPTIMAL else limit,
        message=message,
        objective=value,
        bound=bound,
        build_seconds=res.compile_seconds,
        solve_seconds=res.solve_seconds,
        diameter_before=diameter_before,
        extra=extra,
    )


def _solve(
    ctx: DecisionContext,
    formulation: str,
    fixed: NDArray[np.bool_],
    budget_limit: float,
    time_limit: float,
    incumbent: NDArray[np.bool_] | None = None,
) -> FormulationResult:
    """Run one formulation on costs in units of the largest link cost; answer in true units.

    Every estimated cost lies in ``[0, max_link_cost]`` (``c_max R (1 - rho_m)``), and the
    solvers' tolerances are absolute (HiGHS: feasibility 1e-7, ``mip_abs_gap`` 1e-6): on raw
    costs a ``c_max`` of 1e-9 would make every graph "optimal" and one of 1e20 break the
    numerics (and so would the same factors in the length unit of R).
    """
    pb, opts = ctx.problem, ctx.options
    scale = float(pb.parameters.max_link_cost)
    cost, budget = ctx.link_cost / scale, budget_limit / scale
    args = (pb.n, pb.links, cost, int(pb.parameters.diameter_bound), fixed, budget)
    objective, tree, gap = opts["objective"], bool(opts["tree"]), float(opts["mip_rel_gap"])
    if formulation == "covering":
        res = solve_covering(*args, objective, tree, time_limit, gap, incumbent)
    elif formulation in ("center", "center_split"):
        n, links, tau = args[0], args[1], args[3]
        solve_tree = solve_center_tree if formulation == "center" else solve_center_split
        res = solve_tree(n, links, cost, tau, budget, objective, time_limit, gap)
    else:
        from .layered_solve import solve_layered  # written separately; imported when asked for

        res = solve_layered(
            *args,
            objective=objective,
            tree=tree,
            aggregated=formulation == "layered",
            time_limit=time_limit,
            mip_rel_gap=gap,
        )
    if res.status is Status.INFEASIBLE and math.isfinite(budget):
        # the formulations solve in units of the largest link cost: the value in the problem's
        res = replace(res, message=f"{res.message} (budget - budget_margin = {budget_limit:.6g})")
    if objective != "cost":
        return res
    return replace(
        res,
        objective=None if res.objective is None else res.objective * scale,
        bound=None if res.bound is None else res.bound * scale,
    )


def _resume(
    ctx: DecisionContext,
    first: FormulationResult,
    fixed: NDArray[np.bool_],
    budget_limit: float,
    time_limit: float,
    incumbent: NDArray[np.bool_] | None,
) -> FormulationResult:
    """The covering search again, for the time left, with ``incumbent`` as its cut-off.

    The first search's bound stays valid, so the better of the two bounds is kept; times,
    rounds and row counts add up.
    """
    opts = ctx.options
    again = _solve(ctx, "covering", fixed, budget_limit, time_limit, incumbent)
    if again.status is Status.INFEASIBLE:  # cannot happen with a certified incumbent
        return first
    bounds = [b for b in (first.bound, again.bound) if b is not None]
    bound = max(bounds) if bounds else None
    status, limit = again.status, again.limit
    if status is Status.FEASIBLE and again.objective is not None and bound is not None:
        # relative only: the objective is in true cost units, whatever their scale
        tolerance = max(float(opts["mip_rel_gap"]), 1e-12) * abs(again.objective)
        if again.objective - bound <= tolerance:  # the first search's bound closes it
            status, limit = Status.OPTIMAL, Limit.NONE
    extra = {k: first.extra.get(k, 0) + again.extra.get(k, 0) for k in again.extra}
    return replace(
        again,
        status=status,
        limit=limit,
        bound=bound,
        compile_seconds=first.compile_seconds + again.compile_seconds,
        solve_seconds=first.solve_seconds + again.solve_seconds,
        rounds=first.rounds + again.rounds,
        extra=extra,
    )


def _value(keep: NDArray[np.bool_], cost: NDArray[np.float64], objective: str) -> float:
    return float(cost[keep].sum()) if objective == "cost" else float((~keep).sum())


def _fallbacks(ctx: DecisionContext) -> list[NDArray[np.bool_]]:
    """The heuristics' decisions (greedy, or Method C in tree mode; keeping every link)."""
    opts = ctx.options
    if opts["tree"]:
        heuristic = mst_diameter(replace(ctx, options={**opts, "max_swaps": _FALLBACK_SWAPS}))
        return [~heuristic.deleted]
    rule = {**opts, "candidate_order": "cost", "budget_rule": "final"}
    # keeping everything is the answer of "keep_most" whenever it fits the budget
    return [~greedy(replace(ctx, options=rule)).deleted, np.ones(len(ctx.problem.links), bool)]


def _best_incumbent(
    ctx: DecisionContext,
    res: FormulationResult,
    budget_limit: float,
    others: dict[str, NDArray[np.bool_]],
    fallbacks: list[NDArray[np.bool_]],
) -> tuple[NDArray[np.bool_] | None, Status, str]:
    """The best certified decision among the formulation's, ``others`` and ``fallbacks``."""
    pb, opts = ctx.problem, ctx.options
    n, links, cost = pb.n, pb.links, ctx.link_cost
    tau, tree, objective = int(pb.parameters.diameter_bound), bool(opts["tree"]), opts["objective"]
    candidates = ([] if res.keep is None else [res.keep]) + list(others.values()) + fallbacks
    best, best_value = None, math.inf
    for keep in candidates:
        if tree and int(keep.sum()) != n - 1:
            continue
        if not certify(n, links, keep, cost, budget_limit).ok(tau):
            continue
        value = _value(keep, cost, objective)
        if value < best_value:
            best, best_value = keep, value
    if res.limit is Limit.NONE:
        what = res.message or "the formulation ended without a proof"
    else:
        what = f"stopped by the {res.limit.value.lower()} limit"
        what += f" ({res.message})" if res.message else ""
    if best is None:
        return None, Status.NO_SOLUTION_FOUND, f"{what}; no certified decision, nothing deleted"
    if res.keep is not None and best is res.keep:
        source = "the formulation's"
    elif found := [name for name, o in others.items() if best is o]:
        source = found[0]
    else:
        source = "a heuristic's"
    if tree and objective == "keep_most":
        # every spanning tree deletes the same m - (n - 1) links: any certified one is optimal
        return best, Status.OPTIMAL, f"{what}; {source} tree is optimal (every tree keeps n - 1)"
    return best, Status.FEASIBLE, f"{what}; best certified decision is {source}"
