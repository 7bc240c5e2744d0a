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

Rounding and repair: for each threshold ``t`` of 0.5, 0.25 and 0.75, keep the links with
``x >= t`` and the fixed ones (bridges and zero-cost links), add back deleted links until the
graph is connected with diameter ``<= tau_D`` and delete greedily by descending cost while
that holds (:func:`~solvers.methods.layered_solve.repair_keep`); the cheapest repaired graph
is kept. The candidate order and cost threshold of Algorithm 1 do not apply (every link may
be deleted); additions follow the confidence rule.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..decision import Limit, Status
from ..graph import hop_distances
from .base import DecisionContext, MethodResult, OptionSpec, base_graph_too_wide
from .greedy import confident_additions
from .layered import LayeredModel, build_layered, source_sizes
from .layered_solve import fit_sources, initial_sources, repair_keep, violated_nodes
from .mip import certify, fixed_links, optimal_spanning_tree
from .mst import spanning_tree_mask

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
        "Wall-clock limit in seconds of the method (scoring excluded). Clarabel checks it "
        "between its iterations; an LP round whose set-up and first iterations would not fit "
        "in the time left (estimated from its compile time and size) is not started; "
        "rounding and repair look at the clock between steps.",
        minimum=0.001,
    ),
}


def lagrangian_bound(model: LayeredModel) -> float | None:
    """A valid lower bound on the LP of ``model`` from the duals of its last solve.

    With ``lam`` the duals (inequality ones clipped at 0) and the box ``x`` in
    ``[x_lo, 1]``, ``w`` in ``[0, 1]``: ``-lam.b - mu (n-1) + sum min(r lo, r hi)`` over
    the reduced costs ``r``. None when the solve left no duals.

    Examples
    --------
    >>> import numpy as np
    >>> links = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    >>> model = build_layered(4, links, np.ones(4), 3, [0, 2], np.zeros(4, bool), np.inf,
    ...                       integer=False)
    >>> _ = model.problem.solve(solver="CLARABEL")
    >>> bound = lagrangian_bound(model)
    >>> bool(bound <= model.problem.value + 1e-12), round(bound, 6)
    (True, 3.0)
    """
    rows = model.rows.dual_value
    eqs = None if model.equalities is None else model.equalities.dual_value
    tree = None if model.tree_row is None else model.tree_row.dual_value
    if rows is None or (model.equalities is not None and eqs is None):
        return None
    if model.tree_row is not None and tree is None:
        return None
    lam = np.maximum(np.atleast_1d(np.asarray(rows, dtype=np.float64)), 0.0)
    if eqs is not None:
        lam = np.concatenate([np.atleast_1d(np.asarray(eqs, dtype=np.float64)), lam])
    mu = 0.0 if tree is None else float(np.asarray(tree))
    r_x = model.c_x + model.a_x.T @ lam + mu
    r_w = model.a_w.T @ lam
    value = -float(lam @ model.b) - mu * (model.n - 1)
    value += float(np.minimum(r_x * model.x_lo, r_x).sum()) + float(np.minimum(r_w, 0.0).sum())
    return value


@dataclass
class _LPRun:
    """What the LP rounds found: the best bound, the best repaired decision, the effort."""

    mode: str
    bound: float = -np.inf
    keep: NDArray[np.bool_] | None = None
    value: float = np.inf
    rounds: int = 0
    build_seconds: float = 0.0
    solve_seconds: float = 0.0
    limit: Limit = Limit.NONE
    infeasible: bool = False
    note: str = ""  # why an LP round was not started, for the message
    sources: list[int] = field(default_factory=list)

    def offer(self, keep: NDArray[np.bool_] | None, cost: NDArray[np.float64]) -> None:
        if keep is not None and float(cost[keep].sum()) < self.value:
            self.keep, self.value = keep, float(cost[keep].sum())


def relaxation(ctx: DecisionContext) -> MethodResult:
    """The LP bound and a rounded, repaired decision (see the module docstring).

    Its details report ``lp_bound`` (the Lagrangian bound of the LP), ``mst_bound``,
    ``sources``, ``source_mode`` ("all" or "generate") and ``rounds``.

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
    t0 = time.perf_counter()
    deadline = t0 + float(opts["time_limit"])
    added = confident_additions(ctx)
    base_dist = hop_distances(n, links)
    before = int(base_dist.max()) if n else 0
    nothing = np.zeros(len(links), dtype=bool)
    if before > tau:
        message = base_graph_too_wide(before, tau)
        return MethodResult(nothing, added, Status.INFEASIBLE, message=message)
    if n < 2 or len(links) == 0:
        total = float(cost.sum())
        return MethodResult(nothing, added, Status.OPTIMAL, objective=total, bound=total)
    fixed = fixed_links(n, links, cost, keep_zero_cost=True)
    tree = spanning_tree_mask(n, links, cost)
    # every connected kept graph costs at least a spanning tree (costs are >= 0)
    mst_bound = float(cost[tree].sum()) if cost.min() >= 0.0 else -np.inf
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
            extra={"lp_bound": None, "mst_bound": mst_bound, "sources": [], "rounds": 0},
        )
    scale = float(pb.parameters.max_link_cost)
    # the spanning tree, repaired, competes with the rounded LP answers; repaired first so
    # that a limit which stops the LP leaves it in hand, offered last so that ties still
    # go to the LP answers
    tree_keep = repair_keep(n, links, cost, tree, fixed, tau, deadline=deadline)
    run = _lp_rounds(n, links, cost, tau, fixed, limit, base_dist, opts, t0, mst_bound, scale)
    run.offer(tree_keep, cost)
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
    over_budget = math.isfinite(limit) and bound > limit + 1e-9 * max(abs(limit), 1e-300)
    infeasible = run.infeasible or over_budget
    extra: dict[str, Any] = {
        "lp_bound": float(run.bound) if np.isfinite(run.bound) else None,
        "mst_bound": mst_bound if np.isfinite(mst_bound) else None,
        "sources": run.sources,
        "source_mode": run.mode,
        "rounds": run.rounds,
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
            f"{extra['lp_bound']}, spanning-tree bound {extra['mst_bound']}{run.note}"
        )
        if not certify(n, links, keep, cost, limit).budget_met:
            status = Status.NO_SOLUTION_FOUND
            message += f"; the rounded cost {value:.6g} exceeds budget - budget_margin"
        elif value - bound <= 1e-9 * abs(value):  # relative: costs may be of any scale
            status, bound = Status.OPTIMAL, min(bound, value)
    return MethodResult(
        nothing if keep is None else ~keep,
        added,
        status,
        run.limit,
        message,
        objective=value,
        bound=None if infeasible else bound,
        build_seconds=run.build_seconds,
        solve_seconds=time.perf_counter() - t0 - run.build_seconds,
        diameter_before=before,
        extra=extra,
    )


def _lp_rounds(
    n: int,
    links: NDArray[np.int64],
    cost: NDArray[np.float64],
    tau: int,
    fixed: NDArray[np.bool_],
    limit: float,
    base_dist: NDArray[np.int32],
    opts: Any,
    t0: float,
    floor: float,
    scale: float,
) -> _LPRun:
    """Solve the LP for growing source sets; round and repair each answer.

    The LP sees the costs divided by ``scale`` (the largest link cost ``c_max R (1 - rho_m)``,
    so every cost is in [0, 1]) and Clarabel's absolute tolerances act relatively.
    """
    import cvxpy as cp

    strict, size_cap = bool(opts["strict"]), int(opts["max_lp_size"])
    sizes = source_sizes(links, tau, base_dist, strict)
    mode = opts["lp_sources"]
    if mode == "auto":
        mode = "all" if int(sizes.sum()) <= size_cap else "generate"
    if mode == "all":
        sources = np.arange(n)
    else:
        sources = fit_sources(initial_sources(n, base_dist), np.zeros(0, np.int64), sizes, size_cap)
    tol = opts["lp_tolerance"]
    tol = float(tol) if tol is not None else (1e-6 if mode == "all" else 1e-3)
    time_limit = float(opts["time_limit"])
    deadline = t0 + time_limit
    run = _LPRun(mode)
    compile_rate = _COMPILE_SECONDS_PER_VARIABLE  # refined by each round's measurement
    while True:
        run.sources = sources.tolist()
        remaining = time_limit - (time.perf_counter() - t0)
        if remaining <= 0.0:
            run.limit = Limit.TIME
            return run
        # building and compiling cannot be interrupted either: a round whose estimated
        # compile and Clarabel start do not fit in the time left is not built at all
        variables = int(sizes[sources].sum()) + len(links)
        compile_guess = compile_rate * variables
        start_guess = compile_guess * (1.0 + _ITERATION_SHARE * _SETUP_PER_COMPILE)
        if remaining < start_guess + _REPAIR_RESERVE * time_limit:
            run.limit = Limit.TIME
            run.note = (
                f"; an LP of about {variables} variables was not built ({remaining:.3g} s left,"
                f" about {start_guess:.3g} s needed to compile it and start Clarabel)"
            )
            return run
        t_build = time.perf_counter()
        model = build_layered(
            n,
            links,
            cost / scale,
            tau,
            sources,
            fixed,
            limit / scale,
            "cost",
            False,
            bool(opts["aggregated"]),
            integer=False,
            strict=strict,
        )
        settings: dict[str, Any] = {
            "tol_gap_rel": tol,
            "tol_gap_abs": tol,
            "tol_feas": tol,
            "tol_ktratio": tol,
            "direct_solve_method": opts["kkt_solver"],
            "max_threads": 1,
        }
        t_compile = time.perf_counter()
        with warnings.catch_warnings():  # "may be inaccurate": judged by the status below
            warnings.simplefilter("ignore", UserWarning)
            data, chain, inverse = model.problem.get_problem_data(cp.CLARABEL, solver_opts=settings)
        t_solve = time.perf_counter()
        run.build_seconds += t_solve - t_build
        compile_rate = max(compile_rate, (t_solve - t_build) / max(variables, 1))
        remaining -= t_solve - t_build
        # Clarabel checks its time limit only between iterations (see _SETUP_PER_COMPILE):
        # it gets the time left less about one iteration and a reserve for the repairs
        block = int(data["A"].nnz) / max(len(sources), 1)
        needed = _setup_per_compile(block) * (t_solve - t_compile)
        clarabel_limit = remaining - needed * _ITERATION_SHARE - _REPAIR_RESERVE * time_limit
        if clarabel_limit < needed:
            run.limit = Limit.TIME
            run.note = (
                f"; an LP of {model.problem.size_metrics.num_scalar_variables} variables"
                f" was not started ({max(remaining, 0.0):.3g} s left, about"
                f" {remaining - clarabel_limit + needed:.3g} s needed for Clarabel's set-up,"
                " first iterations and the repairs)"
            )
            return run
        settings["time_limit"] = clarabel_limit
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                solution = chain.solve_via_data(model.problem, data, False, False, settings)
                model.problem.unpack_results(solution, chain, inverse)
        except cp.error.SolverError:
            run.limit = Limit.OTHER
            return run
        finally:
            run.solve_seconds += time.perf_counter() - t_solve
        run.rounds += 1
        if model.problem.status == cp.INFEASIBLE:
            run.infeasible = True
            return run
        bound = lagrangian_bound(model)
        if bound is not None:
            run.bound = max(run.bound, bound * scale)
        if model.problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            run.limit = Limit.OTHER
            if model.problem.status == cp.USER_LIMIT:  # CVXPY's word for time or iterations
                stopped_by = str(getattr(solution, "status", ""))  # Clarabel's own status
                run.limit = Limit.TIME if stopped_by == "MaxTime" else Limit.ITERATION
        if model.x.value is None:
            return run
        x_lp = np.asarray(model.x.value, dtype=np.float64)
        for threshold in _THRESHOLDS:
            rounded = (x_lp >= threshold) | fixed
            run.offer(repair_keep(n, links, cost, rounded, fixed, tau, deadline=deadline), cost)
        proven = run.value - max(run.bound, floor) <= 1e-9 * abs(run.value)
        if mode == "all" or run.limit is not Limit.NONE or proven:
            return run
        grown = fit_sources(
            violated_nodes(n, links[(x_lp >= 0.5) | fixed], tau), sources, sizes, size_cap
        )
        if grown.size == sources.size:
            return run
        sources = grown


# Building and compiling the LP, per variable: 2.1-3.8 us at N = 30-100 here, 6.2 us for the
# 2.8M variables of all sources at N = 200; the low end, so that no round is refused that fits
_COMPILE_SECONDS_PER_VARIABLE = 2e-6
# Clarabel's set-up, initial point and first iteration, in units of the CVXPY compile time
# of the same LP: 6-8 for all-sources LPs at N = 30-100 (e.g. N = 100: compile 0.65 s,
# set-up 2.2 s, initial point 1.9 s), but the factorisation outgrows the compile as one
# source's block (the blocks meet only in x) gets larger: 9.4, 15, 25 for one source at
# N = 200, 500, 1000 (68k, 226k, 415k nonzeros), about 0.04 sqrt(nonzeros per source);
# 0.05 leaves a margin.
# None of it can be interrupted, so a round with less time left than this is not started.
_SETUP_PER_COMPILE = 8.0
_SETUP_PER_SQRT_BLOCK = 0.05
# one interior-point iteration, as a share of the above (set-up : initial point : first
# iteration measured about 1 : 3.5 : 5.5 at N = 1000, one source): Clarabel may overrun
# its limit by it (seen: 1.7 s past a 2 s limit), so its limit is cut by that much
_ITERATION_SHARE = 0.6
# share of the time limit kept for rounding and repair after the last LP round
_REPAIR_RESERVE = 0.05
# seconds past the deadline allowed for the greedy fallback's pruning
_GRACE = 0.2


def _setup_per_compile(nonzeros_per_source: float) -> float:
    """Clarabel's uninterruptible start as a multiple of the compile time (see above)."""
    return max(_SETUP_PER_COMPILE, _SETUP_PER_SQRT_BLOCK * math.sqrt(nonzeros_per_source))


# Rounding thresholds tried on each LP answer; the cheapest repaired graph is kept.
_THRESHOLDS = (0.5, 0.25, 0.75)
