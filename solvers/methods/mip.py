"""What every optimisation method shares: presolve, the HiGHS call through CVXPY, checks.

The HiGHS answer is never trusted blindly: CVXPY can hand back a vector of zeros when HiGHS
stops before it has any incumbent, so a solution counts only when HiGHS reports a feasible
primal solution *and* :func:`certify` confirms connectivity, the diameter bound and the
budget on the kept graph by BFS. The status is mapped here from HiGHS's own report, so
CVXPY's "Solution may be inaccurate" warning is silenced inside the call.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..decision import Limit, Status
from ..graph import UNREACHABLE, bridges, eccentricities, hop_distances
from ..parameters import budget_slack
from .base import OptionSpec
from .solver_stack import absorb_highs_banner, unpack_solution

__all__ = [
    "HIGHS_TOLERANCE",
    "MIP_OPTIONS",
    "Certificate",
    "FormulationResult",
    "SolveOutcome",
    "certify",
    "fixed_links",
    "highs_tolerance",
    "optimal_spanning_tree",
    "solve_highs",
]

MIP_OPTIONS = {
    "time_limit": OptionSpec(
        10.0,
        float,
        "Wall-clock limit in seconds over all solver rounds (scoring and a process's"
        " one-time import of CVXPY excluded).",
        minimum=0.001,
    ),
    "mip_rel_gap": OptionSpec(
        1e-6,
        float,
        "Relative optimality gap at which the search stops; OPTIMAL then means optimal"
        " within it (the decision's gap is the proven one). HiGHS meets its rows within"
        " 1e-6 and closes on an absolute gap of 1e-6 (in units of the largest link cost), so"
        " the searches read gaps below that as that: OPTIMAL is then optimal within it, and"
        " the bound says so.",
        minimum=0.0,
        maximum=1.0,  # at a relative gap of 1 any feasible decision would count as optimal
    ),
}

# HiGHS reports primal_solution_status 2 (kSolutionStatusFeasible) when it has a solution.
_HIGHS_FEASIBLE = 2
# The warning CVXPY raises for an inaccurate status; solve_highs maps the status itself.
_INACCURATE_WARNING = "Solution may be inaccurate"


@dataclass(frozen=True)
class Certificate:
    """The checked facts about a kept-link set."""

    connected: bool
    diameter: int
    cost: float
    budget_met: bool

    def ok(self, diameter_bound: int) -> bool:
        """Connected, within ``diameter_bound`` hops and within the budget: feasible."""
        return self.connected and self.diameter <= diameter_bound and self.budget_met


def certify(
    n: int,
    links: NDArray[np.int64],
    keep: NDArray[np.bool_],
    cost: NDArray[np.float64],
    budget_limit: float,
) -> Certificate:
    """BFS check of the graph of kept links: connectivity, diameter, estimated cost.

    Parameters
    ----------
    n : int
        Number of nodes.
    links : int array (m, 2)
        The base links as index rows.
    keep : bool array (m,)
        Which links the decision keeps.
    cost : float array (m,)
        Estimated cost of every base link.
    budget_limit : float
        ``budget - budget_margin`` (``inf`` for no budget); rounding slack is allowed (see
        :func:`~solvers.parameters.budget_slack`).

    Returns
    -------
    Certificate
        Whether the kept graph is connected, its hop diameter (a sentinel at least
        :data:`~solvers.graph.UNREACHABLE` when it is not connected), its total cost and
        whether that fits the budget; :meth:`Certificate.ok` combines them.

    Examples
    --------
    >>> links = np.array([[0, 1], [1, 2], [0, 2]])
    >>> cost = np.array([0.0, 0.1, 0.4])
    >>> path = certify(3, links, np.array([True, True, False]), cost, budget_limit=0.2)
    >>> path
    Certificate(connected=True, diameter=2, cost=0.1, budget_met=True)
    >>> path.ok(diameter_bound=2), path.ok(diameter_bound=1)
    (True, False)
    >>> lone = certify(3, links, np.array([True, False, False]), cost, budget_limit=0.2)
    >>> lone.connected, lone.ok(diameter_bound=2)
    (False, False)
    >>> certify(3, links, np.array([False, True, True]), cost, budget_limit=0.2).budget_met
    False
    """
    ecc = eccentricities(hop_distances(n, links[keep])) if n else np.zeros(0, dtype=np.int32)
    diameter = int(ecc.max()) if n else 0
    total = float(cost[keep].sum())
    fits = total <= budget_limit + budget_slack(cost)
    return Certificate(diameter < UNREACHABLE, diameter, total, fits)


def fixed_links(
    n: int, links: NDArray[np.int64], cost: NDArray[np.float64], keep_zero_cost: bool
) -> NDArray[np.bool_]:
    """Links an optimum may be assumed to keep: bridges, and (when allowed) zero-cost links.

    Every connected graph keeps every bridge. Keeping a zero-cost link never raises the
    cost and never lengthens a path, so some optimum keeps it whenever the number of kept
    links is free (not in tree mode), though not every optimum does.

    Examples
    --------
    >>> links = np.array([[0, 1], [1, 2], [2, 0], [2, 3]])
    >>> fixed_links(4, links, np.array([1.0, 0.0, 1.0, 1.0]), keep_zero_cost=True).tolist()
    [False, True, False, True]
    """
    fixed = bridges(n, links)
    if keep_zero_cost:
        fixed |= cost <= 0.0
    return fixed


@dataclass
class SolveOutcome:
    """One HiGHS solve: the binary vector (None without a usable incumbent) and its facts."""

    x: NDArray[np.bool_] | None
    status: Status
    limit: Limit
    objective: float | None
    bound: float | None
    compile_seconds: float
    solve_seconds: float
    message: str = ""


def solve_highs(
    problem: Any,
    x: Any,
    time_limit: float,
    mip_rel_gap: float,
    threads: int = 1,
    exact_rows: Sequence[tuple[NDArray[np.float64], float]] = (),
) -> SolveOutcome:
    """Solve a CVXPY problem with HiGHS; map the outcome to a :class:`Status` and limit.

    ``exact_rows`` are rows ``weights @ x <= rhs`` (the budget, a cut-off) that the rounded
    answer must meet exactly, as the certificate checks them: HiGHS meets rows within 1e-6,
    so an answer that breaks one (a budget equal to the optimum, say) is solved again with
    HiGHS's tightest feasibility tolerances (1e-10) in the time left; only then, since a
    tolerance of 1e-9 on every solve made one N = 50 tree model 16 times slower.

    HiGHS's clock starts with its run, and its start (CVXPY handing it the model, presolve,
    the first LP) cannot be interrupted: at N = 1000 (the layered model, one source) about
    0.15 s of hand-over and 0.34 s of HiGHS for a limit near zero, against a compile of
    0.34 s. So HiGHS is given the time left less the compile time, and is not started when
    that leaves nothing (NO_SOLUTION_FOUND, limit TIME).
    """
    import cvxpy as cp

    absorb_highs_banner()
    t0 = time.perf_counter()
    end = t0 + max(float(time_limit), 1e-3)  # the limit covers CVXPY's compilation too
    opts: dict[str, Any] = {
        "mip_rel_gap": float(mip_rel_gap),
        "threads": int(threads),
        "output_flag": False,
    }
    compile_s = 0.0
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", _INACCURATE_WARNING, UserWarning)
            data, chain, inverse = problem.get_problem_data(cp.HIGHS)
            compile_s = time.perf_counter() - t0
            # the uninterruptible start, estimated by the compile time of the same model
            end -= compile_s
            if end <= time.perf_counter():
                message = (
                    f"no time left to start HiGHS after CVXPY's compile ({compile_s:.3g} s;"
                    " its start takes about as long)"
                )
                return SolveOutcome(
                    None, Status.NO_SOLUTION_FOUND, Limit.TIME, None, None, compile_s, 0.0, message
                )
            raw = _solve_chain(problem, chain, data, inverse, opts, end)
            if end > time.perf_counter() and _breaks(exact_rows, x):
                raw = _solve_chain(problem, chain, data, inverse, {**opts, **_TIGHT}, end)
    except cp.error.SolverError as exc:
        wall = time.perf_counter() - t0
        return SolveOutcome(
            None, Status.NUMERICAL_ERROR, Limit.NONE, None, None, compile_s, wall, str(exc)
        )
    wall = time.perf_counter() - t0
    stats = problem.solver_stats
    info = stats.extra_stats if stats is not None else None
    solve_s = max(wall - compile_s, 0.0)
    bound = _finite(getattr(info, "mip_dual_bound", None))
    has_solution = (
        x.value is not None
        and info is not None
        and getattr(info, "primal_solution_status", 0) == _HIGHS_FEASIBLE
    )
    value = np.asarray(x.value) > 0.5 if has_solution else None
    objective = _finite(problem.value) if has_solution else None
    if bound is not None and objective is not None and problem.is_mixed_integer():
        # HiGHS prunes nodes within its gaps, so its dual bound can lie above the optimum
        # by that much (a tree of cost 1.2e-7 came back with bound 1.2e-7 where one of cost
        # 0 existed): only the answer less the tolerance is proven
        bound = min(bound, objective - highs_tolerance(mip_rel_gap, objective))
    if problem.status == cp.OPTIMAL:
        return SolveOutcome(value, Status.OPTIMAL, Limit.NONE, objective, bound, compile_s, solve_s)
    if problem.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        return SolveOutcome(None, Status.INFEASIBLE, Limit.NONE, None, None, compile_s, solve_s)
    limit = _HIGHS_LIMITS.get(str(raw.get("model_status", "")), Limit.OTHER)
    status = Status.FEASIBLE if value is not None else Status.NO_SOLUTION_FOUND
    message = f"HiGHS ended with {raw.get('model_status')}"
    return SolveOutcome(value, status, limit, objective, bound, compile_s, solve_s, message)


_TIGHT = {"mip_feasibility_tolerance": 1e-10, "primal_feasibility_tolerance": 1e-10}


def _solve_chain(
    problem: Any, chain: Any, data: Any, inverse: Any, opts: dict[str, Any], end: float
) -> Any:
    """One HiGHS run of compiled data until ``end`` (a :func:`time.perf_counter` value); a
    solve error of its presolve is retried without it."""
    import cvxpy as cp

    # HiGHS's clock starts with its run: its limit is the time left now
    opts = {**opts, "time_limit": max(end - time.perf_counter(), 1e-3)}
    # solved through the chain rather than problem.solve() to keep HiGHS's own model
    # status, which CVXPY folds into "user_limit" for every limit
    try:
        raw = chain.solve_via_data(problem, data, False, False, opts)
        unpack_solution(problem, raw, chain, inverse)
    except cp.error.SolverError:
        # HiGHS's presolve can postsolve to a point that breaks a row and then report a
        # solve error (seen on a tree model whose budget row has tiny costs), or end with
        # kUnknown (seen on an infeasible LP); the same model without presolve solves, so
        # it gets the time left
        left = end - time.perf_counter()
        if left <= 0.0:
            raise
        raw = chain.solve_via_data(
            problem, data, False, False, {**opts, "presolve": "off", "time_limit": left}
        )
        unpack_solution(problem, raw, chain, inverse)
    return raw


def _breaks(rows: Sequence[tuple[NDArray[np.float64], float]], x: Any) -> bool:
    """Whether the rounded answer (if any) breaks one of ``rows`` (``weights @ x <= rhs``)."""
    if not rows or x.value is None:
        return False
    keep = np.asarray(x.value) > 0.5
    return any(math.fsum(weights[keep]) > rhs for weights, rhs in rows)


#: HiGHS's absolute MIP gap and row tolerance, in units of the largest link cost
HIGHS_TOLERANCE = 1e-6


def highs_tolerance(rel_gap: float, value: float) -> float:
    """How far an answer of ``value`` that HiGHS calls optimal may lie above the optimum.

    HiGHS prunes nodes within its gaps (``rel_gap``, and an absolute 1e-6) and meets rows
    within 1e-6, so its dual bound can end above the optimum by that much; relative gaps
    below 1e-6 are read as 1e-6. A row asking for less improvement than this hands the
    incumbent back as "better".

    >>> highs_tolerance(1e-6, 2.0), highs_tolerance(0.0, 0.5), highs_tolerance(0.01, 3.0)
    (2e-06, 1e-06, 0.03)
    """
    return max(max(rel_gap, HIGHS_TOLERANCE) * abs(value), HIGHS_TOLERANCE)


# HiGHS's model statuses for a search a limit stopped (the rest are Limit.OTHER)
_HIGHS_LIMITS = {"kTimeLimit": Limit.TIME, "kIterationLimit": Limit.ITERATION}


@dataclass
class FormulationResult:
    """What a formulation's whole solve loop (all rounds) returns to its method.

    ``keep`` is a mask over the base links, already certified (or None); ``bound`` is a
    valid lower bound on the objective of every feasible decision (None when unknown).
    """

    keep: NDArray[np.bool_] | None
    status: Status
    limit: Limit
    objective: float | None
    bound: float | None
    compile_seconds: float
    solve_seconds: float
    rounds: int
    message: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


def _finite(value: Any) -> float | None:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def optimal_spanning_tree(
    n: int,
    links: NDArray[np.int64],
    cost: NDArray[np.float64],
    diameter_bound: int,
    budget_limit: float,
) -> NDArray[np.bool_] | None:
    """A minimum spanning tree when it meets the bound and the budget (then it is optimal).

    With non-negative costs no connected kept graph costs less than a minimum spanning
    tree, so the cost-minimising methods return it without building a model.

    >>> links = np.array([[0, 1], [1, 2], [0, 2]])
    >>> optimal_spanning_tree(3, links, np.array([1.0, 1.0, 5.0]), 2, math.inf).tolist()
    [True, True, False]
    >>> optimal_spanning_tree(3, links, np.array([1.0, 1.0, 5.0]), 1, math.inf) is None
    True
    """
    from .mst import spanning_tree_mask  # mst uses this module's neighbours; import late

    if len(cost) and float(cost.min()) < 0.0:
        return None
    tree = spanning_tree_mask(n, links, cost)
    return tree if certify(n, links, tree, cost, budget_limit).ok(diameter_bound) else None
