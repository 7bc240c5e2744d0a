"""Algorithm 1's budget rules, its bound at equality and its objective, against the reference.

The reference is :func:`benchmarks.reference_greedy.reference_greedy`, an independent
networkx restatement of Algorithm 1, fed the same scores.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace
from typing import Any

import pytest

from solvers import Status, decide
from solvers.examples import random_problem
from tests.problems import point_problem, reference_decision


def _same(a: Iterable[tuple[Any, Any]], b: Iterable[tuple[Any, Any]]) -> bool:
    return {frozenset(e) for e in a} == {frozenset(e) for e in b}


@pytest.mark.parametrize("order", ["cost", "paper"])
def test_paper_budget_rule_equals_thereference_decision(order: str) -> None:
    # the paper rule's running cost drops with every accepted deletion, on budgets where
    # the rule bites (at 0.97 of the total it deletes many links, at 0.95 none)
    checked = 0
    for seed in range(25):
        problem, _ = random_problem(14, seed=seed, diameter_slack=2)
        total = decide(problem, "greedy").cost_before
        for share in (0.99, 0.97, 0.96):
            pb = replace(problem, parameters=replace(problem.parameters, budget=share * total))
            d = decide(pb, "greedy", candidate_order=order, budget_rule="paper")
            ref = reference_decision(pb, order, "paper")
            assert _same(d.deleted_links, ref.deleted_links), (seed, share)
            checked += len(ref.deleted_links) > 1
    assert checked > 5


@pytest.mark.parametrize("order", ["cost", "paper"])
def test_a_base_graph_exactly_at_the_bound_is_feasible(order: str) -> None:
    # diameter == tau_D meets the bound (<=): the greedy still deletes, as the reference
    hits = 0
    for seed in range(30):
        problem, _ = random_problem(14, seed=seed, diameter_slack=0)
        d = decide(problem, "greedy", candidate_order=order)
        assert d.diameter_before == problem.parameters.diameter_bound
        assert d.status is not Status.INFEASIBLE, seed
        assert _same(d.deleted_links, reference_decision(problem, order, "final").deleted_links), (
            seed
        )
        hits += bool(d.deleted_links)
    assert hits > 0


def test_greedys_objective_is_the_kept_cost() -> None:
    # the greedy's objective is the estimated cost of what it keeps
    for seed in range(10):
        problem, _ = random_problem(14, seed=seed, diameter_slack=2)
        d = decide(problem, "greedy")
        assert d.deleted_links
        assert d.objective == pytest.approx(d.cost_after_deletion, rel=1e-12, abs=1e-15)


def test_paper_rule_accepts_a_deletion_that_meets_a_zero_budget_exactly() -> None:
    # a zero-cost 4-cycle, budget 0: the paper rule accepts a deletion whose remaining
    # cost (0) equals budget - margin (0), as the reference and the 'final' rule do
    square = [(0.0, 0.0), (0.5, 0.0), (0.5, 0.5), (0.0, 0.5)]
    problem = point_problem(square, [(0, 1), (1, 2), (2, 3), (3, 0)], diameter_bound=3, budget=0.0)
    for order in ("cost", "paper"):
        d = decide(problem, "greedy", candidate_order=order, budget_rule="paper")
        ref = reference_decision(problem, order, "paper")
        assert d.deleted_links == ((0, 1),) and _same(d.deleted_links, ref.deleted_links)
        assert d.status is Status.FEASIBLE and d.budget_met
