"""The relaxation method: its bound brackets the optimum, its repair, its time limits."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import textwrap
import time
from dataclasses import replace

import networkx as nx
import numpy as np
import pytest
from numpy.typing import NDArray

from solvers import METHODS, Limit, Problem, Status, decide
from solvers.decide import COMMON_OPTIONS
from solvers.examples import random_problem
from solvers.methods.mip import fixed_links
from solvers.methods.mst import spanning_tree_mask
from solvers.methods.rounding import repair_keep
from solvers.scores import link_scores
from tests.live_server import ROOT
from tests.problems import brute_force, feasibility_table, nx_graph, random_graph


def base_costs(problem: Problem) -> NDArray[np.float64]:
    """The estimated base-link costs exactly as decide() scores them (default options)."""
    idx = problem.indexed()
    par = idx.parameters
    pairs = np.concatenate([idx.links, idx.candidate_links])
    opts = {k: COMMON_OPTIONS[k].default for k in ("reading", "score_samples", "seed")}
    scores = link_scores(
        idx.regions,
        pairs,
        par.communication_radius,
        par.rho_m,
        par.alpha,
        par.c_max,
        reading=opts["reading"],
        method=COMMON_OPTIONS["score_method"].default,
        samples=opts["score_samples"],
        seed=opts["seed"],
    )
    return np.asarray(scores.estimated_cost[: len(idx.links)])


def check_decision(problem: Problem, d: object) -> nx.Graph:
    deleted = {frozenset(e) for e in d.deleted_links}  # type: ignore[attr-defined]
    kept = [e for e in problem.links if frozenset(e) not in deleted]
    g = nx.Graph()
    g.add_nodes_from(problem.nodes)
    g.add_edges_from(kept)
    assert nx.is_connected(g)
    assert nx.diameter(g) <= problem.parameters.diameter_bound
    return g


@pytest.mark.parametrize("seed", range(4))
def test_relaxation_brackets_the_brute_force_optimum(seed: int) -> None:
    problem, _ = random_problem(8, seed, diameter_slack=1, base_degree=3.0)
    costs = base_costs(problem)
    idx = problem.indexed()
    tau = problem.parameters.diameter_bound
    want = brute_force(feasibility_table(8, idx.links, tau), costs, np.inf, "cost", False)
    assert want is not None
    for aggregated in (True, False):
        bounds = []
        for kkt_solver in ("faer", "qdldl"):
            d = decide(problem, "relaxation", aggregated=aggregated, kkt_solver=kkt_solver)
            assert d.cost_before == pytest.approx(float(costs.sum()), abs=1e-9)
            assert d.status in (Status.FEASIBLE, Status.OPTIMAL)
            check_decision(problem, d)
            assert d.bound is not None and d.objective is not None
            assert d.bound <= want + 1e-9 <= d.objective + 2e-9
            assert d.objective == pytest.approx(d.cost_after_deletion, abs=1e-9)
            bounds.append(d.bound)
        # the factorisation changes the arithmetic, not the LP
        assert bounds[0] == pytest.approx(bounds[1], rel=1e-4, abs=1e-6)


@pytest.mark.parametrize(("n", "seed"), [(15, 0), (20, 1), (25, 2), (30, 3)])
def test_relaxation_bound_below_greedy_and_decision_valid(n: int, seed: int) -> None:
    problem, _ = random_problem(n, seed, diameter_slack=2)
    d = decide(problem, "relaxation", time_limit=20.0)
    g = decide(problem, "greedy")
    assert d.feasible and g.feasible
    check_decision(problem, d)
    assert d.bound is not None and d.objective is not None
    assert d.bound <= d.objective + 1e-9
    assert d.bound <= g.cost_after_deletion + 1e-9
    if "milp" in METHODS:  # the exact method, when registered beside this one
        # n = 15 and 20 are proven in 0.5 and 9-10 s here; the larger two are not in 30 s
        # either (they spent it all for no check): a lower bound lies below any decision
        exact = decide(problem, "milp", time_limit=30.0 if n <= 20 else 3.0)
        assert exact.feasible
        assert d.bound <= exact.cost_after_deletion + 1e-9
        if exact.status is Status.OPTIMAL:
            assert exact.cost_after_deletion <= d.objective + 2e-9


def test_relaxation_infeasible_inputs() -> None:
    problem, _ = random_problem(12, 0, diameter_slack=0)
    par = problem.parameters
    tight = replace(problem, parameters=replace(par, diameter_bound=par.diameter_bound - 1))
    d = decide(tight, "relaxation")
    assert d.status is Status.INFEASIBLE and not d.deleted_links
    poor = replace(problem, parameters=replace(par, budget=1e-6))
    d = decide(poor, "relaxation")
    assert d.status in (Status.INFEASIBLE, Status.NO_SOLUTION_FOUND)
    assert not d.feasible


def test_relaxation_bound_above_the_budget_is_infeasible() -> None:
    # a tight budget under diameter_bound 1 (every pair must stay linked): Clarabel proves
    # the LP infeasible (a bound above the budget from a stopped LP: test_relaxation_bounds)
    problem, _ = random_problem(4, seed=3, diameter_slack=None, base_degree=3, comm_degree=3)
    cheapest = decide(
        replace(problem, parameters=replace(problem.parameters, diameter_bound=1)), "milp"
    )
    assert cheapest.status is Status.OPTIMAL and cheapest.objective is not None
    par = replace(problem.parameters, diameter_bound=1, budget=cheapest.objective - 1e-4)
    tight = replace(problem, parameters=par)
    assert decide(tight, "milp").status is Status.INFEASIBLE
    d = decide(tight, "relaxation")
    assert d.status is Status.INFEASIBLE and "budget" in d.message
    assert d.bound is None and not d.deleted_links and d.limit is Limit.NONE


@pytest.mark.parametrize("method", ["relaxation", "milp"])
def test_a_spanning_tree_that_meets_the_bound_is_optimal_without_a_model(method: str) -> None:
    # a long path with a bound it meets: every link is a bridge, the answer is the graph
    # itself; a model with n - 1 hop layers would not fit in the time limit
    from solvers import Parameters
    from solvers.geometry import Region

    n = 600
    problem = Problem(
        nodes=list(range(n)),
        links=[(i, i + 1) for i in range(n - 1)],
        candidate_links=[],
        central_node=n // 2,
        regions=[Region.ball([0.5 * i, 0.0, 0.0], 0.01) for i in range(n)],
        parameters=Parameters(diameter_bound=n - 1),
    )
    d = decide(problem, method, time_limit=2.0)
    assert d.status is Status.OPTIMAL and d.deleted_links == ()
    assert d.gap == 0.0 and "minimum spanning tree meets the diameter bound" in d.message


def test_relaxation_does_not_start_an_lp_it_cannot_finish_in_time() -> None:
    # the all-sources LP at N = 100 spends seconds in Clarabel's set-up and initial point,
    # neither interruptible: with 0.3 s it must not be started, and the answer is the
    # repaired spanning tree, certified, with the time limit named
    problem, _ = random_problem(100, seed=0)
    t = time.perf_counter()
    d = decide(problem, "relaxation", lp_sources="all", time_limit=0.3)
    wall = time.perf_counter() - t
    assert d.status is Status.FEASIBLE and d.limit is Limit.TIME, d.message
    assert "was not built" in d.message  # estimated from its size before compiling it
    assert d.diameter_after_deletion is not None
    assert d.diameter_after_deletion <= problem.parameters.diameter_bound
    assert d.bound is not None and d.objective is not None and d.bound <= d.objective
    # it used to take 4-5 s (set-up and initial point ran past the limit), then 1.5-1.9 s
    # (the model was compiled before being refused)
    assert wall < 0.3 + 1.0


@pytest.mark.parametrize("method", ["relaxation", "milp"])
def test_a_processs_first_call_does_not_spend_its_limit_importing_cvxpy(method: str) -> None:
    # import solvers leaves CVXPY unloaded (about 1 s); the first relaxation call in a process
    # used to import it after its clock had started, so the deadline had passed before the
    # first LP round was considered (no "was not built" in its message) and milp's first
    # call had spent its time limit before HiGHS started
    script = textwrap.dedent(
        f"""
        import sys
        from solvers import decide
        from solvers.examples import random_problem

        assert "cvxpy" not in sys.modules
        problem, _ = random_problem(100, seed=0)
        kw = {{"lp_sources": "all"}} if "{method}" == "relaxation" else {{}}
        d = decide(problem, "{method}", time_limit=0.3, **kw)
        print(d.status.name, d.limit.name if d.limit else None, d.timings.solve, d.message)
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True, cwd=ROOT
    ).stdout
    status, limit, solve, message = out.split(" ", 3)
    assert (status, limit) == ("FEASIBLE", "TIME"), out
    if method == "relaxation":
        assert "was not built" in message, out
    else:
        assert float(solve) > 0.05, out  # HiGHS got its time; it had 0.004 s on a first call


def test_a_first_call_on_a_machine_does_not_spend_its_limit_compiling(
    tmp_path: pathlib.Path,
) -> None:
    # with numba's cache empty (a new machine or deployment), the first relaxation call
    # compiled the decremental kernels of its repairs after its clock had started: about
    # 11 s, past its 10 s limit, and no LP round was started. They are loaded before the
    # clock now, so the LP starts and the method's own time stays small.
    script = textwrap.dedent(
        """
        from solvers import decide
        from solvers.examples import random_problem

        problem, _ = random_problem(8, 0, diameter_slack=1, base_degree=3.0)
        d = decide(problem, "relaxation", time_limit=5.0)
        print(d.status.name, d.limit.name, d.details["rounds"], d.timings.solve)
        """
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True, cwd=ROOT,
        env=env,
    ).stdout  # fmt: skip
    status, limit, rounds, solve = out.split()
    assert any(tmp_path.rglob("*.nbc")), "numba wrote no cache: the test did not compile"
    assert limit == "NONE" and int(rounds) >= 1, out
    assert status in ("FEASIBLE", "OPTIMAL") and float(solve) < 5.0, out


def reference_repair(
    n: int,
    links: NDArray[np.int64],
    cost: NDArray[np.float64],
    keep: NDArray[np.bool_],
    fixed: NDArray[np.bool_],
    tau: int,
    max_pairs: int = 256,
) -> NDArray[np.bool_] | None:
    """The add-back rule of repair_keep with a fresh BFS (networkx) after every addition."""
    keep = keep | fixed
    eps = 1e-6 + 1e-3 * float(np.mean(cost))
    while True:
        lengths = dict(nx.all_pairs_shortest_path_length(nx_graph(n, links[keep])))
        dist = np.full((n, n), n, dtype=np.int64)
        for i, row in lengths.items():
            for j, d in row.items():
                dist[i, j] = min(d, n)
        pi, pj = np.nonzero(np.triu(dist > tau, 1))
        if pi.size == 0:
            return keep
        cand = np.flatnonzero(~keep)
        if pi.size > max_pairs:
            pick = np.linspace(0, pi.size - 1, max_pairs).astype(np.int64)
            pi, pj = pi[pick], pj[pick]
        a, b = links[cand, 0], links[cand, 1]
        via = np.minimum(dist[pi][:, a] + dist[pj][:, b], dist[pi][:, b] + dist[pj][:, a]) + 1
        gain = np.maximum(dist[pi, pj][:, None] - via, 0).sum(axis=0)
        if gain.max() <= 0:
            return None  # the all-links restore, not reached by the masks below
        keep[cand[int(np.argmax(gain / (cost[cand] + eps)))]] = True


def test_repair_keep_adds_back_as_with_a_fresh_bfs_each_time() -> None:
    # the incremental distance update must pick the same links as recomputing every time
    rng = np.random.default_rng(8)
    for _ in range(12):
        n = int(rng.integers(8, 40))
        links = random_graph(n, int(rng.integers(n // 2, 2 * n)), rng)
        tau = nx.diameter(nx_graph(n, links)) + int(rng.integers(0, 2))
        cost = rng.random(len(links))
        fixed = fixed_links(n, links, cost, keep_zero_cost=True)
        # a spanning tree plus random links: connected, so some link shortens every pair
        start = spanning_tree_mask(n, links, cost) | (rng.random(len(links)) < 0.2)
        want = reference_repair(n, links, cost, start.copy(), fixed, tau, max_pairs=16)
        assert want is not None
        # repair_keep adds back, then prunes; started from the reference's added-back graph
        # (which meets the bound) it only prunes: equal answers mean equal additions
        got = repair_keep(n, links, cost, start.copy(), fixed, tau, max_pairs=16)
        again = repair_keep(n, links, cost, want, fixed, tau, max_pairs=16)
        assert got is not None and again is not None and np.array_equal(got, again)


def test_repair_keep_stops_at_its_deadline() -> None:
    rng = np.random.default_rng(5)
    n = 30
    links = random_graph(n, 40, rng)
    tau = nx.diameter(nx_graph(n, links))
    cost = rng.random(len(links))
    fixed = fixed_links(n, links, cost, keep_zero_cost=True)
    past = time.perf_counter() - 1.0
    # an unfinished repair is abandoned ...
    assert repair_keep(n, links, cost, fixed.copy(), fixed, tau, deadline=past) is None
    # ... and a graph that already meets the bound is returned unpruned (it is certified)
    everything = np.ones(len(links), dtype=bool)
    assert repair_keep(n, links, cost, everything, fixed, tau, deadline=past).all()
    # a deadline that is not reached changes nothing
    later = time.perf_counter() + 600.0
    for start in (fixed.copy(), everything):
        with_deadline = repair_keep(n, links, cost, start.copy(), fixed, tau, deadline=later)
        assert np.array_equal(with_deadline, repair_keep(n, links, cost, start.copy(), fixed, tau))


@pytest.mark.parametrize(("n", "time_limit"), [(600, 1.0), (300, 2.5)])
def test_relaxation_on_a_large_team_answers_within_its_time_limit(
    n: int, time_limit: float
) -> None:
    # N = 500 with a 2 s limit used to take 6-10 s (the repairs of the rounded LP answers
    # and of the spanning tree ignored the clock, each re-running all-pairs BFS per added
    # link); now every phase looks at the clock, and the answer is still certified
    problem, _ = random_problem(n, seed=2)
    costs = base_costs(problem)
    t = time.perf_counter()
    d = decide(problem, "relaxation", time_limit=time_limit)
    wall = time.perf_counter() - t
    assert d.status in (Status.FEASIBLE, Status.OPTIMAL), d.message
    if n == 600:  # Clarabel needs several seconds on this LP: the limit must stop it
        assert d.limit is Limit.TIME, d.message
    g = check_decision(problem, d)
    kept_cost = sum(
        costs[k]
        for k, e in enumerate(problem.indexed().links.tolist())
        if g.has_edge(*(problem.nodes[i] for i in e))
    )
    assert d.budget_met and kept_cost <= problem.parameters.budget
    assert d.objective == pytest.approx(kept_cost, rel=1e-9)
    assert d.bound is not None and d.bound <= d.objective + 1e-9
    assert wall < time_limit + 3.0  # it used to take 6-10 s; generous for a loaded machine
