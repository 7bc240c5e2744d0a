"""The layered formulations against brute force and networkx (the relaxation method is in
tests/test_relaxation.py)."""

from __future__ import annotations

import cvxpy as cp
import networkx as nx
import numpy as np
import pytest
from numpy.typing import NDArray

from solvers import Status
from solvers.examples import random_problem
from solvers.graph import hop_distances
from solvers.methods.layered import build_layered, source_sizes
from solvers.methods.layered_solve import initial_sources, solve_layered
from solvers.methods.mip import fixed_links
from solvers.methods.relaxation import lagrangian_bound
from solvers.methods.rounding import repair_keep
from tests.problems import Table, brute_force, feasibility_table, nx_graph, random_graph

VARIANTS = [(True, True), (True, False), (False, True), (False, False)]  # aggregated, strict


def max_ecc(n: int, links: NDArray[np.int64], sources: NDArray[np.int64]) -> float:
    g = nx_graph(n, links)
    if not nx.is_connected(g):
        return np.inf
    ecc = nx.eccentricity(g)
    return max(ecc[int(s)] for s in sources)


def feasible_with_x(model: object, mask: NDArray[np.bool_]) -> bool:
    """Whether the model has a solution with x fixed to ``mask`` (an LP in y, f)."""
    prob = model.problem  # type: ignore[attr-defined]
    fixed = cp.Problem(cp.Minimize(0), [*prob.constraints, model.x <= mask])  # type: ignore[attr-defined]
    fixed.solve(solver=cp.HIGHS, threads=1, output_flag=False)
    assert fixed.status in (cp.OPTIMAL, cp.INFEASIBLE), fixed.status
    return bool(fixed.status == cp.OPTIMAL)


@pytest.mark.parametrize(("aggregated", "strict"), VARIANTS)
def test_continuous_y_exact_for_binary_x(aggregated: bool, strict: bool) -> None:
    rng = np.random.default_rng(11)
    for trial in range(4):
        n = int(rng.integers(4, 9))
        links = random_graph(n, int(rng.integers(1, 6)), rng)
        m = len(links)
        tau = nx.diameter(nx_graph(n, links)) + int(rng.integers(0, 3))
        for sources in (np.arange(n), rng.choice(n, size=2, replace=False)):
            masks = rng.random((12, m)) < 0.7
            masks[0] = True
            for mask in masks:
                model = build_layered(
                    n,
                    links,
                    np.ones(m),
                    tau,
                    sources,
                    mask,
                    np.inf,
                    aggregated=aggregated,
                    integer=False,
                    strict=strict,
                )
                expected = max_ecc(n, links[mask], sources) <= tau
                assert feasible_with_x(model, mask) == expected, (trial, mask.tolist())


@pytest.fixture(scope="module")
def small_instances() -> list[tuple[int, NDArray[np.int64], int, Table]]:
    rng = np.random.default_rng(5)
    out = []
    for n in (5, 6, 7, 8):
        links = random_graph(n, 12 - (n - 1), rng)
        tau = nx.diameter(nx_graph(n, links)) + int(rng.integers(0, 2))
        out.append((n, links, tau, feasibility_table(n, links, tau)))
    return out


@pytest.mark.parametrize(("aggregated", "strict"), VARIANTS)
def test_solve_layered_matches_brute_force(
    small_instances: list[tuple[int, NDArray[np.int64], int, Table]],
    aggregated: bool,
    strict: bool,
) -> None:
    rng = np.random.default_rng(int(aggregated) + 2 * int(strict))
    for n, links, tau, table in small_instances:
        m = len(links)
        cost = np.round(rng.random(m), 3)
        cost[rng.random(m) < 0.15] = 0.0
        cheapest = brute_force(table, cost, np.inf, "cost", False)
        assert cheapest is not None
        cases = [
            ("cost", False, np.inf),
            ("cost", True, np.inf),
            ("keep_most", False, 0.5 * (cheapest + float(cost.sum()))),
            ("cost", False, cheapest - 1e-3),  # budget-infeasible
        ]
        for objective, tree, budget in cases:
            want = brute_force(table, cost, budget, objective, tree)
            fixed = fixed_links(n, links, cost, keep_zero_cost=not tree)
            r = solve_layered(
                n,
                links,
                cost,
                tau,
                fixed,
                budget,
                objective,
                tree,
                aggregated,
                time_limit=30.0,
                strict=strict,
            )
            if want is None:
                assert r.status is Status.INFEASIBLE and r.keep is None
                continue
            assert r.status is Status.OPTIMAL, r.message
            assert r.keep is not None and r.objective is not None
            assert r.objective == pytest.approx(want, abs=1e-9)
            kept = nx_graph(n, links[r.keep])
            assert nx.is_connected(kept) and nx.diameter(kept) <= tau
            assert float(cost[r.keep].sum()) <= budget + 1e-9
            assert not tree or int(r.keep.sum()) == n - 1
            assert r.bound is not None and r.bound <= r.objective + 1e-9


def test_solve_layered_infeasible_base_and_time_limit() -> None:
    rng = np.random.default_rng(3)
    links = random_graph(8, 2, rng)
    tau = nx.diameter(nx_graph(8, links)) - 1
    r = solve_layered(8, links, np.ones(len(links)), tau, np.zeros(len(links), bool), np.inf)
    assert r.status is Status.INFEASIBLE and "diameter" in r.message
    _, team = random_problem(50, 1, diameter_slack=None)
    cost = np.random.default_rng(0).random(len(team.links))
    fixed = fixed_links(50, team.links, cost, keep_zero_cost=True)
    r = solve_layered(50, team.links, cost, 8, fixed, np.inf, time_limit=1.0)
    assert r.status in (Status.OPTIMAL, Status.FEASIBLE, Status.NO_SOLUTION_FOUND)
    if r.keep is not None:
        kept = nx_graph(50, team.links[r.keep])
        assert nx.is_connected(kept) and nx.diameter(kept) <= 8


def test_source_sizes_and_lagrangian_bound() -> None:
    rng = np.random.default_rng(8)
    for _ in range(3):
        n = 9
        links = random_graph(n, 6, rng)
        m = len(links)
        cost = rng.random(m)
        tau = nx.diameter(nx_graph(n, links)) + 1
        sources = initial_sources(n, hop_distances(n, links))
        for aggregated, strict in VARIANTS:
            model = build_layered(
                n,
                links,
                cost,
                tau,
                sources,
                np.zeros(m, bool),
                0.9 * cost.sum(),
                aggregated=aggregated,
                integer=False,
                strict=strict,
            )
            size = source_sizes(links, tau, hop_distances(n, links, np.sort(sources)), strict)
            assert int(size.sum()) == model.n_y + model.n_f
            model.problem.solve(solver=cp.CLARABEL)
            bound = lagrangian_bound(model)
            assert bound is not None
            assert model.problem.value - 1e-5 <= bound <= model.problem.value + 1e-9


def test_repair_keep_meets_the_bound() -> None:
    rng = np.random.default_rng(4)
    for _ in range(20):
        n = int(rng.integers(5, 25))
        links = random_graph(n, int(rng.integers(0, 2 * n)), rng)
        tau = nx.diameter(nx_graph(n, links)) + int(rng.integers(0, 3))
        cost = rng.random(len(links))
        fixed = fixed_links(n, links, cost, keep_zero_cost=True)
        keep = repair_keep(n, links, cost, rng.random(len(links)) < 0.3, fixed, tau)
        assert keep is not None and keep[fixed].all()
        kept = nx_graph(n, links[keep])
        assert nx.is_connected(kept) and nx.diameter(kept) <= tau
        for e in np.flatnonzero(keep & ~fixed):  # greedy deletion left it minimal
            g = nx_graph(n, links[keep & (np.arange(len(links)) != e)])
            assert not nx.is_connected(g) or nx.diameter(g) > tau
