"""Validation of problems and parameters: each defect gets an error naming its field."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from solvers import InvalidProblemError, Parameters, Problem, Region, decide


def line_problem(**changes: object) -> Problem:
    regions = [Region.ball([0.7 * k, 0.0, 0.0], 0.05) for k in range(4)]
    base = {
        "nodes": [0, 1, 2, 3],
        "links": [(0, 1), (1, 2), (2, 3)],
        "candidate_links": [(0, 2)],
        "central_node": 1,
        "regions": regions,
        "parameters": Parameters(),
    }
    base.update(changes)
    return Problem(**base)  # type: ignore[arg-type]


def field_of(problem: Problem) -> str:
    with pytest.raises(InvalidProblemError) as info:
        problem.validate()
    return info.value.field


def test_valid_problem_passes_and_indexes() -> None:
    pb = line_problem()
    pb.validate()
    idx = pb.indexed()
    assert idx.n == 4
    assert idx.links.tolist() == [[0, 1], [1, 2], [2, 3]]
    assert idx.candidate_links.tolist() == [[0, 2]]
    assert idx.central_node == 1


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"links": [(0, 1), (1, 9), (2, 3)]}, "links[1]"),
        ({"links": [(0, 1), (1, 1), (2, 3)]}, "links[1]"),
        ({"links": [(0, 1), (1, 2), (2, 1), (2, 3)]}, "links[2]"),
        ({"candidate_links": [(0, 7)]}, "candidate_links[0]"),
        ({"links": [(0, 1), (2, 3)]}, "links"),
        ({"central_node": 42}, "central_node"),
        ({"nodes": [0, 1, 1, 3]}, "nodes[2]"),
    ],
)
def test_graph_defects_name_their_field(changes: dict[str, object], field: str) -> None:
    assert field_of(line_problem(**changes)) == field


def test_region_defects_name_their_field() -> None:
    regions = [Region.ball([0.7 * k, 0.0, 0.0], 0.05) for k in range(4)]
    bad = [*regions[:2], Region.ball([math.nan, 0.0, 0.0], 0.1), regions[3]]
    assert field_of(line_problem(regions=bad)) == "regions[2].centres"
    bad = [*regions[:3], Region.ball([2.1, 0.0, 0.0], -0.1)]
    assert field_of(line_problem(regions=bad)) == "regions[3].radii"
    empty = Region(np.array([[0.0, 0, 0], [1.0, 0, 0]]), np.array([0.3, 0.3]))
    assert field_of(line_problem(regions=[empty, *regions[1:]])) == "regions[0]"
    flat = Region.ball([0.0, 0.0], 0.1)
    assert field_of(line_problem(regions=[*regions[:3], flat])) == "regions[3]"
    assert field_of(line_problem(regions=regions[:3])) == "regions"


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("rho_m", 0.0),
        ("rho_m", 1.0),
        ("alpha", 1.5),
        ("p", -0.1),
        ("communication_radius", 0.0),
        ("c_max", -1.0),
        ("diameter_bound", 0),
        ("diameter_bound", 2.5),
        ("c_max", 1e308),  # a sum of two link costs overflows
        ("budget", -1.0),
        ("budget_margin", math.nan),
        ("cost_threshold", math.inf),
    ],
)
def test_parameters_out_of_range(name: str, value: float) -> None:
    par = replace(Parameters(), **{name: value})  # type: ignore[arg-type]
    assert field_of(line_problem(parameters=par)) == f"parameters.{name}"


def test_error_message_says_what_is_wrong() -> None:
    with pytest.raises(InvalidProblemError, match=r"parameters.rho_m: must lie in \(0, 1\)"):
        replace(Parameters(), rho_m=1.2).validate()
    with pytest.raises(InvalidProblemError, match="unknown node 9"):
        line_problem(links=[(0, 9)]).validate()


def test_candidate_that_is_a_base_link_is_no_candidate() -> None:
    pb = line_problem(candidate_links=[(1, 0), (0, 3)])
    pb.validate()
    assert pb.indexed().candidate_links.tolist() == [[0, 3]]


def test_string_labels_round_trip() -> None:
    regions = {name: Region.ball([0.5 * k, 0.0, 0.0], 0.01) for k, name in enumerate("abc")}
    pb = Problem(
        ["a", "b", "c"], [("a", "b"), ("c", "b")], [("a", "c")], "b", list(regions.values())
    )
    pb.validate()
    assert pb.link_labels(pb.indexed().links) == [("a", "b"), ("b", "c")]
    assert pb.bridge_links() == [("a", "b"), ("b", "c")]


@pytest.mark.parametrize(
    "changes",
    [
        {"c_max": 1e308, "communication_radius": 1e12},  # overflows to inf
        {"c_max": 1e-300, "communication_radius": 1e-300},  # underflows to 0
    ],
)
def test_largest_link_cost_must_be_a_positive_finite_number(changes: dict[str, float]) -> None:
    par = replace(Parameters(), **changes)  # each value is in range on its own
    with pytest.raises(InvalidProblemError, match="largest link cost") as err:
        par.validate()
    assert err.value.field == "parameters.c_max"
    assert Parameters().max_link_cost == pytest.approx(1.0 * 1.0 * (1 - 0.6))


def test_lengths_whose_squares_overflow_are_rejected() -> None:
    problem = line_problem()
    huge = [Region.ball([1e151, 0.0, 0.0], 0.05), *problem.regions[1:]]
    assert field_of(replace(problem, regions=huge)) == "regions[0]"
    wide = replace(problem.parameters, communication_radius=1e151)
    assert field_of(line_problem(parameters=wide)) == "parameters.communication_radius"


@pytest.mark.parametrize(("reach", "x"), [(1e-160, 0.5), (1e-150, 1e5), (1e-10, 1e145)])
def test_a_radius_too_small_for_the_regions_is_rejected_before_scoring(
    reach: float, x: float
) -> None:
    # scores are computed in units of R: these passed validation, then overflowed in
    # scoring with an error naming an internal argument ("delta")
    regions = [Region.ball([0.0, 0.0, 0.0], 0.0), Region.ball([x, 0.0, 0.0], 0.0)]
    problem = Problem(
        nodes=[0, 1],
        links=[(0, 1)],
        candidate_links=[],
        central_node=0,
        regions=regions,
        parameters=Parameters(communication_radius=reach),
    )
    assert field_of(problem) == "parameters.communication_radius"
    assert math.isfinite(decide(replace(problem, regions=regions[:1] * 2), "greedy").cost_after)


def test_malformed_inputs_are_errors_naming_the_field_not_bare_exceptions() -> None:
    # each was a TypeError / AttributeError / OverflowError, or passed validation
    line_1d = [Region.ball([0.7 * k], 0.05) for k in range(4)]
    assert field_of(line_problem(regions=line_1d)) == "regions[0].centres"
    with pytest.raises(InvalidProblemError) as info:
        line_problem(links=[5, (1, 2)])
    assert info.value.field == "links[0]"
    assert field_of(line_problem(regions=["x"] * 4)) == "regions[0]"
    assert field_of(line_problem(parameters={"p": 0.1})) == "parameters"
    with pytest.raises(InvalidProblemError, match=r"parameters\.c_max"):
        Parameters(c_max=10**400).validate()


def test_numpy_scalars_are_numbers() -> None:
    par = Parameters(diameter_bound=np.int64(3), rho_m=np.float64(0.5))  # type: ignore[arg-type]
    par.validate()
    assert type(par.diameter_bound) is int and par.diameter_bound == 3
    assert type(par.rho_m) is float and par.rho_m == 0.5


def test_the_dict_form_refuses_parameters_that_are_not_an_object_and_takes_numpy_labels() -> None:
    import json

    from solvers.interchange import problem_from_dict, problem_to_dict

    data = problem_to_dict(line_problem())
    for bad in ([], 0, "", False):  # were silently the defaults
        with pytest.raises(InvalidProblemError) as info:
            problem_from_dict({**data, "parameters": bad})
        assert info.value.field == "parameters"
    assert problem_from_dict({**data, "parameters": None}).parameters == Parameters()
    labels = [np.int64(k) for k in range(4)]
    pb = line_problem(
        nodes=labels,
        links=[(labels[0], labels[1]), (labels[1], labels[2]), (labels[2], labels[3])],
        candidate_links=[(labels[0], labels[2])],
        central_node=labels[1],
    )
    text = json.dumps(problem_to_dict(pb), allow_nan=False)  # was a TypeError
    assert problem_from_dict(json.loads(text)).nodes == (0, 1, 2, 3)


def test_the_example_generator_refuses_teams_it_cannot_build_naming_the_argument() -> None:
    # they raised IndexError (n = 0) and RuntimeError (a degree too low to connect)
    from solvers.examples import random_team

    with pytest.raises(InvalidProblemError, match=r"^n: "):
        random_team(0)
    with pytest.raises(InvalidProblemError, match=r"^comm_degree: "):
        random_team(30, comm_degree=0.5, max_tries=5)
