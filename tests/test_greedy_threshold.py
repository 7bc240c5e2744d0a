"""Greedy's deletion test ``cost >= cost_threshold`` where a cost equals c_bar exactly.

Algorithm 1 makes a link a deletion candidate when c_ij >= c_bar. Random problems with
c_bar = 0.02 never have a cost exactly at c_bar, so here c_bar = 0 (the Parameters default,
met exactly by every short link) and point regions whose costs are known in closed form.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from solvers import Parameters, Status, decide
from solvers.examples import random_problem
from tests.problems import greedy_scores, point_problem, reference_decision


def _same(a: Any, b: Any) -> bool:
    return {frozenset(e) for e in a} == {frozenset(e) for e in b}


@settings(max_examples=40, deadline=None)
@given(n=st.integers(4, 24), seed=st.integers(0, 10_000), order=st.sampled_from(["cost", "paper"]))
def test_greedy_at_the_default_threshold_equals_the_networkxreference_decision(
    n: int, seed: int, order: str
) -> None:
    # c_bar = 0: every zero-cost link (both regions well within rho_m R) is a candidate too
    problem, _ = random_problem(n, seed=seed, diameter_slack=1, parameters=Parameters())
    assert problem.parameters.cost_threshold == 0.0
    d = decide(problem, "greedy", candidate_order=order)
    ref = reference_decision(problem, order)
    assert _same(d.deleted_links, ref.deleted_links)
    assert _same(d.added_links, ref.added_links)
    assert d.central_node == ref.central_node
    assert d.fallback_central_node == ref.fallback_central_node


def test_zero_cost_links_are_deletion_candidates_at_the_default_threshold() -> None:
    # Fixed instances where the reference deletes at least one zero-cost link, so that a
    # strict test (cost > c_bar) would differ; found by scanning seeds with the reference.
    checked = 0
    for seed in range(40):
        problem, _ = random_problem(12, seed=seed, diameter_slack=1, parameters=Parameters())
        cost, _ = greedy_scores(problem)
        idx = problem.indexed()
        labels = problem.link_labels(idx.links)
        zero = {frozenset(e) for e, c in zip(labels, cost, strict=True) if c == 0.0}
        ref = reference_decision(problem, "paper")
        if not zero & {frozenset(e) for e in ref.deleted_links}:
            continue
        d = decide(problem, "greedy", candidate_order="paper")
        assert zero & {frozenset(e) for e in d.deleted_links}, seed
        assert _same(d.deleted_links, ref.deleted_links), seed
        checked += 1
    assert checked >= 5  # the scan found enough instances to mean something


CYCLE = [(0, 1), (1, 2), (2, 3), (3, 0)]


def test_a_zero_cost_cycle_loses_one_link_at_c_bar_zero() -> None:
    # side 0.5 < rho_m R = 0.6: every link costs exactly 0 = c_bar
    square = [(0.0, 0.0), (0.5, 0.0), (0.5, 0.5), (0.0, 0.5)]
    problem = point_problem(square, CYCLE, diameter_bound=3)
    cost, _ = greedy_scores(problem)
    np.testing.assert_array_equal(cost, 0.0)
    for order in ("cost", "paper"):
        for rule in ("final", "paper"):
            d = decide(problem, "greedy", candidate_order=order, budget_rule=rule)
            # the 4-cycle minus one link is a path of diameter 3; a second deletion cuts it
            assert d.deleted_links == ((0, 1),), (order, rule)
            assert d.status is Status.FEASIBLE and d.diameter_after_deletion == 3
            assert d.cost_after_deletion == 0.0
            assert _same(d.deleted_links, reference_decision(problem, order, rule).deleted_links)


def test_a_cost_equal_to_c_bar_is_a_candidate_and_none_is_above_it() -> None:
    # a 0.5 x 0.9 rectangle: the 0.5 sides cost 0, the 0.9 sides cost c_max R (1 - rho_m)
    rect = [(0.0, 0.0), (0.5, 0.0), (0.5, 0.9), (0.0, 0.9)]
    problem = point_problem(rect, CYCLE, diameter_bound=3)
    cost, _ = greedy_scores(problem)
    stretched = float(cost.max())
    np.testing.assert_allclose(cost, [0.0, 0.4, 0.0, 0.4], atol=1e-12)
    for order in ("cost", "paper"):
        at = replace(problem, parameters=replace(problem.parameters, cost_threshold=stretched))
        d = decide(at, "greedy", candidate_order=order)
        assert d.deleted_links == ((3, 0),), order  # the first stretched pair (i, j) = (0, 3)
        assert _same(d.deleted_links, reference_decision(at, order).deleted_links)
        above = float(np.nextafter(stretched, np.inf))
        over = replace(problem, parameters=replace(problem.parameters, cost_threshold=above))
        d = decide(over, "greedy", candidate_order=order)
        assert d.deleted_links == (), order  # no link reaches c_bar
        assert _same(d.deleted_links, reference_decision(over, order).deleted_links)
