"""Method ``relaxation``: the LP relaxation of the layered model, rounded and repaired.

The LP (the aggregated layered model of :mod:`solvers.methods.layered` with ``x`` in
``[0, 1]``) is solved by Clarabel. Its bound is made rigorous independently of the
interior-point accuracy: for any multipliers ``lam >= 0`` (inequalities) and ``mu``
(equalities), ``-lam.b - mu.e + sum_j min(r_j lo_j, r_j hi_j)`` with reduced costs
``r = c + A^T lam + E^T mu`` is a lower bound on the LP over the box ``lo <= z <= hi``, and
the box ``[0, 1]`` on every layered variable loses nothing (see the layered module). So
Clarabel's duals, even from a stopped or loose solve, give a valid bound, which is also a
lower bound on every decision's cost because the model is a relaxation; an LP over a subset
of sources is a relaxation too. The reported bound is the larger of it and the cost of a
minimum spanning tree (any connected kept graph costs at least that).

Sources: all nodes when the all-sources LP has at most ``max_lp_size`` variables (or when
asked), else source generation: start from the ends of a diameter path and the centre (as
many as fit), and after each round add the nodes whose eccentricity in the rounded graph
exceeds tau_D, the most violated first, while the LP stays within ``max_lp_size``.

Rounding and repair (the rounds live in :mod:`~solvers.methods.relaxation_rounds`): for
each threshold ``t``, keep the links with ``x >= t`` and the fixed ones (bridges and
zero-cost links), add back deleted links until the graph is connected with diameter
``<= tau_D`` and delete greedily while that holds; the cheapest repaired graph is kept
(:func:`~solvers.methods.rounding.round_lp`). ``rounding="basic"`` is the plain rule:
thresholds 0.5, 0.25 and 0.75, deletions by descending cost. ``"many"`` (the default) adds
five thresholds and two deletion orders guided by ``x`` (``cost * (1 - x)``, and ``x``
alone): 24 candidates, never a costlier answer, up to 11.6% cheaper on the benchmark's
teams. The candidate order and cost threshold of Algorithm 1 do not apply (every link may be
deleted); additions follow the confidence rule.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..decision import Limit, Status
from ..graph import hop_distances
from ..parameters import budget_slack
from .base import DecisionContext, MethodResult, OptionSpec, base_graph_too_wide
from .greedy import confident_additions
from .mip import certify, fixed_links, optimal_spanning_tree
from .mst import spanning_tree_mask
from .relaxation_rounds import LPRun, lagrangian_bound, lp_rounds
from .rounding import repair_keep
from .solver_stack import load_solver_stack

__all__ = ["RELAXATION_OPTIONS", "lagrangian_bound", "relaxation"]

RELAXATION_OPTIONS = {
    "objective": OptionSpec(
        "cost",
        str,
        "Minimise the estimated cost of the kept graph (the only objective).",
        ("cost",),
    ),
    "aggregated": OptionSpec(
        True, bool, "Aggregated linking rows (strong); False gives the plain hop-indexed LP."
    ),
    "strict": OptionSpec(True, bool, "Exact-layer rows (stronger) instead of cumulative ones."),
    "lp_sources": OptionSpec(
        "auto",
        str,
        "'all' nodes as sources, 'generate' them from violations, or 'auto': all when the "
        "LP fits in max_lp_size variables.",
        ("auto", "all", "generate"),
    ),
    "max_lp_size": OptionSpec(
        16000,
        int,
        "Most layered LP variables (all sources under 'auto', and the cap of source "
        "generation, which always keeps one source).",
        minimum=1,
    ),
    "lp_tolerance": OptionSpec(
        None,
        (float, type(None)),
        "Clarabel's gap and feasibility tolerance; null: 1e-6 with all sources, 1e-3 under "
        "source generation (the bound stays valid either way, only weaker when loose).",
        minimum=1e-12,
    ),
    "rounding": OptionSpec(
        "many",
        str,
        "How the LP answer x is rounded: 'basic' keeps x >= 0.5, 0.25 or 0.75 and prunes by "
        "cost; 'many' (never costlier) adds thresholds 0.1, 0.4, 0.6, 0.9 and 0.01 and the "
        "pruning orders cost * (1 - x) and x. The cheapest repaired graph is kept.",
        ("many", "basic"),
    ),
    "lp_max_iter": OptionSpec(
        200,
        int,
        "Most Clarabel iterations of one LP round (200 is Clarabel's default). Unlike "
        "time_limit, a cap that stops at the same point on any machine; a round it stops "
        "keeps the valid Lagrangian bound of its last iterate, and the answer reports limit "
        "ITERATION unless that bound proves it (OPTIMAL or INFEASIBLE: limit NONE).",
        minimum=1,
        maximum=100_000,
    ),
    "kkt_solver": OptionSpec(
        "faer",
        str,
        "Clarabel's sparse factorisation of the KKT system, on one thread: 'faer' (about a "
        "quarter faster on the N = 200 LP) or 'qdldl' (Clarabel's default); same answers.",
        ("faer", "qdldl"),
    ),
    "time_limit": OptionSpec(
        10.0,
        float,
        "Wall-clock limit in seconds of the method (scoring and a process's one-time import "
        "of CVXPY excluded). Clarabel checks it "
        "between its iterations; an LP round whose set-up and first iterations would not fit "
        "in the time left (estimated from its compile time and size) is not started; "
        "rounding and repair look at the clock between steps.",
        minimum=0.001,
    ),
}


def relaxation(ctx: DecisionContext) -> MethodResult:
    """The LP bound and a rounded, repaired decision (see the module docstring).

    Its details report ``lp_bound`` (the Lagrangian bound of the LP), ``mst_bound``,
    ``sources``, ``source_mode`` ("all" or "generate"), ``rounds``, and
    ``rounding_threshold`` and ``deletion_order`` of the rounding that made the answer
    (None when it came from the spanning tree or the base graph).

    Examples
    --------
    >>> from solvers import decide
    >>> from solvers.examples import example_problem
    >>> d = decide(example_problem(), "relaxation")
    >>> d.feasible, d.bound <= d.objective + 1e-9, d.diameter_after_deletion <= 8
    (True, True, True)
    """
    pb, opts = ctx.problem, ctx.options
    n, links, cost = pb.n, pb.links, ctx.link_cost
    tau = int(pb.parameters.diameter_bound)
    limit = pb.parameters.budget - pb.parameters.budget_margin
    load_solver_stack()
    t0 = time.perf_counter()
    deadline = t0 + float(opts["time_limit"])
    added = confident_additions(ctx)
    base_dist = hop_distances(n, links)
    before = int(base_dist.max()) if n else 0
    nothing = np.zeros(len(links), dtype=bool)
    if before > tau:
        message = base_graph_too_wide(before, tau)
        return MethodResult(nothing, added, Status.INFEASIBLE, message=message, extra=dict(_NO_LP))
    if n < 2 or len(links) == 0:
        total = float(cost.sum())
        return MethodResult(
            nothing, added, Status.OPTIMAL, objective=total, bound=total, extra=dict(_NO_LP)
        )
    fixed = fixed_links(n, links, cost, keep_zero_cost=True)
    tree = spanning_tree_mask(n, links, cost)
    # every connected kept graph costs at least a spanning tree (costs are >= 0)
    mst_bound = math.fsum(cost[tree]) if cost.min() >= 0.0 else -np.inf
    optimal = optimal_spanning_tree(n, links, cost, tau, limit)
    if optimal is not None:  # no LP needed
        message = "a minimum spanning tree meets the diameter bound and the budget"
        return MethodResult(
            ~optimal,
            added,
            Status.OPTIMAL,
            message=message,
            objective=mst_bound,
            bound=mst_bound,
            diameter_before=before,
            extra={**_NO_LP, "mst_bound": mst_bound},
        )
    scale = float(pb.parameters.max_link_cost)
    # the spanning tree, repaired, competes with the rounded LP answers; repaired first so
    # that a limit which stops the LP leaves it in hand, offered last so that ties still
    # go to the LP answers
    tree_keep = repair_keep(n, links, cost, tree, fixed, tau, deadline=deadline)
    run = lp_rounds(n, links, cost, tau, fixed, limit, base_dist, opts, t0, mst_bound, scale)
    run.offer(tree_keep, cost)
    floor = max(run.bound, mst_bound)
    # no retry when the bound already shows that no graph fits the budget
    fits = not math.isfinite(limit) or floor <= limit + budget_slack(cost)
    if run.rounds and fits and not run.infeasible and _misses_budget(run, cost, limit):
        _retry_without_budget(run, n, links, cost, tau, fixed, base_dist, opts, t0, floor, scale)
    if run.keep is None:
        # the clock stopped every repair: the cheap path, greedy deletions from the base
        # graph (it meets the bound), pruned for at most a short grace past the deadline
        grace = max(deadline, time.perf_counter()) + _GRACE
        all_links = np.ones(len(links), dtype=bool)
        run.offer(repair_keep(n, links, cost, all_links, fixed, tau, deadline=grace), cost)
        run.limit = Limit.TIME
        run.note += "; time limit reached while repairing: greedy deletions from the base graph"
    bound = max(run.bound, mst_bound)
    # a valid lower bound above the budget proves that no graph fits (an infeasible LP
    # stopped early shows itself this way: its duals grow without end)
    # (beyond the rounding slack decide() allows, so that what it would call within the
    # budget is never declared infeasible here)
    over_budget = math.isfinite(limit) and bound > limit + budget_slack(cost)
    infeasible = run.infeasible or over_budget
    extra: dict[str, Any] = {
        # costs are >= 0, so 0 bounds too: a stopped iterate's Lagrangian bound can dip below
        "lp_bound": max(float(run.bound), 0.0) if np.isfinite(run.bound) else None,
        "mst_bound": mst_bound if np.isfinite(mst_bound) else None,
        "sources": run.sources,
        "source_mode": run.mode,
        "rounds": run.rounds,
        "rounding_threshold": None if run.rounded_by is None else run.rounded_by[0],
        "deletion_order": None if run.rounded_by is None else run.rounded_by[1],
    }
    if infeasible:
        status, keep, value = Status.INFEASIBLE, None, None
        why = "the LP relaxation is infeasible" if run.infeasible else f"a lower bound {bound:.6g}"
        message = (
            f"{why}: no kept graph meets the diameter bound within budget - budget_margin "
            f"({limit:.6g})"
        )
    else:
        assert run.keep is not None  # the repaired spanning tree always meets the bound
        status, keep, value = Status.FEASIBLE, run.keep, run.value
        message = (
            f"{run.mode} sources ({len(run.sources)}), {run.rounds} LP rounds; LP bound "
            f"{_number(extra['lp_bound'])}, spanning-tree bound {_number(extra['mst_bound'])}"
            f"{run.note}"
        )
        if not certify(n, links, keep, cost, limit).budget_met:
            status = Status.NO_SOLUTION_FOUND
            # digits enough to show the difference, which can lie in the eighth
            message += (
                f"; the rounded cost {value:.12g} exceeds budget - budget_margin ({limit:.12g})"
            )
        elif value - bound <= 1e-9 * abs(value):  # relative: costs may be of any scale
            status, bound = Status.OPTIMAL, min(bound, value)
    # a proof (optimality, or a bound above the budget) ends the search whatever limit
    # stopped the last LP: the limit is reported only for answers without one
    proven = status in (Status.OPTIMAL, Status.INFEASIBLE)
    return MethodResult(
        nothing if keep is None else ~keep,
        added,
        status,
        Limit.NONE if proven else run.limit,
        message,
        objective=value,
        bound=None if infeasible else bound,
        build_seconds=run.build_seconds,
        solve_seconds=time.perf_counter() - t0 - run.build_seconds,
        diameter_before=before,
        extra=extra,
    )


# the details of an answer reached without any LP round
_NO_LP: dict[str, Any] = {
    "lp_bound": None,
    "mst_bound": None,
    "sources": [],
    "source_mode": None,
    "rounds": 0,
    "rounding_threshold": None,
    "deletion_order": None,
}
# seconds past the deadline allowed for the greedy fallback's pruning
_GRACE = 0.2


def _misses_budget(run: LPRun, cost: NDArray[np.float64], limit: float) -> bool:
    """Whether the best decision so far exceeds ``limit`` beyond the rounding slack."""
    return math.isfinite(limit) and run.value > limit + budget_slack(cost)


def _retry_without_budget(
    run: LPRun,
    n: int,
    links: NDArray[np.int64],
    cost: NDArray[np.float64],
    tau: int,
    fixed: NDArray[np.bool_],
    base_dist: NDArray[np.int32],
    opts: Any,
    t0: float,
    floor: float,
    scale: float,
) -> None:
    """The LP rounds once more without the budget row, in the time left; ``run`` updated.

    The budget row changes the LP's answer and so its roundings, and not always for the
    better: a budget equal to the cost the method finds without one was missed on 4 of
    120 random teams (n = 12-60). Both LPs are relaxations: the larger of their bounds is
    kept (usually the budgeted one's, not always under the loose tolerance of source
    generation).
    """
    again = lp_rounds(n, links, cost, tau, fixed, math.inf, base_dist, opts, t0, floor, scale)
    run.rounds += again.rounds
    run.build_seconds += again.build_seconds
    run.solve_seconds += again.solve_seconds
    run.bound = max(run.bound, again.bound)
    if again.keep is not None and run.offer(again.keep, cost):
        run.rounded_by = again.rounded_by
    if again.limit is not Limit.NONE:
        run.limit = again.limit
    run.note += (
        "; the roundings of the budgeted LP missed the budget: LP solved again without the "
        "budget row" + ("" if again.rounds else " (no round fitted in the time left)")
    ) + again.note


def _number(value: float | None) -> str:
    return "none" if value is None else f"{value:.6g}"
