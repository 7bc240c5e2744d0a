"""Proofs at the edges of the solvers' tolerances: what OPTIMAL, INFEASIBLE and a bound claim.

An independent audit (54 000 calls against a brute force) found three ways to claim more than
was proven: the layered formulations returned HiGHS's answer, optimal only within HiGHS's
absolute gap of 1e-6 (in units of the largest link cost), as OPTIMAL with a bound above the
true optimum; several methods called INFEASIBLE a budget that ``decide`` itself counts as met
(it allows a rounding slack of 1e-9 of the largest link cost); and an INFEASIBLE that
``decide`` proves from a method's NO_SOLUTION_FOUND kept the method's limit and bound.
"""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp

from solvers import Limit, Parameters, Problem, Region, Status, decide, evaluate, score_links
from solvers.examples import random_problem
from solvers.methods.mip import solve_highs
from solvers.methods.solver_stack import load_solver_stack, unpack_solution
from solvers.problem import budget_slack

Case = tuple[Problem, float, tuple[Any, ...]]


def _balls_problem(
    at: dict[str, tuple[list[float], float]],
    links: list[tuple[str, str]],
    central: str,
    parameters: Parameters,
) -> Problem:
    """A team whose regions are the balls ``at[node] = (centre, radius)``, no candidates."""
    regions = [Region.ball(*at[v]) for v in at]
    return Problem(
        nodes=list(at),
        links=links,
        candidate_links=[],
        central_node=central,
        regions=regions,
        parameters=parameters,
    )


def _brute_force(problem: Problem) -> Case:
    """The cheapest deletions meeting the diameter bound (no budget), and their cost."""
    cost = score_links(problem).estimated_cost
    links, tau = list(problem.links), problem.parameters.diameter_bound
    best, deleted = math.inf, ()
    for r in range(len(links) + 1):
        for keep in itertools.combinations(range(len(links)), r):
            g = nx.Graph([links[k] for k in keep])
            g.add_nodes_from(problem.nodes)
            total = math.fsum(cost[k] for k in keep)
            if nx.is_connected(g) and nx.diameter(g) <= tau and total < best:
                best = total
                deleted = tuple(e for k, e in enumerate(links) if k not in keep)
    return problem, best, deleted


def _tiny_link_case() -> Case:
    # one link costs 1.4e-7 (3e-6 of the optimum, in units of the largest link cost below
    # HiGHS's absolute gap): keeping it is "optimal" to HiGHS, deleting it is the optimum
    at = {
        "r9": ([0.17614217384433065, 0.5477691210540029, 0.541484075374185], 0.0),
        "r55": ([0.05228504062461688, 0.5800293966055491, 0.609739779647615], 0.2),
        "r43": ([0.013453820118413165, 0.6177612274596579, 0.09767542898579275], 0.05),
        "r58": ([0.7659274348004208, 0.7751429707566184, 0.5933938052664085], 0.0),
        "r68": ([0.7505468751647021, 0.43142432635152406, 0.5730465322813358], 0.0),
        "r96": ([0.4480254617404475, 0.7654766087699043, 0.5629058896601772], 0.1),
    }
    links = [("r96", "r9"), ("r58", "r68"), ("r43", "r9"), ("r9", "r58"), ("r55", "r68")]
    links.append(("r96", "r43"))
    par = Parameters(rho_m=0.8, cost_threshold=0.05)
    return _brute_force(_balls_problem(at, links, "r9", par))


def _slack_case() -> Case:
    at = {
        "r42": ([0.08911433806762278, 0.034730159179283446], 0.0),
        "r41": ([0.6060382057987126, 0.16903048407807786], 0.1),
        "r1": ([0.5530137397955573, 0.49152709041978665], 0.0),
        "r26": ([0.6550265190100433, 0.39018744859793536], 0.1),
        "r92": ([0.411087561552413, 0.9046885095766999], 0.2),
    }
    links = [("r41", "r26"), ("r92", "r41"), ("r41", "r42"), ("r1", "r26"), ("r92", "r42")]
    links.append(("r42", "r26"))
    par = Parameters(rho_m=0.8, c_max=3.0, p=0.0, diameter_bound=3, cost_threshold=0.05)
    problem = _balls_problem(at, links, "r41", par)
    return _brute_force(problem)


@pytest.mark.parametrize("formulation", ["layered", "layered_plain", "covering", "auto"])
@pytest.mark.parametrize("budget", ["none", "the optimum"])
def test_optimal_is_the_optimum_and_the_bound_stays_below_it(formulation: str, budget: str) -> None:
    problem, best, deleted = _tiny_link_case()
    if budget != "none":
        problem = replace(problem, parameters=replace(problem.parameters, budget=best))
    d = decide(problem, "milp", formulation=formulation)
    assert d.status is Status.OPTIMAL and d.limit is Limit.NONE, d.message
    assert d.objective == pytest.approx(best, rel=1e-9)
    assert set(d.deleted_links) == set(deleted)
    assert d.bound is not None and d.bound <= best
    assert d.gap is not None and d.gap <= 1e-5  # within HiGHS's tolerances, said as such


METHODS = [
    ("relaxation", {}),
    ("milp", {}),
    ("milp", {"formulation": "layered"}),
    ("milp", {"formulation": "covering", "tree": True, "objective": "keep_most"}),
    ("milp", {"tree": True}),
    ("greedy", {}),
]


@pytest.mark.parametrize(("method", "options"), METHODS)
def test_a_budget_decide_counts_as_met_is_never_called_infeasible(
    method: str, options: dict[str, Any]
) -> None:
    problem, best, deleted = _slack_case()
    slack = budget_slack(score_links(problem).estimated_cost)
    within = replace(problem, parameters=replace(problem.parameters, budget=best - 0.5 * slack))
    assert evaluate(within, deleted, []).budget_met  # decide's own rule: it fits
    d = decide(within, method, **options)
    assert d.status is not Status.INFEASIBLE, d.message
    if method == "milp":
        assert d.status is Status.OPTIMAL and d.budget_met, d.message
    # and beyond the slack nothing fits: the exact methods prove it
    beyond = replace(problem, parameters=replace(problem.parameters, budget=best - 3 * slack))
    assert not evaluate(beyond, deleted, []).budget_met
    d = decide(beyond, method, **options)
    if method == "milp":
        assert d.status is Status.INFEASIBLE, d.message
    assert d.status is not Status.OPTIMAL


@pytest.mark.parametrize(
    ("method", "options"),
    [("mst_diameter", {"max_swaps": 0}), ("milp", {"formulation": "layered"})],
)
def test_an_infeasibility_decide_proves_reports_no_limit_and_no_bound(
    method: str, options: dict[str, Any]
) -> None:
    # a path of four points (every link costs 0) and a chord, budget below 0: Method C
    # needs a swap it may not make (limit ITERATION), and decide() proves that no graph fits
    at = [(0.0, 0.0), (0.3, 0.0), (0.6, 0.0), (0.9, 0.0)]
    problem = Problem(
        nodes=[0, 1, 2, 3],
        links=[(0, 1), (1, 2), (2, 3), (1, 3)],
        candidate_links=[],
        central_node=0,
        regions=[Region.ball([x, y, 0.0], 0.0) for x, y in at],
        parameters=Parameters(diameter_bound=2, budget=0.0, budget_margin=0.01),
    )
    d = decide(problem, method, **options)
    assert d.status is Status.INFEASIBLE, d.message
    assert d.limit is Limit.NONE and d.bound is None and d.gap is None, d


def _tree_case() -> Problem:
    # c_max 1e-6 and a budget above the cheapest tree (1.25e-6): HiGHS's presolve of the
    # centre model postsolves to a point breaking a row and reports a solve error (an audit
    # found it at budget 2.13e-6; with the budget slack, 243 of 4000 budgets in 1.2e-6 to
    # 3e-6 still did, this one among them)
    at = {
        "r51": ([0.4739151447147349, 0.22429640997158645, 0.978993607890157], 0.05),
        "r20": ([1.0577291201293753, 0.005988940656371579, 0.6227218488679912], 0.0),
        "r88": ([1.0987898350533873, 0.40303594046254193, 0.10628427578829162], 0.1),
        "r68": ([1.0649228836720026, 0.12273882157116678, 0.5268470926222472], 0.1),
        "r61": ([0.4756536156496462, 0.7844300821324902, 0.968839446263417], 0.05),
        "r29": ([1.0817807483712236, 0.4657253041640877, 0.39873935770416485], 0.05),
        "r35": ([0.6110142080494382, 0.13389394717597017, 0.4286361703672169], 0.0),
    }
    links = [("r51", "r68"), ("r35", "r68"), ("r20", "r61"), ("r51", "r61"), ("r61", "r29")]
    links += [("r68", "r20"), ("r35", "r88"), ("r88", "r61")]
    par = Parameters(
        c_max=1e-6, diameter_bound=4, cost_threshold=0.0, budget=1.4885302100753558e-06
    )
    return _balls_problem(at, links, "r29", par)


@pytest.mark.parametrize("formulation", ["center", "auto"])
def test_a_solve_error_of_highs_presolve_is_retried_without_it(formulation: str) -> None:
    d = decide(_tree_case(), "milp", objective="keep_most", tree=True, formulation=formulation)
    assert d.status is Status.OPTIMAL and d.limit is Limit.NONE, d.message
    assert "failed" not in d.message
    assert d.objective == d.bound == len(d.deleted_links) == 8 - 6


def _lp_highs_leaves_unknown() -> tuple[Any, Any]:
    """The LP of ``tests/data/highs_unknown_lp.json`` as a CVXPY problem and its first
    variable (see the file's "about": infeasible; HiGHS's presolve ends it as kUnknown)."""
    import cvxpy as cp

    data = json.loads((Path(__file__).parent / "data" / "highs_unknown_lp.json").read_text())
    nf, nn = data["n_free"], data["n_nonneg"]
    r, c, v = np.array(data["entries"]).T
    a = sp.csr_array((v, (r.astype(int), c.astype(int))), shape=(len(data["row_upper"]), nf + nn))
    cost = np.array(data["cost"])
    x, y = cp.Variable(nf), cp.Variable(nn, nonneg=True)
    rows = a[:, :nf] @ x + a[:, nf:] @ y <= np.array(data["row_upper"])
    return cp.Problem(cp.Minimize(cost[:nf] @ x + cost[nf:] @ y), [rows]), x


def test_an_lp_that_highs_presolve_cannot_classify_is_solved_again_without_it() -> None:
    # HiGHS ended this infeasible LP with kUnknown, CVXPY raised a bare ValueError reading it,
    # and solve_highs let it through (a request would have ended as an internal error)
    import cvxpy as cp

    load_solver_stack()
    problem, x = _lp_highs_leaves_unknown()
    reference = cp.Problem(problem.objective, problem.constraints)
    reference.solve(solver=cp.CLARABEL)
    assert reference.status == cp.INFEASIBLE  # an independent solver's verdict
    out = solve_highs(problem, x, 10.0, 1e-6)
    assert out.status is Status.INFEASIBLE and out.x is None, out
    fresh, _ = _lp_highs_leaves_unknown()
    data, chain, inverse = fresh.get_problem_data(cp.HIGHS)
    raw = chain.solve_via_data(fresh, data, False, False, {"output_flag": False, "threads": 1})
    if raw["model_status"] != "kUnknown":
        pytest.skip(f"this HiGHS classifies the LP with presolve ({raw['model_status']})")
    with pytest.raises(cp.error.SolverError, match="kUnknown"):
        unpack_solution(fresh, raw, chain, inverse)


def test_any_certified_tree_is_optimal_for_the_fewest_deletions() -> None:
    # every spanning tree deletes m - (n - 1) links; a tree found by the fallback heuristic
    # (here after a 1 ms limit stopped the centre model) is as good as any
    problem, _ = random_problem(30, seed=0, diameter_slack=3)
    d = decide(problem, "milp", objective="keep_most", tree=True, time_limit=0.001)
    if d.status is Status.NO_SOLUTION_FOUND:
        pytest.skip(f"no tree certified within the limit on this machine: {d.message}")
    assert d.status is Status.OPTIMAL and d.limit is Limit.NONE, d.message
    assert "tree is optimal" in d.message  # the fallback's tree, not the model's proof
    m, n = len(problem.links), len(problem.nodes)
    assert d.objective == d.bound == len(d.deleted_links) == m - (n - 1)


def test_a_budget_equal_to_the_optimal_tree_is_proven() -> None:
    # HiGHS met the budget row within its 1e-6: its tree broke the budget by less than that,
    # failed the exact check, and the answer was the heuristic's tree, FEASIBLE, unproven.
    # An answer that breaks the budget is solved again at HiGHS's tightest tolerances.
    at = {
        "r9": ([0.17614217384433065, 0.5477691210540029, 0.541484075374185], 0.0),
        "r55": ([0.05228504062461688, 0.5800293966055491, 0.609739779647615], 0.2),
        "r72": ([0.715609394870499, 0.5761753643843031, 0.6228414548349741], 0.0),
        "r43": ([0.013453820118413165, 0.6177612274596579, 0.09767542898579275], 0.05),
        "r58": ([0.7659274348004208, 0.7751429707566184, 0.5933938052664085], 0.0),
        "r68": ([0.7505468751647021, 0.43142432635152406, 0.5730465322813358], 0.0),
        "r24": ([0.16412082798661992, 0.34388323730515946, 0.5876228498968985], 0.0),
        "r96": ([0.4480254617404475, 0.7654766087699043, 0.5629058896601772], 0.1),
    }
    links = [("r96", "r9"), ("r96", "r24"), ("r58", "r68"), ("r43", "r58"), ("r43", "r9")]
    links += [("r72", "r9"), ("r9", "r58"), ("r55", "r68"), ("r72", "r96"), ("r96", "r43")]
    par = Parameters(rho_m=0.8, diameter_bound=9, cost_threshold=0.05)
    problem = _balls_problem(at, links, "r72", par)
    best = decide(problem, "milp", tree=True)
    assert best.status is Status.OPTIMAL and best.objective is not None
    at_budget = replace(problem, parameters=replace(par, budget=best.objective))
    d = decide(at_budget, "milp", tree=True, formulation="center")
    assert d.status is Status.OPTIMAL and d.budget_met, d.message
    assert d.objective == best.objective  # (another tree of the same cost may be chosen)
