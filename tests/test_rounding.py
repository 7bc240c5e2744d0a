"""Rounding of the LP answer: pruning against networkx, round_lp against its enumeration,
and the relaxation's "many" rounding against the plain rule."""

from __future__ import annotations

import time
from dataclasses import replace

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from solvers import Parameters, Problem, decide
from solvers.examples import random_problem
from solvers.methods.mip import certify, fixed_links
from solvers.methods.rounding import (
    BASIC_ROUNDING,
    ROUNDING_ORDERS,
    ROUNDING_THRESHOLDS,
    prune_keep,
    repair_keep,
    restore_keep,
    round_lp,
)
from tests.problems import nx_graph, random_graph

Case = tuple[int, NDArray[np.int64], NDArray[np.float64], int, NDArray[np.bool_]]


def _case(n: int, extra: int, slack: int, seed: int, zero_cost: bool) -> Case:
    rng = np.random.default_rng(seed)
    links = random_graph(n, extra, rng)
    cost = rng.random(len(links))
    if zero_cost:  # fixed links besides the bridges
        cost[rng.random(len(links)) < 0.15] = 0.0
    tau = nx.diameter(nx_graph(n, links)) + slack
    return n, links, cost, tau, fixed_links(n, links, cost, keep_zero_cost=True)


cases = st.builds(
    _case,
    st.integers(3, 16),
    st.integers(0, 30),
    st.integers(0, 3),
    st.integers(0, 2**32 - 1),
    st.booleans(),
)


def _meets(n: int, links: NDArray[np.int64], keep: NDArray[np.bool_], tau: int) -> bool:
    g = nx_graph(n, links[keep])
    return nx.is_connected(g) and nx.diameter(g) <= tau


@settings(max_examples=60, deadline=None)
@given(case=cases, seed=st.integers(0, 2**32 - 1))
def test_prune_keep_deletes_as_a_networkx_pass_in_priority_order(case: Case, seed: int) -> None:
    n, links, cost, tau, fixed = case
    priority = np.random.default_rng(seed).random(len(links))
    want = np.ones(len(links), dtype=bool)
    for e in sorted(np.flatnonzero(~fixed).tolist(), key=lambda k: -priority[k]):
        want[e] = False
        if not _meets(n, links, want, tau):
            want[e] = True
    start = np.ones(len(links), dtype=bool)
    got = prune_keep(n, links, cost, start, fixed, tau, priority)
    assert np.array_equal(got, want)
    assert start.all()  # the caller's mask is not changed


def _enumerate(case: Case, x: NDArray[np.float64]) -> list[tuple[float, float, str]]:
    """Every candidate of round_lp, made one by one with repair_keep and explicit weights."""
    n, links, cost, tau, fixed = case
    weights = {
        "cost": cost,
        "lp_weighted_cost": cost * (1.0 - x) + 1e-9 * cost,
        "lp_value": -x + 1e-9 * cost / max(float(cost.max()), 1e-300),
    }
    out = []
    for t in ROUNDING_THRESHOLDS:
        for order in ROUNDING_ORDERS:
            keep = repair_keep(
                n, links, cost, (x >= t) | fixed, fixed, tau, priority=weights[order]
            )
            assert keep is not None and _meets(n, links, keep, tau)
            out.append((float(cost[keep].sum()), t, order))
    return out


@settings(max_examples=40, deadline=None)
@given(case=cases, seed=st.integers(0, 2**32 - 1), spread=st.sampled_from([0.0, 0.5, 1.0]))
def test_round_lp_is_the_cheapest_of_its_candidates(case: Case, seed: int, spread: float) -> None:
    n, links, cost, tau, fixed = case
    rng = np.random.default_rng(seed)
    # LP-like answers: many values at 0 and 1, the rest spread between
    x = np.clip(rng.random(len(links)) * (1 + 2 * spread) - spread, 0.0, 1.0)
    got = round_lp(n, links, cost, x, fixed, tau)
    assert got is not None and _meets(n, links, got.keep, tau)
    assert certify(n, links, got.keep, cost, np.inf).ok(tau)
    candidates = _enumerate(case, x)
    best = min(value for value, _, _ in candidates)
    assert got.value == pytest.approx(best, rel=1e-12, abs=1e-12)
    assert got.value == pytest.approx(float(cost[got.keep].sum()), rel=1e-12, abs=1e-12)
    # the first candidate at the best value made it (ties go to the plain rule)
    first = next((t, o) for value, t, o in candidates if value <= best + 1e-12)
    assert (got.threshold, got.order) == first
    basic = round_lp(n, links, cost, x, fixed, tau, *BASIC_ROUNDING)
    assert basic is not None and got.value <= basic.value + 1e-12
    assert basic.order == "cost" and basic.threshold in BASIC_ROUNDING[0]


def test_round_lp_starts_no_candidate_past_its_deadline() -> None:
    n, links, cost, tau, fixed = _case(40, 60, 1, 3, False)
    x = np.random.default_rng(3).random(len(links))
    full = round_lp(n, links, cost, x, fixed, tau)
    assert full is not None and full.candidates == len(ROUNDING_THRESHOLDS) * 3
    past = time.perf_counter() - 1.0
    # past the deadline: the first threshold only, whose restore gives up at once ...
    assert round_lp(n, links, cost, x, fixed, tau, deadline=past) is None
    # ... or, when its rounded graph meets the bound already, one unpruned candidate
    late = round_lp(n, links, cost, np.ones(len(links)), fixed, tau, deadline=past)
    assert late is not None and late.candidates == 1 and late.keep.all()


@pytest.mark.parametrize("bound", [3, 10, 2**29 - 1, 2**29, 2**31 - 1, 2**40])
def test_a_bound_above_n_minus_1_reads_as_n_minus_1(bound: int) -> None:
    # a path whose middle link is deleted: every bound asks for it back
    links = np.array([[0, 1], [1, 2], [2, 3]])
    cost, fixed = np.ones(3), np.zeros(3, dtype=bool)
    keep = np.array([True, False, True])
    restored = restore_keep(4, links, cost, keep, fixed, bound)
    assert restored is not None and restored.all()
    rounded = round_lp(4, links, cost, keep.astype(np.float64), fixed, bound)
    assert rounded is not None and rounded.keep.all()


def _problems() -> list[tuple[str, Problem]]:
    out = []
    for n, seed in [(20, 1), (20, 3), (30, 0), (30, 2), (40, 1)]:
        problem, _ = random_problem(n, seed=seed, diameter_slack=None)
        params = Parameters(diameter_bound=8, cost_threshold=0.02)
        out.append((f"n{n}s{seed}", replace(problem, parameters=params)))
    return out


def test_many_roundings_are_never_costlier_than_the_plain_rule() -> None:
    cheaper = 0
    for name, problem in _problems():
        many = decide(problem, "relaxation")
        basic = decide(problem, "relaxation", rounding="basic")
        assert many.objective is not None and basic.objective is not None, name
        assert many.objective <= basic.objective * (1 + 1e-12), name
        # the same LP, so the same bound
        assert many.bound == pytest.approx(basic.bound, rel=1e-9), name
        cheaper += many.objective < basic.objective * (1 - 1e-9)
        for d, allowed in ((many, ROUNDING_ORDERS), (basic, ("cost",))):
            order, threshold = d.details["deletion_order"], d.details["rounding_threshold"]
            assert (order is None) == (threshold is None), name
            if order is not None:
                assert order in allowed and threshold in ROUNDING_THRESHOLDS, name
    # the point of the extra candidates: they find cheaper decisions on some of these teams
    assert cheaper >= 1


@pytest.mark.parametrize(("n", "seed"), [(53, 636), (53, 175), (54, 135)])
def test_a_budget_equal_to_the_unbudgeted_answer_is_met(n: int, seed: int) -> None:
    # the budget row changes the LP and so its roundings: on these teams every rounding of
    # the budgeted LP exceeded the cost the method finds without a budget, until the LP is
    # solved again without the row
    problem, _ = random_problem(n, seed=seed)
    free = decide(problem, "relaxation", time_limit=30)
    assert free.objective is not None
    params = replace(problem.parameters, budget=free.objective)
    tight = decide(replace(problem, parameters=params), "relaxation", time_limit=30)
    assert tight.status.name == "FEASIBLE", tight.message
    assert tight.objective is not None and tight.objective <= free.objective * (1 + 1e-12)
    assert tight.bound is not None and tight.bound <= tight.objective
    # the budgeted LP's bound is kept (the LP with the row is the tighter one)
    assert tight.bound >= free.bound * (1 - 1e-9)
    assert "without the budget row" in tight.message


def test_no_retry_when_the_bound_already_rules_the_budget_out() -> None:
    # an iteration cap stops the budgeted LP before Clarabel calls it infeasible; its bound
    # and the spanning tree's already exceed the budget, so a second LP would be wasted
    problem, _ = random_problem(40, seed=1)
    mst = decide(problem, "mst").cost_after_deletion
    params = replace(problem.parameters, budget=0.9 * mst)
    d = decide(replace(problem, parameters=params), "relaxation", lp_max_iter=10)
    assert d.status.name == "INFEASIBLE", d.message
    assert d.details["rounds"] == 1
    assert "without the budget row" not in d.message
