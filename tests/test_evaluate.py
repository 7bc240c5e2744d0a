"""solvers.evaluate: a proposed decision scored like decide() scores its own."""

from __future__ import annotations

import math
from dataclasses import replace

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from solvers import (
    InvalidProblemError,
    UnknownMethodError,
    UnknownOptionError,
    decide,
    evaluate,
    score_links,
)
from solvers.examples import random_problem


@pytest.mark.parametrize("method", ["greedy", "mst", "mst_diameter", "milp"])
@pytest.mark.parametrize("seed", [0, 1])
def test_evaluating_a_decision_reproduces_it(method: str, seed: int) -> None:
    problem, _ = random_problem(14, seed=seed)
    d = decide(problem, method, seed=seed)
    ev = evaluate(problem, list(d.deleted_links), list(d.added_links), seed=seed)
    assert ev.cost_before == pytest.approx(d.cost_before, abs=1e-9)
    assert ev.cost_after_deletion == pytest.approx(d.cost_after_deletion, abs=1e-9)
    assert ev.cost_after == pytest.approx(d.cost_after, abs=1e-9)
    assert (ev.diameter_before, ev.diameter_after_deletion) == (
        d.diameter_before,
        d.diameter_after_deletion,
    )
    assert ev.diameter_after == d.diameter_after
    assert (ev.central_node, ev.fallback_central_node) == (
        d.central_node,
        d.fallback_central_node,
    )
    assert ev.budget_met == d.budget_met
    assert ev.feasible == (
        d.diameter_after_deletion <= problem.parameters.diameter_bound and d.budget_met
    )


@given(st.integers(0, 10_000), st.data())
def test_connectivity_and_diameters_match_networkx(seed: int, data: st.DataObject) -> None:
    problem, _ = random_problem(10, seed=seed % 50)
    links = list(problem.links)
    cands = list(problem.candidate_links)
    deleted = data.draw(st.lists(st.sampled_from(links), unique=True)) if links else []
    added = data.draw(st.lists(st.sampled_from(cands), unique=True)) if cands else []
    # either orientation names the same link
    deleted = [(v, u) if k % 2 else (u, v) for k, (u, v) in enumerate(deleted)]
    ev = evaluate(problem, deleted, added)
    kept = nx.Graph(links)
    kept.add_nodes_from(problem.nodes)
    kept.remove_edges_from(deleted)
    after = kept.copy()
    after.add_edges_from(added)
    assert ev.connected_after_deletion == nx.is_connected(kept)
    assert ev.connected_after == nx.is_connected(after)
    if nx.is_connected(kept):
        assert ev.diameter_after_deletion == nx.diameter(kept)
        ecc = nx.eccentricity(kept)
        assert ecc[ev.fallback_central_node] == min(ecc.values())
    else:
        assert ev.diameter_after_deletion is None and not ev.feasible
    if nx.is_connected(after):
        assert ev.diameter_after == nx.diameter(after)
    bound = problem.parameters.diameter_bound
    expect = (
        nx.is_connected(kept)
        and nx.diameter(kept) <= bound
        and ev.cost_after_deletion
        <= problem.parameters.budget - problem.parameters.budget_margin + 1e-9
    )
    assert ev.feasible == expect and ev.feasible == (not ev.violations)


def test_fixed_rule_keeps_the_central_node() -> None:
    problem, _ = random_problem(12, seed=3)
    ev = evaluate(problem, [], [], central_node_rule="fixed")
    assert ev.central_node == ev.fallback_central_node == problem.central_node


@pytest.mark.parametrize(
    ("deleted", "added", "field"),
    [
        ([(0, 0)], [], "deleted_links[0]"),
        ([(0, 999)], [], "deleted_links[0]"),
        ([[1]], [], "deleted_links[0]"),
        ([], "base", "added_links[0]"),
        ("cand", [], "deleted_links[0]"),
        ("twice", [], "deleted_links[1]"),
    ],
)
def test_bad_proposals_name_the_item(deleted: object, added: object, field: str) -> None:
    problem, _ = random_problem(12, seed=4)
    if deleted == "cand":
        deleted = [problem.candidate_links[0]]
    if deleted == "twice":
        u, v = problem.links[0]
        deleted = [(u, v), (v, u)]
    if added == "base":
        added = [problem.links[0]]
    with pytest.raises(InvalidProblemError) as err:
        evaluate(problem, deleted, added)  # type: ignore[arg-type]
    assert err.value.field == field


def test_unknown_option_is_rejected() -> None:
    problem, _ = random_problem(8, seed=0)
    with pytest.raises(UnknownOptionError):
        evaluate(problem, [], [], time_limit=1.0)
    with pytest.raises(UnknownOptionError):
        evaluate(problem, [], [], seed="zero")


def test_a_candidate_equal_to_a_base_link_is_ignored_and_cannot_be_added() -> None:
    problem, _ = random_problem(12, seed=4)
    u, v = problem.links[0]
    doubled = replace(problem, candidate_links=(*problem.candidate_links, (v, u)))
    # decide: the same decision as without the duplicate (it is no candidate)
    assert decide(doubled, "greedy").added_links == decide(problem, "greedy").added_links
    # evaluate: adding it names the item and says why
    with pytest.raises(InvalidProblemError, match="base link: it is in the graph") as err:
        evaluate(doubled, [], [(v, u)])
    assert err.value.field == "added_links[0]"


@pytest.mark.parametrize("budget", [1e9, math.inf])
def test_a_disconnected_graph_costs_infinity_and_misses_any_budget(budget: float) -> None:
    problem, _ = random_problem(12, seed=4)
    problem = replace(problem, parameters=replace(problem.parameters, budget=budget))
    node = problem.nodes[0]
    cut = [link for link in problem.links if node in link]  # isolate node 0
    ev = evaluate(problem, cut)
    assert not ev.connected_after_deletion and ev.diameter_after_deletion is None
    assert ev.cost_after_deletion == math.inf and not ev.budget_met and not ev.feasible
    assert ev.violations == ("the graph after deletion is disconnected (its cost is infinite)",)
    # the costs of connected graphs are sums of link costs, as before
    assert math.isfinite(ev.cost_before) and math.isfinite(evaluate(problem, []).cost_after)


def test_numpy_links_and_numpy_option_values_are_taken_as_decide_takes_them() -> None:
    # a simulator holds links as (m, 2) arrays and seeds as numpy integers: decide took
    # them, evaluate said "a link is a pair of nodes" and "expected int, got int64"
    problem, _ = random_problem(12, seed=3)
    d = decide(problem, "greedy", seed=np.int64(3))
    as_lists = evaluate(problem, list(d.deleted_links), list(d.added_links), seed=3)
    as_arrays = evaluate(
        problem,
        np.array(d.deleted_links, dtype=np.int64).reshape(-1, 2),
        [np.array(link) for link in d.added_links],
        seed=np.int64(3),
    )
    assert as_arrays == as_lists
    assert as_arrays.cost_after_deletion == pytest.approx(d.cost_after_deletion)


@pytest.mark.parametrize("method", ["greedy", "mst_diameter", "milp", "relaxation"])
def test_a_decision_evaluates_with_its_own_method_and_options(method: str) -> None:
    # evaluate(**decision.options) refused the method's own options (time_limit, ...)
    problem, _ = random_problem(12, seed=2)
    d = decide(problem, method, seed=4, reading="interval")
    ev = evaluate(problem, d.deleted_links, d.added_links, method=d.method, **d.options)
    assert ev.feasible == d.feasible
    assert ev.cost_after_deletion == pytest.approx(d.cost_after_deletion, rel=1e-12)
    assert ev.central_node == d.central_node
    with pytest.raises(UnknownOptionError, match="time_limt"):
        evaluate(problem, [], [], method=method, time_limt=1.0)
    with pytest.raises(UnknownMethodError):
        evaluate(problem, [], [], method="no_such_method")
    with pytest.raises(UnknownOptionError, match="always validates"):  # was taken, then ignored
        evaluate(problem, [], [], method=method, validate=False)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.data())
def test_costs_are_exact_sums_so_deleting_never_raises_one(seed: int, data: st.DataObject) -> None:
    # each cost is the exactly rounded sum of its links' estimated costs: summed in floating
    # point as they came, deleting links of cost 0 could raise a cost by one ulp (a client
    # saw cost_after_deletion above cost_before)
    problem, _ = random_problem(14, seed=seed % 40)
    table = score_links(problem)
    cost = dict(zip(table.links, table.estimated_cost.tolist(), strict=True))
    cand = dict(zip(table.candidate_links, table.candidate_estimated_cost.tolist(), strict=True))
    zero = [e for e in problem.links if cost[e] == 0.0]
    deleted = data.draw(st.lists(st.sampled_from(zero), unique=True)) if zero else []
    added = data.draw(st.lists(st.sampled_from(list(cand)), unique=True)) if cand else []
    ev = evaluate(problem, deleted, added)
    assert ev.cost_before == math.fsum(cost.values())
    if ev.connected_after_deletion:
        assert ev.cost_after_deletion == ev.cost_before  # only zero-cost links went
        kept = [c for e, c in cost.items() if e not in deleted]
        assert ev.cost_after == math.fsum(kept + [cand[e] for e in added])
        assert ev.cost_after >= ev.cost_after_deletion


@pytest.mark.parametrize("seed", range(8))
def test_a_decisions_costs_are_exact_sums_too(seed: int) -> None:
    problem, _ = random_problem(20, seed=seed)
    table = score_links(problem)
    cost = dict(zip(table.links, table.estimated_cost.tolist(), strict=True))
    cand = dict(zip(table.candidate_links, table.candidate_estimated_cost.tolist(), strict=True))
    d = decide(problem, "greedy")
    kept = [c for e, c in cost.items() if e not in set(d.deleted_links)]
    assert d.cost_before == math.fsum(cost.values())
    assert d.cost_after_deletion == math.fsum(kept) <= d.cost_before
    assert d.cost_after == math.fsum(kept + [cand[e] for e in d.added_links])
