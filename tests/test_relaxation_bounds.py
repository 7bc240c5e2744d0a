"""What the relaxation's bound and status claim, checked against exact references.

The LP bound must stay valid from a stopped or loose solve (a Lagrangian bound from any
duals), the reported bound is the better of the LP's and the spanning tree's, OPTIMAL
means the brute-force optimum, and a time limit reaches Clarabel once an LP has started.
"""

from __future__ import annotations

import warnings
from dataclasses import replace

import cvxpy as cp
import networkx as nx
import numpy as np
import pytest
from numpy.typing import NDArray

from solvers import Limit, Status, UnknownOptionError, decide
from solvers.examples import random_problem
from solvers.methods.layered import LayeredModel, build_layered
from solvers.methods.relaxation import lagrangian_bound
from tests.problems import brute_force, feasibility_table, nx_graph, random_graph
from tests.test_relaxation import base_costs


def _model(
    n: int, links: NDArray[np.int64], cost: NDArray[np.float64], tau: int, budget: float, tree: bool
) -> LayeredModel:
    return build_layered(
        n, links, cost, tau, np.arange(n), np.zeros(len(links), bool), budget, "cost", tree,
        integer=False, strict=True,
    )  # fmt: skip


@pytest.mark.parametrize("tree", [False, True])
def test_lagrangian_bound_is_valid_from_any_iterate(tree: bool) -> None:
    # the exact LP value v from a tight solve; the bound of the converged duals is v (to the
    # solver's tolerance), and that of every stopped solve is at most v: duals of any
    # iterate give a valid bound, so a time limit never yields a bound above the optimum
    rng = np.random.default_rng(8)
    checked = 0
    for _ in range(3):
        n = 9
        links = random_graph(n, 6, rng)
        cost = rng.random(len(links))
        tau = nx.diameter(nx_graph(n, links)) + 1
        for budget in (np.inf, 0.9 * float(cost.sum())):
            exact = _model(n, links, cost, tau, budget, tree)
            exact.problem.solve(
                solver=cp.CLARABEL, tol_gap_rel=1e-10, tol_gap_abs=1e-10, tol_feas=1e-10
            )
            assert exact.problem.status == cp.OPTIMAL
            value = float(exact.problem.value)
            converged = lagrangian_bound(exact)
            assert converged is not None
            assert value - 1e-6 <= converged <= value + 1e-9
            for iterations in range(1, 12):
                stopped = _model(n, links, cost, tau, budget, tree)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    try:
                        stopped.problem.solve(solver=cp.CLARABEL, max_iter=iterations)
                    except cp.error.SolverError:
                        continue
                bound = lagrangian_bound(stopped)
                if bound is not None:
                    assert bound <= value + 1e-9, (iterations, bound, value)
                    checked += 1
    assert checked >= 30  # most stopped solves leave duals to read


@pytest.mark.parametrize("seed", range(6))
def test_relaxation_bound_and_optimal_claim_against_brute_force(seed: int) -> None:
    problem, _ = random_problem(8, seed, diameter_slack=1, base_degree=3.0)
    idx = problem.indexed()
    costs = base_costs(problem)
    want = brute_force(
        feasibility_table(8, idx.links, problem.parameters.diameter_bound),
        costs,
        np.inf,
        "cost",
        False,
    )
    assert want is not None
    d = decide(problem, "relaxation")
    assert d.bound is not None and d.objective is not None
    lp, mst = d.details["lp_bound"], d.details["mst_bound"]
    best = max(b for b in (lp, mst) if b is not None)
    # the better of the two bounds, never a weaker one (an OPTIMAL answer may round it to
    # the objective, which it equals to 1e-9)
    assert d.bound >= best - 1e-12 or (
        d.status is Status.OPTIMAL and d.bound == pytest.approx(best, rel=1e-9)
    )
    assert d.bound <= want + 1e-9 <= d.objective + 2e-9
    if d.status is Status.OPTIMAL:
        assert d.objective - d.bound <= 1e-9 * abs(d.objective)
        assert d.objective == pytest.approx(want, rel=1e-9, abs=1e-12)
        assert d.gap is not None and d.gap <= 1e-9
    else:
        assert d.status is Status.FEASIBLE
        assert d.objective - d.bound > 1e-9 * abs(d.objective)


def test_a_bound_above_the_budget_from_a_stopped_lp_proves_infeasibility() -> None:
    # every pair must stay linked (diameter_bound 1) and the budget is just below the
    # cheapest such graph; an LP stopped by lp_max_iter before Clarabel can certify its
    # infeasibility still has a valid Lagrangian bound, and once that bound passes the
    # budget it is the proof (the iterate at which it does depends on Clarabel)
    problem, _ = random_problem(4, seed=3, diameter_slack=None, base_degree=3, comm_degree=3)
    complete = replace(problem, parameters=replace(problem.parameters, diameter_bound=1))
    cheapest = decide(complete, "milp")
    assert cheapest.status is Status.OPTIMAL and cheapest.objective is not None
    budget = cheapest.objective - 1e-4
    tight = replace(complete, parameters=replace(complete.parameters, budget=budget))
    by_bound = 0
    for iterations in range(1, 15):
        d = decide(tight, "relaxation", lp_max_iter=iterations)
        lp_bound = d.details["lp_bound"]
        if d.status is Status.INFEASIBLE:
            assert d.limit is Limit.NONE and d.bound is None and not d.deleted_links
            if lp_bound is not None:  # the bound is the proof, not Clarabel's certificate
                assert lp_bound > budget and f"a lower bound {lp_bound:.6g}" in d.message
                by_bound += 1
        else:  # the bound does not prove it yet: the tree over budget, and the cap said
            assert d.status is Status.NO_SOLUTION_FOUND, d.message
            assert d.limit is Limit.ITERATION and lp_bound is not None
            assert lp_bound <= budget
    assert by_bound >= 1


@pytest.mark.parametrize("iterations", [1, 2, 3])
def test_a_stopped_lps_bound_is_never_below_zero(iterations: int) -> None:
    # costs are >= 0, so 0 bounds any decision: an early iterate's Lagrangian bound (valid
    # but negative) is reported as 0, in the details and in the message alike
    problem, _ = random_problem(12, 0, diameter_slack=1)
    d = decide(problem, "relaxation", lp_max_iter=iterations)
    lp_bound = d.details["lp_bound"]
    assert d.details["rounds"] >= 1 and lp_bound is not None
    assert lp_bound >= 0.0
    assert f"LP bound {lp_bound:.6g}," in d.message and "LP bound -" not in d.message


def test_a_time_limit_stops_a_started_lp() -> None:
    # all 60 sources: an LP Clarabel needs about a minute for. A limit that lets it start
    # must also stop it (the limit is handed to Clarabel), and the answer says the clock,
    # not an iteration cap, stopped it. Smaller limits do not start it at all, so the limit
    # grows until a round has started.
    problem, _ = random_problem(60, 0, diameter_slack=2)
    for time_limit in (3.5, 5.0, 8.0):
        d = decide(
            problem, "relaxation", time_limit=time_limit, lp_sources="all", max_lp_size=10**8
        )
        if d.details["rounds"] >= 1:
            break
    else:
        pytest.fail(f"no LP round started within {time_limit} s: {d.message}")
    assert d.status is Status.FEASIBLE and d.limit is Limit.TIME, d.message
    assert d.timings.build + d.timings.solve <= 2 * time_limit + 1.0  # a minute otherwise
    assert d.details["lp_bound"] is not None and d.bound is not None
    assert d.bound <= d.objective


@pytest.mark.parametrize("value", [0, 100_001, 2**32, 2.5, "5"])
def test_lp_max_iter_out_of_range_is_named(value: object) -> None:
    # Clarabel takes a 32-bit count: a larger one overflowed inside CVXPY (OverflowError)
    problem, _ = random_problem(6, 0)
    with pytest.raises(UnknownOptionError, match="lp_max_iter"):
        decide(problem, "relaxation", lp_max_iter=value)
