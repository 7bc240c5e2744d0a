"""decide(): invariants of every decision, agreement with a networkx reference, errors."""

from __future__ import annotations

import math
from dataclasses import replace

import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from benchmarks.reference_greedy import reference_greedy
from solvers import (
    METHODS,
    Decision,
    InvalidProblemError,
    Limit,
    Parameters,
    Problem,
    Status,
    UnknownMethodError,
    UnknownOptionError,
    decide,
    evaluate,
)
from solvers.examples import example_problem, random_problem
from solvers.geometry import Region


def graph_of(problem: Problem, links: list[tuple[object, object]]) -> nx.Graph:
    g = nx.Graph()
    g.add_nodes_from(problem.nodes)
    g.add_edges_from(links)
    return g


def check_invariants(problem: Problem, d: Decision, enforce_bound: bool = True) -> None:
    base = {frozenset(e) for e in problem.links}
    cands = {frozenset(e) for e in problem.candidate_links} - base
    deleted = {frozenset(e) for e in d.deleted_links}
    added = {frozenset(e) for e in d.added_links}
    assert deleted <= base
    assert added <= cands and not (added & base)
    kept = [e for e in problem.links if frozenset(e) not in deleted]
    g_kept = graph_of(problem, kept)
    g_after = graph_of(problem, kept + list(d.added_links))
    assert nx.is_connected(g_kept)
    assert d.diameter_after_deletion == nx.diameter(g_kept)
    assert d.diameter_after == nx.diameter(g_after)
    if enforce_bound and d.status is not Status.INFEASIBLE:
        assert d.diameter_after_deletion <= problem.parameters.diameter_bound
    for graph, centre in ((g_kept, d.fallback_central_node), (g_after, d.central_node)):
        ecc = nx.eccentricity(graph)
        assert ecc[centre] == min(ecc.values())
    assert d.cost_after_deletion <= d.cost_before + 1e-9
    assert d.budget_met == (
        d.cost_after_deletion <= problem.parameters.budget - problem.parameters.budget_margin + 1e-9
    )


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n=st.integers(3, 28),
    seed=st.integers(0, 10_000),
    dim=st.sampled_from([2, 3]),
    slack=st.integers(0, 3),
    order=st.sampled_from(["cost", "paper"]),
    rule=st.sampled_from(["final", "paper"]),
    reading=st.sampled_from(["uniform", "interval"]),
    budget_share=st.sampled_from([1.0, 0.7, 0.3]),
)
def test_greedy_invariants(
    n: int,
    seed: int,
    dim: int,
    slack: int,
    order: str,
    rule: str,
    reading: str,
    budget_share: float,
) -> None:
    problem, _ = random_problem(n, seed=seed, dim=dim, diameter_slack=slack)
    first = decide(problem, "greedy", reading=reading)
    par = replace(problem.parameters, budget=budget_share * first.cost_before)
    problem = replace(problem, parameters=par)
    d = decide(problem, "greedy", candidate_order=order, budget_rule=rule, reading=reading)
    check_invariants(problem, d)
    if d.status is Status.FEASIBLE:
        assert d.budget_met
    again = decide(problem, "greedy", candidate_order=order, budget_rule=rule, reading=reading)
    assert again.deleted_links == d.deleted_links
    assert again.added_links == d.added_links
    assert again.central_node == d.central_node


@settings(max_examples=60, deadline=None)
@given(n=st.integers(3, 24), seed=st.integers(0, 10_000), order=st.sampled_from(["cost", "paper"]))
def test_greedy_equals_networkx_reference_on_same_scores(n: int, seed: int, order: str) -> None:
    problem, _ = random_problem(n, seed=seed, diameter_slack=1)
    d = decide(problem, "greedy", candidate_order=order)
    from solvers.scores import link_scores

    idx = problem.indexed()
    par = problem.parameters
    base = link_scores(idx.regions, idx.links, 1.0, par.rho_m, par.alpha, par.c_max)
    cand = link_scores(idx.regions, idx.candidate_links, 1.0, par.rho_m, par.alpha, par.c_max)
    ref = reference_greedy(
        replace(
            problem,
            links=problem.link_labels(idx.links),
            candidate_links=problem.link_labels(idx.candidate_links),
        ),
        candidate_order=order,
        scores=(base.estimated_cost, cand.confidence_score, cand.estimated_cost),
    )
    assert set(d.deleted_links) == set(ref.deleted_links)
    assert set(d.added_links) == set(ref.added_links)
    assert d.central_node == ref.central_node
    assert d.fallback_central_node == ref.fallback_central_node


@pytest.mark.parametrize("method", sorted(METHODS))
def test_every_method_keeps_invariants(method: str) -> None:
    # 2 s: a decision stopped by its limit must keep them too (10 s, the default, took the
    # milp case 50 s in CI with nothing more to show)
    options = {"time_limit": 2.0} if method in ("milp", "relaxation") else {}
    for seed in range(5):
        problem, _ = random_problem(24, seed=seed, diameter_slack=2)
        d = decide(problem, method, **options)
        check_invariants(problem, d, enforce_bound=method != "mst")
        assert d.method == method


@pytest.mark.parametrize("method", sorted(METHODS))
def test_a_bound_beyond_n_minus_1_decides_as_n_minus_1(method: str) -> None:
    # a connected graph on n nodes has diameter <= n - 1: larger bounds say the same, and
    # must neither size a model after themselves nor overflow an integer array
    problem, _ = random_problem(16, seed=2)
    n = len(problem.nodes)
    options = {"time_limit": 10.0} if method in ("milp", "relaxation") else {}

    def with_bound(bound: int) -> Decision:
        par = replace(problem.parameters, diameter_bound=bound)
        return decide(replace(problem, parameters=par), method, **options)

    loose = with_bound(n - 1)
    for bound in (n, 10**9, 2**63 - 1, 2**70, 10**400):  # 10**400: no float holds it
        d = with_bound(bound)
        assert d.status == loose.status
        assert set(d.deleted_links) == set(loose.deleted_links)
        assert d.diameter_after_deletion <= n - 1


def test_mst_keeps_a_minimum_spanning_tree() -> None:
    problem, _ = random_problem(30, seed=3)
    d = decide(problem, "mst")
    idx = problem.indexed()
    cost = decide(problem, "greedy").cost_before
    assert cost >= d.cost_after_deletion
    assert len(problem.links) - len(d.deleted_links) == len(problem.nodes) - 1
    from solvers.scores import link_scores

    par = problem.parameters
    s = link_scores(idx.regions, idx.links, 1.0, par.rho_m, par.alpha, par.c_max)
    g = nx.Graph()
    for (u, v), c in zip(problem.link_labels(idx.links), s.estimated_cost, strict=True):
        g.add_edge(u, v, weight=c)
    best = nx.minimum_spanning_tree(g).size(weight="weight")
    assert d.cost_after_deletion == pytest.approx(best, abs=1e-9)


def test_mst_diameter_meets_bound_or_says_so() -> None:
    for seed in range(6):
        problem, _ = random_problem(30, seed=seed, diameter_slack=0)
        d = decide(problem, "mst_diameter")
        assert d.status in (Status.FEASIBLE, Status.NO_SOLUTION_FOUND), d.message
        if d.status is Status.FEASIBLE:
            assert d.diameter_after_deletion is not None
            assert d.diameter_after_deletion <= problem.parameters.diameter_bound
            if "no spanning tree found" in d.message:  # then it keeps the base graph
                assert d.deleted_links == ()
            else:
                assert len(problem.links) - len(d.deleted_links) == 29
        else:  # only the budget can fail now
            assert "budget" in d.message


def test_mst_diameter_never_claims_what_it_cannot_deliver() -> None:
    # a base graph wider than the bound is INFEASIBLE (deleting never shortens a path);
    # when no tree meets the bound but the base graph does, keeping it is a decision
    problem, _ = random_problem(20, seed=1, diameter_slack=0)
    par = problem.parameters
    wide = replace(problem, parameters=replace(par, diameter_bound=par.diameter_bound - 1))
    d = decide(wide, "mst_diameter")
    assert d.status is Status.INFEASIBLE and "no deletion can meet the bound" in d.message
    assert decide(wide, "greedy").status is Status.INFEASIBLE
    # K4 with diameter_bound 1: no spanning tree of 4 nodes has diameter 1
    corners = [(0.0, 0.0), (0.5, 0.0), (0.5, 0.5), (0.0, 0.5)]
    k4 = Problem(
        nodes=[0, 1, 2, 3],
        links=[(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)],
        candidate_links=[],
        central_node=0,
        regions=[Region.ball([x, y, 0.0], 0.0) for x, y in corners],
        parameters=Parameters(diameter_bound=1),
    )
    d = decide(k4, "mst_diameter")
    assert d.status is Status.FEASIBLE and d.deleted_links == () and d.diameter_after_deletion == 1
    assert "no spanning tree found" in d.message


def test_mst_diameter_names_the_swap_cap_as_the_limit() -> None:
    # a swap search cut short by max_swaps is an iteration limit; one that ran out of
    # improving swaps on its own is not
    problem, _ = random_problem(50, seed=3, parameters=Parameters(budget=math.inf))
    free = decide(problem, "mst_diameter")
    assert free.limit is Limit.NONE and "swaps stalled after" in free.message, free.message
    swaps = int(free.message.split("stalled after ")[1].split(";")[0])
    assert swaps >= 2
    capped = decide(problem, "mst_diameter", max_swaps=swaps - 1)
    assert capped.limit is Limit.ITERATION
    assert f"max_swaps ({swaps - 1}) reached" in capped.message
    roomy = decide(problem, "mst_diameter", max_swaps=swaps + 1)
    assert roomy.limit is Limit.NONE and roomy.message == free.message


def test_fixed_central_node_is_method_d() -> None:
    problem = example_problem()
    d = decide(problem, "greedy", central_node_rule="fixed")
    assert d.central_node == d.fallback_central_node == problem.central_node


def test_infeasible_diameter_is_a_status() -> None:
    problem, _ = random_problem(30, seed=1)
    tight = replace(problem, parameters=replace(problem.parameters, diameter_bound=1))
    d = decide(tight, "greedy")
    assert d.status is Status.INFEASIBLE
    assert "diameter" in d.message
    assert d.deleted_links == ()


def test_paper_budget_rule_rejects_deletions_far_above_budget() -> None:
    problem, _ = random_problem(30, seed=2)
    tiny = replace(problem, parameters=replace(problem.parameters, budget=0.0))
    d = decide(tiny, "greedy", budget_rule="paper")
    assert d.deleted_links == ()
    assert d.status is Status.INFEASIBLE and not d.budget_met  # an MST costs more than 0
    d = decide(tiny, "greedy", budget_rule="final")
    assert d.deleted_links != ()


def test_additions_follow_confidence_threshold() -> None:
    problem, _ = random_problem(30, seed=4)
    none = decide(problem, "greedy").added_links
    every = decide(replace(problem, parameters=replace(problem.parameters, p=1.0)), "greedy")
    assert set(none) <= set(every.added_links)
    assert len(every.added_links) == len(problem.indexed().candidate_links)


def test_unknown_method_and_option() -> None:
    problem = example_problem()
    with pytest.raises(UnknownMethodError, match="available"):
        decide(problem, "simplex")
    with pytest.raises(UnknownOptionError, match="candidate_order"):
        decide(problem, "greedy", candidate_order="random")
    with pytest.raises(UnknownOptionError, match="not an option"):
        decide(problem, "mst", budget_rule="final")


def test_interval_reading_refuses_a_sampling_score_method() -> None:
    # the interval reading needs no samples: montecarlo would be silently ignored
    problem = example_problem()
    for call in (
        lambda: decide(problem, "greedy", reading="interval", score_method="montecarlo"),
        lambda: evaluate(problem, [], reading="interval", score_method="montecarlo"),
    ):
        with pytest.raises(UnknownOptionError, match="interval reading is computed from d_min"):
            call()
    assert decide(problem, "greedy", reading="interval").feasible


def test_bad_arguments_are_typed_errors_naming_the_problem() -> None:
    problem = example_problem()
    with pytest.raises(UnknownMethodError, match="available"):
        decide(problem, ["milp"])  # type: ignore[arg-type]
    for not_a_problem in (None, {}):
        with pytest.raises(InvalidProblemError, match=r"must be a solvers\.Problem"):
            decide(not_a_problem, "greedy")  # type: ignore[arg-type]
    for method, option in (
        ("milp", "time_limit"),
        ("milp", "mip_rel_gap"),
        ("relaxation", "lp_tolerance"),
    ):
        for bad in (math.nan, math.inf, -math.inf):
            # an infinite time_limit was taken, solved, and broke the decision's JSON record
            with pytest.raises(
                UnknownOptionError, match=f"{option}.*finite number, got -?(nan|inf)"
            ):
                decide(problem, method, **{option: bad})
    with pytest.raises(UnknownOptionError, match=r"seed.*>= 0"):
        decide(problem, "greedy", seed=-1)
    # numpy scalars are taken as the Python values they hold
    assert decide(problem, "mst_diameter", max_swaps=np.int64(3)).method == "mst_diameter"
    assert decide(problem, "milp", tree=np.bool_(True)).status is Status.OPTIMAL


def test_montecarlo_scores_give_a_valid_decision() -> None:
    problem = example_problem()
    d = decide(problem, "greedy", score_method="montecarlo", score_samples=500, seed=3)
    check_invariants(problem, d)
    assert d.options["score_method"] == "montecarlo"


def test_single_node_team() -> None:
    from solvers import Region

    pb = Problem([0], [], [], 0, [Region.ball(np.zeros(3), 0.1)], Parameters())
    d = decide(pb, "greedy")
    assert d.deleted_links == () and d.central_node == 0 and d.diameter_after == 0


@pytest.mark.parametrize("seed", range(4))
def test_greedy_on_estimator_regions(seed: int) -> None:
    from solvers.examples import estimator_problem

    problem, team = estimator_problem(30, seed=seed, dim=3 if seed % 2 else 2)
    assert any(r.n_balls > 1 for r in problem.regions)
    for k, region in enumerate(problem.regions):
        assert region.contains(team.positions[k])
    for reading in ("uniform", "interval"):
        d = decide(problem, "greedy", reading=reading)
        check_invariants(problem, d)
