"""The exact method ``milp``: brute-force optima, statuses, the time limit, the cut kernel."""

from __future__ import annotations

import importlib.util
import itertools
import math
import time
from dataclasses import replace

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from solvers import Decision, Limit, Parameters, Problem, Status, decide
from solvers.examples import random_problem
from solvers.geometry import Region
from solvers.methods.covering import solve_covering
from solvers.methods.covering_cuts import minimal_cuts, repair
from solvers.scores import link_scores

HAS_LAYERED = importlib.util.find_spec("solvers.methods.layered") is not None


def link_costs(problem: Problem) -> tuple[np.ndarray, np.ndarray]:
    """Base links (index rows) and their estimated costs, scored as decide() does."""
    idx = problem.indexed()
    par = idx.parameters
    s = link_scores(
        idx.regions, idx.links, par.communication_radius, par.rho_m, par.alpha, par.c_max
    )
    return idx.links, s.estimated_cost


def brute_force(problem: Problem) -> dict[str, float | None]:
    """Optima over every subset of base links: min cost, min deletions, min-cost tree.

    Reachability within tau_D hops by boolean matrix powers over all keep-masks at once.
    """
    links, cost = link_costs(problem)
    n, m = len(problem.nodes), len(links)
    par = problem.parameters
    tau, limit = par.diameter_bound, par.budget - par.budget_margin
    masks = ((np.arange(2**m)[:, None] >> np.arange(m)) & 1).astype(bool)
    ok = np.zeros(len(masks), dtype=bool)
    for start in range(0, len(masks), 16384):
        chunk = masks[start : start + 16384]
        adj = np.zeros((len(chunk), n, n), dtype=np.float32)
        adj[:, links[:, 0], links[:, 1]] = chunk
        adj[:, links[:, 1], links[:, 0]] = chunk
        reach = adj + np.eye(n, dtype=np.float32)
        for _ in range(tau - 1):
            reach = np.minimum(reach + reach @ adj, 1.0)
        ok[start : start + 16384] = (reach > 0).all(axis=(1, 2))
    kept_cost = masks.astype(np.float64) @ cost
    ok &= kept_cost <= limit + 1e-9
    count = masks.sum(axis=1)
    best: dict[str, float | None] = {"cost": None, "keep_most": None, "tree": None}
    if ok.any():
        best["cost"] = float(kept_cost[ok].min())
        best["keep_most"] = float(m - count[ok].max())
        i = int(np.flatnonzero(ok)[np.argmin(kept_cost[ok])])
        g = nx.Graph(list(map(tuple, links[masks[i]])))
        g.add_nodes_from(range(n))
        assert nx.is_connected(g) and nx.diameter(g) <= tau  # the reference checks itself
    trees = ok & (count == n - 1)
    if trees.any():
        best["tree"] = float(kept_cost[trees].min())
    return best


def kept_graph(problem: Problem, d: Decision) -> nx.Graph:
    deleted = {frozenset(e) for e in d.deleted_links}
    g = nx.Graph([e for e in problem.links if frozenset(e) not in deleted])
    g.add_nodes_from(problem.nodes)
    return g


def check_invariants(problem: Problem, d: Decision) -> None:
    base = {frozenset(e) for e in problem.links}
    cands = {frozenset(e) for e in problem.candidate_links} - base
    assert {frozenset(e) for e in d.deleted_links} <= base
    assert {frozenset(e) for e in d.added_links} <= cands
    g = kept_graph(problem, d)
    assert nx.is_connected(g)
    assert d.diameter_after_deletion == nx.diameter(g)
    if d.feasible:
        par = problem.parameters
        assert d.diameter_after_deletion <= par.diameter_bound
        assert d.budget_met
        assert d.cost_after_deletion <= par.budget - par.budget_margin + 1e-9
    ecc = nx.eccentricity(g)
    assert ecc[d.fallback_central_node] == min(ecc.values())
    if d.status is Status.OPTIMAL and d.method == "milp":  # a proof closes the gap
        assert_closed(problem, d)


def assert_closed(problem: Problem, d: Decision) -> None:
    """The proof's gap: the relative one asked for, or HiGHS's absolute 1e-6 of the largest
    link cost (the option's documented reading), never more."""
    assert d.objective is not None and d.bound is not None
    rel_gap = max(float(d.options["mip_rel_gap"]), 1e-6)
    if d.options["objective"] == "cost":
        slack = max(rel_gap * abs(d.objective), 1e-6 * problem.parameters.max_link_cost)
    else:
        slack = 0.0  # deletions are integers
    assert d.objective - d.bound <= slack * (1 + 1e-9) + 1e-15, (d.objective, d.bound)


SMALL = [
    (n, seed, dim, slack)
    for n, seed, dim, slack in itertools.product((6, 8, 9), (0, 1), (2, 3), (0, 1, 2))
    if (n + seed + dim + slack) % 2 == 0
]


@pytest.mark.parametrize(("n", "seed", "dim", "slack"), SMALL)
def test_milp_equals_brute_force(n: int, seed: int, dim: int, slack: int) -> None:
    problem, _ = random_problem(n, seed, dim, slack, base_degree=3.5)
    _, cost = link_costs(problem)
    # a budget that binds for "keep_most" but leaves the cheapest graph feasible
    par = replace(problem.parameters, budget=0.75 * float(cost.sum()), budget_margin=0.01)
    problem = replace(problem, parameters=par)
    best = brute_force(problem)
    for mode, options in (
        ("cost", {}),  # auto: a minimum spanning tree when it meets the bound, else the models
        ("cost", {"formulation": "covering"}),
        ("keep_most", {"objective": "keep_most"}),
        ("tree", {"tree": True}),
        ("tree", {"tree": True, "formulation": "center"}),
    ):
        d = decide(problem, "milp", **options)
        if best[mode] is None:
            assert d.status is Status.INFEASIBLE and d.message
            assert d.deleted_links == ()
            continue
        assert d.status is Status.OPTIMAL, (mode, d.message)
        check_invariants(problem, d)
        assert d.objective == pytest.approx(best[mode], rel=1e-6, abs=1e-9)
        if mode == "keep_most":
            assert len(d.deleted_links) == best[mode]
        else:
            assert d.cost_after_deletion == pytest.approx(best[mode], rel=1e-6, abs=1e-9)
        if mode == "tree":
            assert len(problem.links) - len(d.deleted_links) == n - 1
        assert d.bound is not None and d.bound <= d.objective + 1e-9


@pytest.mark.parametrize(("n", "seed", "dim", "slack"), SMALL[::3])
def test_covering_with_an_incumbent_still_finds_the_optimum(
    n: int, seed: int, dim: int, slack: int
) -> None:
    # The auto formulation resumes the covering search with the optimal tree as incumbent:
    # whatever the incumbent (the whole base graph, an optimum, one that does not certify),
    # the answer is the brute-force optimum, proven.
    problem, _ = random_problem(n, seed, dim, slack, base_degree=3.5)
    links, cost = link_costs(problem)
    tau = problem.parameters.diameter_bound
    best = brute_force(problem)["cost"]
    assert best is not None
    optimum = decide(problem, "milp")
    deleted = {frozenset(e) for e in optimum.deleted_links}
    index = {frozenset(e): k for k, e in enumerate(problem.links)}
    optimal_keep = np.ones(len(links), dtype=bool)
    optimal_keep[[index[e] for e in deleted]] = False
    fixed = np.zeros(len(links), dtype=bool)
    for incumbent in (np.ones(len(links), bool), optimal_keep, np.zeros(len(links), bool)):
        r = solve_covering(n, links, cost, tau, fixed, math.inf, incumbent=incumbent)
        assert r.status is Status.OPTIMAL, r.message
        assert r.objective == pytest.approx(best, rel=1e-6, abs=1e-9)
        assert r.bound is not None and r.bound <= r.objective + 1e-9
        assert r.keep is not None and cost[r.keep].sum() == pytest.approx(best, abs=1e-9)


@pytest.mark.skipif(not HAS_LAYERED, reason="the layered formulations are not available")
@pytest.mark.parametrize("formulation", ["layered", "layered_plain"])
def test_layered_formulations_equal_brute_force(formulation: str) -> None:
    for seed in (0, 1):
        problem, _ = random_problem(8, seed, 3, 1, base_degree=3.5)
        best = brute_force(problem)
        d = decide(problem, "milp", formulation=formulation)
        assert d.status is Status.OPTIMAL
        assert d.cost_after_deletion == pytest.approx(best["cost"], rel=1e-6, abs=1e-9)


def test_diameter_infeasible_is_a_status() -> None:
    problem, _ = random_problem(15, seed=2, diameter_slack=-1)
    d = decide(problem, "milp")
    assert d.status is Status.INFEASIBLE
    assert "diameter" in d.message
    assert d.deleted_links == ()


@pytest.mark.parametrize("tree", [False, True])
def test_budget_infeasible_is_a_status(tree: bool) -> None:
    problem, _ = random_problem(9, seed=4, diameter_slack=1, base_degree=3.5)
    best = brute_force(problem)["tree" if tree else "cost"]
    assert best is not None
    par = replace(problem.parameters, budget=0.999 * best - 1e-6)
    d = decide(replace(problem, parameters=par), "milp", tree=tree)
    assert d.status is Status.INFEASIBLE
    assert "budget" in d.message
    assert d.deleted_links == ()


def test_time_limit_returns_a_checked_decision_in_time() -> None:
    decide(random_problem(20, seed=0, diameter_slack=0)[0], "milp", time_limit=1.0)  # warm up
    problem, _ = random_problem(400, seed=0, diameter_slack=0)
    t0 = time.perf_counter()
    d = decide(problem, "milp", time_limit=1.0)
    wall = time.perf_counter() - t0
    assert wall < 2.0
    assert d.status in (Status.FEASIBLE, Status.NO_SOLUTION_FOUND)
    assert d.limit is Limit.TIME
    g = kept_graph(problem, d)
    assert nx.is_connected(g)
    if d.status is Status.FEASIBLE:
        assert nx.diameter(g) <= problem.parameters.diameter_bound
        assert d.bound is not None and d.bound <= d.objective
    else:
        assert d.deleted_links == ()


@pytest.mark.parametrize("n", [20, 25, 30])
def test_milp_costs_no_more_than_greedy(n: int) -> None:
    par = Parameters(diameter_bound=8, cost_threshold=0.02)
    problem, _ = random_problem(n, seed=n, diameter_slack=None, parameters=par)
    greedy = decide(problem, "greedy")
    d = decide(problem, "milp", time_limit=3.0)
    check_invariants(problem, d)
    assert d.feasible
    if greedy.feasible:
        assert d.cost_after_deletion <= greedy.cost_after_deletion * (1 + 1e-6) + 1e-9
    assert d.bound is not None and d.bound <= d.cost_after_deletion + 1e-9


@pytest.mark.parametrize("formulation", ["covering", "layered"])
def test_optimal_under_a_loose_gap_is_optimal_within_it_and_says_how_far(
    formulation: str,
) -> None:
    # OPTIMAL means optimal within mip_rel_gap (as in MathOpt); the gap must then be the
    # proven one, and the bound a true lower bound on the optimum
    par = Parameters(diameter_bound=8, cost_threshold=0.02)
    problem, _ = random_problem(20, seed=2, diameter_slack=None, parameters=par)
    exact = decide(problem, "milp", formulation="covering", time_limit=60.0)
    assert exact.status is Status.OPTIMAL
    loose = decide(problem, "milp", formulation=formulation, time_limit=60.0, mip_rel_gap=0.5)
    check_invariants(problem, loose)
    assert loose.status is Status.OPTIMAL and loose.gap is not None and loose.gap <= 0.5
    assert loose.bound is not None and loose.objective is not None
    assert loose.bound <= exact.objective * (1 + 1e-6) + 1e-9
    assert loose.gap == pytest.approx((loose.objective - loose.bound) / loose.objective)


def _graph_case(seed: int, n: int, extra: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    tree = [(int(rng.integers(0, v)), v) for v in range(1, n)]
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n) if (i, j) not in set(tree)]
    chosen = rng.permutation(len(pairs))[:extra]
    return np.array(sorted(tree + [pairs[k] for k in chosen]), dtype=np.int64)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    n=st.integers(4, 12),
    extra=st.integers(0, 12),
    bound=st.integers(1, 5),
    share=st.floats(0.2, 0.9),
)
def test_minimal_cuts_separate_and_are_minimal(
    seed: int, n: int, extra: int, bound: int, share: float
) -> None:
    links = _graph_case(seed, n, extra)
    rng = np.random.default_rng(seed + 1)
    keep = rng.random(len(links)) < share
    g = nx.Graph(list(map(tuple, links[keep])))
    g.add_nodes_from(range(n))
    dist = dict(nx.all_pairs_shortest_path_length(g))
    pairs = [(s, t) for s in range(n) for t in range(s + 1, n) if dist[s].get(t, n) > bound]
    if not pairs:
        return
    order = rng.permutation(np.flatnonzero(~keep))
    cuts = minimal_cuts(n, links, keep, np.array(pairs), bound, order)
    assert len(cuts) == len(pairs)

    def far(removed: set[int], s: int, t: int) -> bool:
        h = nx.Graph([tuple(e) for k, e in enumerate(links.tolist()) if k not in removed])
        h.add_nodes_from(range(n))
        return not nx.has_path(h, s, t) or nx.shortest_path_length(h, s, t) > bound

    for (s, t), cut in zip(pairs, cuts, strict=True):
        removed = set(cut.tolist())
        assert removed <= set(np.flatnonzero(~keep).tolist())
        assert far(removed, s, t)
        assert all(not far(removed - {e}, s, t) for e in removed)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(4, 12), extra=st.integers(0, 12))
def test_repair_meets_the_bound(seed: int, n: int, extra: int) -> None:
    links = _graph_case(seed, n, extra)
    rng = np.random.default_rng(seed)
    g = nx.Graph(list(map(tuple, links)))
    bound = nx.diameter(g) + int(rng.integers(0, 2))
    cost = rng.random(len(links))
    keep = rng.random(len(links)) < 0.5
    fixed = rng.random(len(links)) < 0.2
    out = repair(n, links, cost, keep, bound, fixed)
    assert out is not None
    h = nx.Graph(list(map(tuple, links[out])))
    h.add_nodes_from(range(n))
    assert nx.is_connected(h) and nx.diameter(h) <= bound
    assert out[fixed].all()
    for e in np.flatnonzero(out & ~fixed):  # the deletion pass left nothing to delete
        smaller = nx.Graph(list(map(tuple, links[out & (np.arange(len(links)) != e)])))
        smaller.add_nodes_from(range(n))
        assert not nx.is_connected(smaller) or nx.diameter(smaller) > bound
    assert repair(n, links, cost, keep, nx.diameter(g) - 1, fixed) is None


@pytest.mark.parametrize("c_max", [1e-12, 1e-5, 1e20, 1e50])
def test_decisions_do_not_depend_on_the_cost_scale(c_max: float) -> None:
    # costs are proportional to c_max; the solvers' tolerances are absolute, so the exact
    # methods must solve on scaled costs to stay exact (and numerically sound) at any scale
    problem, _ = random_problem(8, 3, diameter_slack=None, base_degree=3.5, comm_degree=6)
    par = replace(problem.parameters, diameter_bound=4)
    unit = replace(problem, parameters=par)
    scaled = replace(problem, parameters=replace(par, c_max=c_max * par.c_max))
    for method, options in (
        ("milp", {}),
        ("milp", {"formulation": "covering"}),
        ("milp", {"formulation": "layered"}),
        ("milp", {"tree": True}),
        ("relaxation", {}),
    ):
        a, b = decide(unit, method, **options), decide(scaled, method, **options)
        assert b.status is a.status, (method, options)
        assert a.objective is not None and b.objective is not None
        assert b.objective == pytest.approx(a.objective * c_max, rel=1e-6)
        assert a.bound is not None and b.bound is not None
        assert b.bound == pytest.approx(a.bound * c_max, rel=1e-4)
        assert b.gap == pytest.approx(a.gap, abs=1e-4)


@pytest.mark.parametrize("unit", [1e-6, 1e6])
def test_decisions_do_not_depend_on_the_length_unit(unit: float) -> None:
    # lengths (R, coordinates, radii) in another unit: risk scores are unchanged and every
    # cost is multiplied by the unit, so the decisions must be the same
    problem, _ = random_problem(8, 3, diameter_slack=None, base_degree=3.5, comm_degree=6)
    par = replace(problem.parameters, diameter_bound=4)
    unit_problem = replace(problem, parameters=par)
    regions = [Region(r.centres * unit, r.radii * unit) for r in problem.regions]
    par_scaled = replace(par, communication_radius=par.communication_radius * unit)
    scaled = replace(problem, regions=regions, parameters=par_scaled)
    for method, options in (("milp", {}), ("milp", {"tree": True}), ("relaxation", {})):
        a, b = decide(unit_problem, method, **options), decide(scaled, method, **options)
        assert b.status is a.status, (method, options)
        assert set(b.deleted_links) == set(a.deleted_links), (method, options)
        assert a.objective is not None and b.objective is not None
        assert b.objective == pytest.approx(a.objective * unit, rel=1e-6)
        assert a.bound is not None and b.bound is not None
        assert b.bound == pytest.approx(a.bound * unit, rel=1e-4)


def test_keep_most_stopped_early_still_keeps_everything_when_it_may() -> None:
    # without a budget, keeping every link is optimal for "keep_most"; a search stopped at
    # once must still offer it rather than a heuristic's deletions
    problem, _ = random_problem(30, 0, diameter_slack=1)
    d = decide(problem, "milp", objective="keep_most", time_limit=0.001)
    assert d.feasible and d.deleted_links == ()


def test_an_infeasible_budget_is_stated_in_the_problems_units() -> None:
    # the model solves in units of the largest link cost (0.4 here): the message said 2.5
    problem, _ = random_problem(12, seed=2)
    assert problem.parameters.max_link_cost == pytest.approx(0.4)
    tight = replace(problem, parameters=replace(problem.parameters, budget=1.0))
    for options in ({}, {"tree": True}, {"formulation": "layered"}):
        d = decide(tight, "milp", time_limit=5.0, **options)
        assert d.status is Status.INFEASIBLE and "budget - budget_margin = 1)" in d.message


def test_a_search_stopped_before_any_bound_still_bounds_by_the_spanning_tree() -> None:
    par = Parameters(diameter_bound=8, cost_threshold=0.02)
    problem, _ = random_problem(50, seed=0, diameter_slack=None, parameters=par)
    d = decide(problem, "milp", time_limit=0.001)
    mst = decide(problem, "mst")  # Method B: a minimum spanning tree, the cheapest graph
    assert d.bound == pytest.approx(mst.cost_after_deletion)
    if d.objective is not None:
        assert d.bound <= d.objective and d.gap is not None


@pytest.mark.parametrize(("n", "seed"), [(14, 1), (12, 4)])
@pytest.mark.parametrize("gap", [1e-9, 0.0])
def test_a_gap_below_highs_tolerances_still_proves_the_optimum(
    n: int, seed: int, gap: float
) -> None:
    # a cut-off row asking for less than HiGHS's tolerances let the incumbent back in as
    # "better": these instances came back FEASIBLE at a 2.5-4.6% gap instead of OPTIMAL
    problem, _ = random_problem(n, seed=seed, diameter_slack=0, base_degree=5)
    d = decide(problem, "milp", mip_rel_gap=gap, time_limit=20)
    reference = decide(problem, "milp", formulation="layered", mip_rel_gap=gap, time_limit=20)
    assert reference.status is Status.OPTIMAL
    assert d.status is Status.OPTIMAL, d.message
    assert d.objective == pytest.approx(reference.objective, rel=1e-6)
    assert_closed(problem, d)


@pytest.mark.parametrize(
    ("method", "options"),
    [("milp", {}), ("milp", {"formulation": "covering"}), ("relaxation", {})],
)
def test_a_minimum_spanning_tree_answer_has_its_exact_cost_as_bound(
    method: str, options: dict[str, str]
) -> None:
    # The bound (the tree's cost, summed by numpy) lay one ulp above the decision's cost
    # (an exact sum) on 14 of these 60 answers: a reviewer's compare showed gaps of -1e-16,
    # and "bound <= cost" failed for an OPTIMAL answer; then, with the bound summed exactly,
    # a named formulation's objective (its own numpy sum) lay an ulp below the bound.
    for seed in range(30):
        problem, _ = random_problem(20, seed=seed)
        loose = replace(problem, parameters=replace(problem.parameters, diameter_bound=19))
        d = decide(loose, method, **options)
        assert d.status is Status.OPTIMAL  # (covering keeps the zero-cost links beside a tree)
        assert d.bound == d.objective == d.cost_after_deletion, seed
