"""The LP rounds of :mod:`solvers.methods.relaxation`: solve, bound, round and repair.

Each round builds the aggregated layered LP for a set of sources, solves it with Clarabel
within the time left, takes the Lagrangian bound of its duals (valid however loosely the
LP was solved) and turns its answer into decisions by rounding and repair; under source
generation the next round adds the sources whose eccentricity the rounded graph violates.
Clarabel's set-up and the compile before it cannot be interrupted, so a round that would
not fit in the time left is not built (the constants at the end say how that is judged).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..decision import Limit
from .layered import LayeredModel, build_layered, source_sizes
from .layered_solve import fit_sources, initial_sources, violated_nodes
from .rounding import BASIC_ROUNDING, ROUNDING_ORDERS, ROUNDING_THRESHOLDS, round_lp
from .solver_stack import unpack_solution

__all__ = ["LPRun", "lagrangian_bound", "lp_rounds"]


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
class LPRun:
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
    # (threshold, deletion order) of the LP rounding that made ``keep``; None otherwise
    rounded_by: tuple[float, str] | None = None

    def offer(self, keep: NDArray[np.bool_] | None, cost: NDArray[np.float64]) -> bool:
        """Take ``keep`` if it is cheaper than the best so far; whether it was taken."""
        if keep is not None and float(cost[keep].sum()) < self.value:
            self.keep, self.value = keep, float(cost[keep].sum())
            self.rounded_by = None
            return True
        return False


def lp_rounds(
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
) -> LPRun:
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
    run = LPRun(mode)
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
            "max_iter": int(opts["lp_max_iter"]),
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
                unpack_solution(model.problem, solution, chain, inverse)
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
        thresholds, orders = _ROUNDINGS[str(opts["rounding"])]
        rounded = round_lp(n, links, cost, x_lp, fixed, tau, thresholds, orders, deadline)
        if rounded is not None and run.offer(rounded.keep, cost):
            run.rounded_by = (rounded.threshold, rounded.order)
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


def _setup_per_compile(nonzeros_per_source: float) -> float:
    """Clarabel's uninterruptible start as a multiple of the compile time (see above)."""
    return max(_SETUP_PER_COMPILE, _SETUP_PER_SQRT_BLOCK * math.sqrt(nonzeros_per_source))


# The rounding option: thresholds and deletion orders tried on each LP answer (see
# solvers.methods.rounding); the cheapest repaired graph is kept.
_ROUNDINGS = {"many": (ROUNDING_THRESHOLDS, ROUNDING_ORDERS), "basic": BASIC_ROUNDING}
