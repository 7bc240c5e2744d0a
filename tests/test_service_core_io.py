"""The service's fast converters against the core's own (problem_from_dict, decision_to_dict).

The service builds the core's Problem from its dict form without the core's per-point
checks, and writes decisions without dataclasses.asdict; on every dict the service makes
(pydantic model -> to_core) both must give exactly what the core's converters give.
"""

from __future__ import annotations

import copy
import math
from dataclasses import fields
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from service.core_io import decision_of, problem_of
from service.schemas import Problem as ProblemModel
from service.schemas import to_core
from service.schemas.examples import PROBLEM
from solvers import Decision, InvalidProblemError, decide
from solvers.examples import random_problem
from solvers.graph import UNREACHABLE
from solvers.interchange import decision_to_dict, problem_from_dict, problem_to_dict
from solvers.problem import Problem


def service_dict(data: dict[str, Any]) -> dict[str, Any]:
    """The dict the server hands to the core: through the request model and to_core."""
    return to_core(ProblemModel.model_validate(data))


def assert_same_problem(got: Problem, ref: Problem) -> None:
    assert got.nodes == ref.nodes
    assert got.links == ref.links
    assert got.candidate_links == ref.candidate_links
    assert got.central_node == ref.central_node
    assert got.parameters == ref.parameters
    assert len(got.regions) == len(ref.regions)
    for a, b in zip(got.regions, ref.regions, strict=True):
        assert a.centres.dtype == b.centres.dtype == np.float64
        assert a.radii.dtype == b.radii.dtype == np.float64
        np.testing.assert_array_equal(a.centres, b.centres)
        np.testing.assert_array_equal(a.radii, b.radii)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("seed", range(4))
def test_random_problems_build_alike(dim: int, seed: int) -> None:
    problem, _ = random_problem(8 + 7 * seed, seed=seed, dim=dim)
    data = service_dict(problem_to_dict(problem))
    assert_same_problem(problem_of(data), problem_from_dict(data))
    assert_same_problem(problem_of(data), problem)


coordinate = st.floats(-50, 50, allow_nan=False, allow_infinity=False)
radius = st.floats(0, 5, allow_nan=False, allow_infinity=False) | st.integers(0, 3)


@st.composite
def points(draw: st.DrawFn, with_z: bool | None) -> dict[str, Any]:
    """A point; with z, without, or (``None``) either way."""
    point: dict[str, Any] = {"x": draw(coordinate), "y": draw(coordinate)}
    if with_z or (with_z is None and draw(st.booleans())):
        point["z"] = draw(coordinate)
    return point


@st.composite
def problems(draw: st.DrawFn, mixed: bool = False) -> dict[str, Any]:
    """Chains of 1-6 nodes with ball or ball-intersection regions, planar or 3-D throughout
    (``mixed``: z on some points only)."""
    n = draw(st.integers(1, 6))
    with_z: bool | None = None if mixed else draw(st.booleans())
    nodes = draw(st.sampled_from([list(range(n)), [f"r{k}" for k in range(n)]]))
    regions = []
    for _ in range(n):
        if draw(st.booleans()):
            regions.append({"kind": "ball", "centre": draw(points(with_z)), "radius": draw(radius)})
        else:
            k = draw(st.integers(1, 3))
            balls = [{"centre": draw(points(with_z)), "radius": draw(radius)} for _ in range(k)]
            regions.append({"kind": "ball_intersection", "balls": balls})
    links = [[nodes[k], nodes[k + 1]] for k in range(n - 1)]
    extra = [[nodes[0], nodes[k]] for k in range(2, n)]
    return {
        "nodes": nodes,
        "links": links,
        "candidate_links": extra[: draw(st.integers(0, len(extra)))],
        "central_node": nodes[draw(st.integers(0, n - 1))],
        "regions": regions,
        "parameters": {"diameter_bound": draw(st.integers(1, 9)), "p": draw(st.floats(0, 1))},
    }


@given(problems())
def test_any_service_dict_builds_alike(data: dict[str, Any]) -> None:
    core = service_dict(data)
    assert_same_problem(problem_of(core), problem_from_dict(core))


@given(problems(mixed=True))
def test_a_mix_of_planar_and_3d_points_is_refused_alike_at_the_same_point(
    data: dict[str, Any],
) -> None:
    centres = [c for r in data["regions"] for c in [b["centre"] for b in r.get("balls", [r])]]
    with_z = sum("z" in c for c in centres)
    if with_z in (0, len(centres)):
        core = service_dict(data)
        assert_same_problem(problem_of(core), problem_from_dict(core))
        return
    with pytest.raises(InvalidProblemError) as by_service:
        service_dict(data)
    with pytest.raises(InvalidProblemError) as by_core:
        problem_from_dict(data)
    assert by_service.value.field == by_core.value.field
    assert by_service.value.field.endswith(".centre.z")


def test_the_example_builds_alike() -> None:
    core = service_dict(PROBLEM)
    assert_same_problem(problem_of(core), problem_from_dict(core))


def _broken(edit: str) -> dict[str, Any]:
    data = copy.deepcopy(PROBLEM)
    if edit == "unknown node":
        data["links"].append(["a", "zz"])
    elif edit == "self-loop":
        data["links"].append(["b", "b"])
    elif edit == "duplicate":
        data["links"].append(list(reversed(data["links"][0])))
    elif edit == "disconnected":
        data["links"] = data["links"][:1]
    elif edit == "central":
        data["central_node"] = "zz"
    elif edit == "duplicate node":
        data["nodes"][1] = data["nodes"][0]
    elif edit == "regions":
        data["regions"] = data["regions"][:-1]
    elif edit == "empty intersection":
        data["regions"][0] = {
            "kind": "ball_intersection",
            "balls": [
                {"centre": {"x": 0.0, "y": 0.0}, "radius": 0.1},
                {"centre": {"x": 1.0, "y": 0.0}, "radius": 0.1},
            ],
        }
    return data


@pytest.mark.parametrize(
    "edit",
    ["unknown node", "self-loop", "duplicate", "disconnected", "central", "duplicate node",
     "regions", "empty intersection"],
)  # fmt: skip
def test_the_core_rejects_both_builds_alike(edit: str) -> None:
    core = service_dict(_broken(edit))
    errors = []
    for build in (problem_of, problem_from_dict):
        with pytest.raises(InvalidProblemError) as caught:
            build(core).validate()
        errors.append((caught.value.field, str(caught.value)))
    assert errors[0] == errors[1]


def reference_dict(decision: Decision) -> dict[str, Any]:
    """The core's dict of a decision with the service's JSON rules applied."""
    out = decision_to_dict(decision)
    for key in ("diameter_before", "diameter_after_deletion", "diameter_after"):
        if out[key] >= UNREACHABLE:
            out[key] = None
    for key in ("cost_before", "cost_after_deletion", "cost_after", "objective", "bound", "gap"):
        if isinstance(out[key], float) and not math.isfinite(out[key]):
            out[key] = None
    return out


@pytest.mark.parametrize("method", ["greedy", "mst", "mst_diameter", "milp"])
@pytest.mark.parametrize("seed", range(3))
def test_decisions_convert_alike(method: str, seed: int) -> None:
    problem, _ = random_problem(12, seed=seed)
    decision = decide(problem, method)
    got = decision_of(decision)
    assert set(got) == {f.name for f in fields(Decision)}
    assert got == reference_dict(decision)


def test_unknown_numbers_and_unreachable_diameters_become_null() -> None:
    problem, _ = random_problem(8, seed=1)
    base = decide(problem, "greedy")
    odd = Decision(
        **{
            **{f.name: getattr(base, f.name) for f in fields(Decision)},
            "cost_after": math.inf,
            "gap": math.nan,
            "diameter_after": UNREACHABLE,
        }
    )
    got = decision_of(odd)
    assert got["cost_after"] is None and got["gap"] is None and got["diameter_after"] is None
    assert got == reference_dict(odd)
