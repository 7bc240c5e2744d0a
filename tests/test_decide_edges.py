"""decide() at the edges: links as the caller wrote them, disconnected and infeasible inputs,
budgets met exactly, order independence, argument errors and each method's details."""

from __future__ import annotations

import json
import math
import re
from dataclasses import replace
from pathlib import Path

import networkx as nx
import pytest

from solvers import (
    METHODS,
    InvalidProblemError,
    Limit,
    Status,
    UnknownOptionError,
    decide,
    evaluate,
)
from solvers.examples import example_problem, random_problem
from solvers.interchange import problem_to_dict
from solvers.registry import resolve_options
from tests.problems import point_problem


@pytest.mark.parametrize("method", sorted(METHODS))
def test_links_come_back_written_as_the_caller_wrote_them(method: str) -> None:
    # 12 nodes: milp proves its optimum in well under a second there (16 nodes took its whole
    # 10 s limit, so its answer depended on the machine's load)
    problem, _ = random_problem(12, seed=4, diameter_slack=2)
    flipped = replace(
        problem,
        links=[(b, a) for a, b in problem.links],
        candidate_links=[(b, a) for a, b in problem.candidate_links],
    )
    d = decide(flipped, method)
    assert d.deleted_links and set(d.deleted_links) <= set(flipped.links)
    assert set(d.added_links) <= set(flipped.candidate_links)
    same = decide(problem, method)
    assert d.status is same.status and d.limit is same.limit is Limit.NONE
    assert {frozenset(e) for e in d.deleted_links} == {frozenset(e) for e in same.deleted_links}


@pytest.mark.parametrize("method", sorted(METHODS))
def test_unvalidated_disconnected_graph_reports_no_diameter(method: str) -> None:
    # validate=False skips the connectivity check; the answer must still say "disconnected"
    # (None), never the internal hop sentinel, and never claim a feasible decision.
    problem = example_problem()
    cut = replace(problem, links=tuple(link for link in problem.links if 0 not in link))
    with pytest.raises(InvalidProblemError, match="not connected"):
        decide(cut, method)
    d = decide(cut, method, validate=False)
    assert d.diameter_before is None and d.diameter_after_deletion is None
    assert d.cost_before == d.cost_after_deletion == math.inf and not d.budget_met
    assert not d.feasible
    if method in ("greedy", "milp", "relaxation"):
        assert d.status is Status.INFEASIBLE and "disconnected" in d.message
    # an addition may reconnect node 0; the diameter with additions is then the true one
    graph = nx.Graph(list(cut.links))
    graph.remove_edges_from(d.deleted_links)
    graph.add_edges_from(d.added_links)
    graph.add_nodes_from(cut.nodes)
    connected = nx.is_connected(graph)
    assert d.diameter_after == (nx.diameter(graph) if connected else None)
    assert math.isfinite(d.cost_after) is connected


SQUARE = [(0.0, 0.0), (0.9, 0.0), (0.9, 0.9), (0.0, 0.9)]
CYCLE = [(0, 1), (1, 2), (2, 3), (3, 0)]


def test_a_budget_met_exactly_is_met_under_both_budget_rules() -> None:
    # deleting one link of the 4-cycle leaves 3 x 0.4 = 1.2000000000000002 (a float sum)
    problem = point_problem(SQUARE, CYCLE, diameter_bound=3, budget=1.2)
    for rule in ("final", "paper"):
        d = decide(problem, "greedy", budget_rule=rule)
        assert d.status is Status.FEASIBLE and d.budget_met and len(d.deleted_links) == 1


def test_budget_tolerance_is_relative_to_the_cost_scale() -> None:
    # costs 4e-10 per link against a budget of 0: the budget is missed, at any scale
    line = point_problem([(0.0, 0.0), (0.9, 0.0), (1.8, 0.0)], [(0, 1), (1, 2)], diameter_bound=2)
    for c_max in (1e-9, 1.0):
        problem = replace(line, parameters=replace(line.parameters, c_max=c_max, budget=0.0))
        for method in ("greedy", "mst", "mst_diameter"):
            d = decide(problem, method)
            assert not d.budget_met and d.status is Status.INFEASIBLE, (c_max, method)
        assert not evaluate(problem, []).feasible


def test_a_budget_below_the_cheapest_graph_is_infeasible_for_every_method() -> None:
    problem = point_problem(SQUARE, CYCLE, diameter_bound=3, budget=0.5)  # an MST costs 1.2
    for method in sorted(METHODS):
        d = decide(problem, method)
        assert d.status is Status.INFEASIBLE and "budget" in d.message, (method, d.message)


def test_deletions_do_not_depend_on_the_order_links_are_listed() -> None:
    for order in ("cost", "paper"):
        forward = decide(
            point_problem(SQUARE, CYCLE, diameter_bound=3), "greedy", candidate_order=order
        )
        backward = decide(
            point_problem(SQUARE, CYCLE[::-1], diameter_bound=3), "greedy", candidate_order=order
        )
        assert {frozenset(e) for e in forward.deleted_links} == {
            frozenset(e) for e in backward.deleted_links
        }
        assert forward.deleted_links == ((0, 1),)  # the listing's first pair (i, j) = (0, 1)


def test_a_base_graph_beyond_the_bound_is_infeasible_for_every_method() -> None:
    # Method B ignores the bound and returns its tree; it said NO_SOLUTION_FOUND here
    problem, _ = random_problem(12, seed=2)
    too_tight = replace(problem, parameters=replace(problem.parameters, diameter_bound=1))
    for method in sorted(METHODS):
        d = decide(too_tight, method)
        assert d.status is Status.INFEASIBLE, (method, d.message)
        assert "no deletion can meet the bound" in d.message
        if method != "mst":
            assert d.deleted_links == ()


def test_evaluate_and_options_refuse_bad_arguments_by_name() -> None:
    problem, _ = random_problem(8, seed=1)
    with pytest.raises(InvalidProblemError) as info:
        evaluate("x", [])  # type: ignore[arg-type]
    assert info.value.field == "problem"
    with pytest.raises(InvalidProblemError) as info:
        evaluate(problem, None)  # type: ignore[arg-type]
    assert info.value.field == "deleted_links"
    # memory grows with samples x links: a request for 10**12 tried to allocate 437 TiB
    with pytest.raises(UnknownOptionError, match="score_samples"):
        decide(problem, score_method="montecarlo", score_samples=10**12)
    with pytest.raises(UnknownOptionError, match="mip_rel_gap"):  # any answer is within 100%
        decide(problem, "milp", mip_rel_gap=2.0)


@pytest.mark.parametrize("method", sorted(METHODS))
def test_a_disconnected_base_graph_is_infeasible_for_every_method(method: str) -> None:
    # only reachable with validate=False; Method B said NO_SOLUTION_FOUND, the rest INFEASIBLE
    problem, _ = random_problem(7, seed=0)
    cut = replace(problem, links=problem.links[:3])
    graph = nx.Graph(list(cut.links))
    graph.add_nodes_from(cut.nodes)
    assert not nx.is_connected(graph)
    d = decide(cut, method, validate=False)
    assert d.status is Status.INFEASIBLE, d.message
    assert "disconnected" in d.message


def test_details_report_each_methods_own_work_as_json() -> None:
    problem, _ = random_problem(20, seed=1)
    milp = decide(problem, "milp", formulation="covering")
    assert milp.details["formulation"] == "covering"
    assert milp.details["rounds"] == milp.details["lp_rounds"] + milp.details["mip_rounds"]
    assert milp.details["cuts"] == milp.details["diameter_cuts"] + milp.details["directed_cuts"]
    relaxed = decide(problem, "relaxation")
    assert relaxed.bound is not None and relaxed.details["mst_bound"] is not None
    assert relaxed.bound >= relaxed.details["mst_bound"] - 1e-12
    assert decide(problem, "greedy").details == {}
    for d in (milp, relaxed, decide(problem, "mst_diameter")):
        assert json.loads(json.dumps(d.details, allow_nan=False)) == d.details


def test_details_name_nodes_by_their_labels_and_keep_one_key_set() -> None:
    # the sources came back as internal indices, and the relaxation's keys varied by path
    problem, _ = random_problem(12, seed=1)
    labelled = replace(
        problem,
        nodes=[f"r{i}" for i in problem.nodes],
        links=[(f"r{u}", f"r{v}") for u, v in problem.links],
        candidate_links=[(f"r{u}", f"r{v}") for u, v in problem.candidate_links],
        central_node=f"r{problem.central_node}",
    )
    for method, options in (("relaxation", {}), ("milp", {"formulation": "layered"})):
        d = decide(labelled, method, **options)
        assert d.details["sources"] and set(d.details["sources"]) <= set(labelled.nodes)
    keys = set(decide(labelled, "relaxation").details)
    wide = replace(labelled, parameters=replace(labelled.parameters, diameter_bound=1))
    loose = replace(labelled, parameters=replace(labelled.parameters, diameter_bound=11))
    assert set(decide(wide, "relaxation").details) == keys
    assert set(decide(loose, "relaxation").details) == keys


@pytest.mark.parametrize("method", ["milp", "relaxation"])
def test_finish_by_cuts_the_time_limit_to_what_scoring_left(method: str) -> None:
    # a reviewer's case over HTTP: Monte Carlo scoring took 2.6 s, then the method spent
    # its whole time_limit and the answer came after the server's hard deadline
    import time

    problem, _ = random_problem(60, seed=0)
    opts = {"time_limit": 60.0, "score_method": "montecarlo", "score_samples": 4096}
    d = decide(problem, method, finish_by=time.monotonic(), **opts)
    assert d.limit.value == "TIME", d.message
    assert d.status.value in ("FEASIBLE", "NO_SOLUTION_FOUND")
    assert d.timings.total - d.timings.scoring < 10.0  # not the 60 s asked for
    assert d.options["time_limit"] == 60.0  # the limit asked for is what the record shows
    with pytest.raises(ValueError, match="finish_by"):
        decide(problem, method, finish_by=math.nan)


def test_the_answer_says_when_finish_by_cut_the_time_limit() -> None:
    import time

    problem, _ = random_problem(20, seed=0)
    cut = decide(problem, "milp", time_limit=30.0, finish_by=time.monotonic())
    assert "time_limit cut to 0.001 s, what finish_by left of it" in cut.message
    # 30 s of the limit were spent before the call: the message says where the time went
    spent = re.search(r"\(([\d.]+) s had passed before the call, scoring took", cut.message)
    assert spent is not None and 29.0 < float(spent.group(1)) <= 30.0, cut.message
    roomy = decide(problem, "milp", time_limit=30.0, finish_by=time.monotonic() + 60.0)
    assert "finish_by" not in roomy.message
    # a caller that waited in a line says so, and the note splits the time before the call
    queued = decide(problem, "milp", time_limit=30.0, finish_by=time.monotonic(), waited=12.5)
    assert "had passed before the call, 12.5 s of it waiting for a solver slot," in queued.message
    assert "waiting" not in cut.message
    with pytest.raises(ValueError, match="waited"):
        decide(problem, "greedy", waited=-1.0)


def test_the_cli_refuses_finish_by_as_an_option(tmp_path: Path) -> None:
    import subprocess
    import sys

    path = tmp_path / "p.json"
    path.write_text(json.dumps(problem_to_dict(example_problem())), "utf-8")
    cmd = [sys.executable, "-m", "topoctl", "decide", str(path), "--method", "milp",
           "--option", "finish_by=0"]  # fmt: skip
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False)
    assert res.returncode == 2 and "option 'finish_by': not an option" in res.stderr


def test_a_bad_option_combination_is_refused_before_scoring() -> None:
    from solvers import UnknownOptionError
    from solvers.decide import resolve_options

    with pytest.raises(UnknownOptionError, match="tree mode only"):
        resolve_options("milp", {"formulation": "center"})
    assert resolve_options("milp", {"formulation": "center", "tree": True})["tree"] is True


def test_an_option_of_the_wrong_kind_shows_the_value() -> None:
    # "--option time_limit=nan" reads nan as the text 'nan' (not JSON): the message said
    # "expected float, got str", which hid why (a reviewer)
    with pytest.raises(UnknownOptionError, match=r"expected float, got str 'nan'"):
        resolve_options("milp", {"time_limit": "nan"})
    with pytest.raises(UnknownOptionError, match=r"got str 'xxxxx.*\.\.\.$"):
        resolve_options("milp", {"time_limit": "x" * 100})


def test_an_infeasible_base_graph_says_what_the_method_said_once() -> None:
    # Method B's answer read "... > diameter_bound 3 (the method said: ... (the method said:
    # minimum spanning tree; ...))": the base graph's explanation supersedes the first check
    problem = example_problem()
    tight = replace(problem, parameters=replace(problem.parameters, diameter_bound=3))
    d = decide(tight, "mst")
    assert d.status.value == "INFEASIBLE", d.message
    assert d.message.count("the method said") == 1, d.message
    assert "the diameter bound is not enforced" in d.message
    assert d.objective is None and d.gap is None


def test_no_solution_has_no_objective_and_no_gap() -> None:
    # a NO_SOLUTION_FOUND carried its returned graph's cost as objective and a gap of 0.00%
    problem = example_problem()
    tree = decide(problem, "mst").cost_after_deletion  # a minimum spanning tree's cost
    # a bound of 5 costs 3.08 here (milp, 20 s); a budget just above the tree's cost is out
    # of the greedy's reach, and it cannot prove that no graph fits
    par = replace(problem.parameters, diameter_bound=5, budget=tree + 0.01)
    d = decide(replace(problem, parameters=par), "greedy")
    assert d.status.value == "NO_SOLUTION_FOUND", d.message
    assert d.objective is None and d.gap is None
    assert math.isfinite(d.cost_after_deletion) and not d.budget_met
