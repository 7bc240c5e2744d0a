"""What milp and the relaxation report when a limit stops them: the status, the limit, the bound.

Mutations of the status code survived the rest of the suite (a time-limited search reported
OPTIMAL with a 22-49% gap, a HiGHS time limit named OTHER, the resumed search promoted to
OPTIMAL without its gap closed, a bound in cost units for the fewest-deletions objective).
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pytest
from numpy.typing import NDArray

from solvers import Decision, Limit, Parameters, Status, decide
from solvers.decide import COMMON_OPTIONS, scored_context
from solvers.examples import random_problem
from solvers.methods import milp as milp_module
from solvers.methods.mip import FormulationResult, fixed_links, solve_highs
from solvers.methods.mst import spanning_tree_mask
from solvers.methods.rounding import repair_keep


def assert_stopped_by_time(d: Decision) -> None:
    assert d.status is Status.FEASIBLE, d.message
    assert d.limit is Limit.TIME, d.message
    assert d.gap is not None and d.gap > 1e-6, d.gap
    assert d.bound is not None and d.objective is not None and d.bound <= d.objective


def test_a_tree_search_stopped_by_highs_time_limit_is_feasible_and_says_time() -> None:
    # the centre model is stopped by HiGHS's own kTimeLimit (gap about 20% after 0.5 s)
    problem, _ = random_problem(40, seed=0, diameter_slack=0)
    d = decide(problem, "milp", tree=True, formulation="center", time_limit=0.5)
    assert_stopped_by_time(d)


def test_a_split_tree_search_stopped_by_its_clock_is_feasible_and_says_time() -> None:
    # tau_D = 9: 40 groups of link centres, about 3 s to prove here; 24 of 40 LPs in 1 s
    problem, _ = random_problem(50, seed=0, diameter_slack=3)
    d = decide(problem, "milp", tree=True, time_limit=0.3)
    assert d.details["formulation"] == "center_split"
    assert_stopped_by_time(d)
    assert "search over centres" in d.message


@pytest.mark.parametrize("formulation", ["auto", "covering"])
def test_a_general_search_stopped_by_time_is_feasible_with_its_gap_open(formulation: str) -> None:
    problem, _ = random_problem(30, seed=0, diameter_slack=0)
    assert_stopped_by_time(decide(problem, "milp", formulation=formulation, time_limit=1.0))


def test_the_layered_search_gives_highs_only_the_time_left() -> None:
    problem, _ = random_problem(25, seed=0, diameter_slack=0)
    start = time.perf_counter()
    d = decide(problem, "milp", formulation="layered", time_limit=2.0)
    wall = time.perf_counter() - start
    assert d.status in (Status.OPTIMAL, Status.FEASIBLE), d.message
    assert wall < 2.0 + 0.6  # the whole limit for every round: half as long again


def test_a_large_layered_search_keeps_its_limit_with_compile_time_and_fallback() -> None:
    # a reviewer's case (1000 robots): HiGHS was given the whole limit after CVXPY had
    # compiled for 0.4 s, and the greedy fallback and a repair ran after it: 2.1 s for a
    # limit of 1 s, past the service's hard deadline (limit + 1 s), which then answered
    # with nothing deleted
    decide(random_problem(20, seed=1)[0], "milp", time_limit=0.5)  # warm up
    problem, _ = random_problem(1000, seed=11)
    start = time.perf_counter()
    d = decide(problem, "milp", formulation="layered", time_limit=1.0)
    wall = time.perf_counter() - start
    assert d.status is Status.FEASIBLE and d.limit is Limit.TIME, d.message
    assert wall < 2.0, wall


def test_highs_is_not_started_when_the_compile_used_up_the_limit() -> None:
    import cvxpy as cp

    x = cp.Variable(40, boolean=True)
    problem = cp.Problem(cp.Minimize(cp.sum(x)), [cp.sum(x[:20]) >= 3, x[5] + x[30] >= 1])
    out = solve_highs(problem, x, 1e-3, 1e-6)  # any CVXPY compile takes more than 1 ms
    assert out.status is Status.NO_SOLUTION_FOUND and out.limit is Limit.TIME
    assert out.x is None and out.solve_seconds == 0.0 and "no time left" in out.message
    assert out.compile_seconds > 0.0
    # with time, the same model solves
    solved = solve_highs(problem, x, 10.0, 1e-6)
    assert solved.status is Status.OPTIMAL and solved.objective == pytest.approx(3.0)


def test_auto_spends_the_time_left_when_no_tree_is_found() -> None:
    # diameter bound = base diameter: the tree model finds no spanning tree within it, and
    # auto returned after about 60% of its limit instead of resuming the covering search
    problem, _ = random_problem(30, seed=0, diameter_slack=0)
    start = time.perf_counter()
    d = decide(problem, "milp", time_limit=3.0)
    wall = time.perf_counter() - start
    assert d.status is Status.FEASIBLE and d.limit is Limit.TIME
    assert wall > 0.85 * 3.0, wall


def _resume_case(
    first_seconds: float,
) -> tuple[FormulationResult, FormulationResult, NDArray[np.bool_]]:
    par = Parameters(diameter_bound=8, cost_threshold=0.02)
    problem, _ = random_problem(40, seed=40, diameter_slack=None, parameters=par)
    opts = {k: s.default for k, s in COMMON_OPTIONS.items()}
    opts |= {k: s.default for k, s in milp_module.MILP_OPTIONS.items()}
    ctx = scored_context(problem, opts)
    pb = ctx.problem
    n, links, cost = pb.n, pb.links, ctx.link_cost
    limit = pb.parameters.budget - pb.parameters.budget_margin
    fixed = fixed_links(n, links, cost, keep_zero_cost=True)
    first = milp_module._solve(ctx, "covering", fixed, limit, first_seconds)
    tau = int(pb.parameters.diameter_bound)
    incumbent = repair_keep(n, links, cost, spanning_tree_mask(n, links, cost), fixed, tau)
    assert incumbent is not None
    again = milp_module._resume(ctx, first, fixed, limit, 0.6, incumbent)
    return first, again, incumbent


def test_a_resumed_search_keeps_the_better_bound_and_claims_no_proof_it_lacks() -> None:
    first, again, _ = _resume_case(0.8)
    assert first.bound is not None and again.bound is not None
    assert again.bound >= first.bound
    assert again.objective is not None
    gap = (again.objective - again.bound) / abs(again.objective)
    if gap > 1e-6:
        assert again.status is Status.FEASIBLE
        assert again.limit is Limit.TIME
    else:
        assert again.status is Status.OPTIMAL


def test_fewest_deletions_stopped_at_once_reports_no_bound_in_cost_units() -> None:
    problem, _ = random_problem(30, 0, diameter_slack=1)
    d = decide(problem, "milp", objective="keep_most", time_limit=0.001)
    assert d.feasible and d.objective == 0.0
    assert d.bound is None or d.bound <= d.objective


@pytest.mark.parametrize(("n", "seed", "slack"), [(10, 2, 1), (14, 0, 2), (14, 3, 2), (18, 1, 1)])
def test_relaxation_is_optimal_exactly_when_its_bound_meets_its_cost(
    n: int, seed: int, slack: int
) -> None:
    problem, _ = random_problem(n, seed, diameter_slack=slack)
    d = decide(problem, "relaxation")
    assert d.gap is not None and d.bound is not None and d.objective is not None
    assert (d.status is Status.OPTIMAL) == (d.objective - d.bound <= 1e-9 * abs(d.objective))
    cases_with_a_gap = d.gap > 1e-6
    if cases_with_a_gap:
        assert d.status is Status.FEASIBLE


def test_every_proven_milp_optimum_has_its_gap_closed() -> None:
    for n, seed in ((12, 0), (16, 1), (20, 2)):
        problem, _ = random_problem(n, seed)
        d = decide(problem, "milp", time_limit=10.0)
        if d.status is Status.OPTIMAL:
            assert d.gap is not None and d.gap <= float(d.options["mip_rel_gap"]) * (1 + 1e-9)
        assert d.bound is not None and d.objective is not None
        assert np.isfinite(d.bound) and d.bound <= d.objective + 1e-9


def test_a_fewest_deletions_incumbent_proven_under_its_cut_off_is_optimal() -> None:
    # the cut-off row excludes every count below the incumbent's; the bound was rounded to
    # one less (ceil(53 - (1 - 1e-6) - 1e-6) = 52), so a proof came back FEASIBLE, limit NONE
    from dataclasses import replace

    from solvers.methods.covering import solve_covering

    problem, _ = random_problem(40, seed=1, diameter_slack=1)
    problem = replace(problem, parameters=replace(problem.parameters, budget=14.0))
    best = decide(problem, "milp", objective="keep_most", time_limit=20.0)
    assert best.status is Status.OPTIMAL
    opts = {k: s.default for k, s in COMMON_OPTIONS.items()}
    ctx = scored_context(
        problem, opts | {k: s.default for k, s in milp_module.MILP_OPTIONS.items()}
    )
    pb = ctx.problem
    deleted = {frozenset(problem.nodes.index(v) for v in e) for e in best.deleted_links}
    keep = np.array([frozenset(map(int, e)) not in deleted for e in pb.links])
    scale = float(pb.parameters.max_link_cost)
    budget = (pb.parameters.budget - pb.parameters.budget_margin) / scale
    fixed = fixed_links(pb.n, pb.links, ctx.link_cost, keep_zero_cost=True)
    tau = int(pb.parameters.diameter_bound)
    args = (pb.n, pb.links, ctx.link_cost / scale, tau, fixed, budget)
    r = solve_covering(*args, "keep_most", False, 10.0, 1e-6, keep)
    assert r.status is Status.OPTIMAL and r.limit is Limit.NONE, (r.status, r.bound)
    assert r.bound == r.objective == float(len(best.deleted_links))
    assert isinstance(r.bound, float)


@pytest.mark.parametrize("formulation", ["auto", "covering"])
def test_a_search_that_ends_without_a_proof_names_a_limit(formulation: str) -> None:
    # a reviewer's fuzz case: bound 1 (only the complete base graph meets it) and a budget
    # 4.2e-10 below its cost: HiGHS's answers break the budget by less than its tolerance,
    # so no proof either way; the answer said limit NONE, as if the search had finished
    problem, _ = random_problem(6, seed=3224, diameter_slack=0, base_degree=6.0)
    tight = replace(problem.parameters, budget=4.170147583833257)
    d = decide(replace(problem, parameters=tight), "milp", formulation=formulation, time_limit=3)
    assert d.status is not Status.OPTIMAL
    assert d.status is Status.INFEASIBLE or d.limit is not Limit.NONE, (d.status, d.message)


def test_a_tree_model_stopped_at_once_says_time() -> None:
    # budget 1e-7 below the optimal tree: with 1 ms the model's answer fails the exact
    # budget check and no time is left to retry it; that is the clock's doing
    problem, _ = random_problem(5, seed=20, diameter_slack=0, base_degree=3.5)
    par = replace(problem.parameters, diameter_bound=2, budget=0.35006447678303604)
    problem = replace(problem, parameters=par)
    d = decide(problem, "milp", tree=True, formulation="center", time_limit=0.001)
    assert d.status in (Status.INFEASIBLE, Status.NO_SOLUTION_FOUND), d.message
    assert d.limit is (Limit.NONE if d.status is Status.INFEASIBLE else Limit.TIME), d.message
