"""Fast conversions between the service's dict form of a problem and the core's objects.

The service turns a validated request into the core's dict form once (see
:func:`service.schemas.to_core`); both the server (to run the core's validation) and the
worker (to solve) then need the core's :class:`~solvers.Problem`, and the worker sends the
:class:`~solvers.Decision` back as a dict. The core's own converters
(:func:`solvers.interchange.problem_from_dict`, :func:`~solvers.interchange.decision_to_dict`)
are written for untrusted input and generic use: they check every point's type and deep-copy
the decision through :func:`dataclasses.asdict`. Here the input is trusted (pydantic has
checked types, finiteness and shapes, the core's ``validate`` checks the rest), so the same
objects are built directly: 65 us instead of 140 us for a problem of 20 nodes, and 5 us
instead of 120 us for its decision (medians on the 2-core machine). Tests hold both to the
core's converters (tests/test_service_core_io.py).

Examples
--------
>>> from service.schemas.examples import PROBLEM
>>> problem = problem_of(PROBLEM)
>>> problem.validate()
>>> problem.nodes, problem.regions[0].dim
(('a', 'b', 'c', 'd'), 2)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from solvers import Decision, Problem
from solvers.geometry import Region
from solvers.graph import UNREACHABLE
from solvers.interchange import parameters_from_dict

__all__ = ["decision_of", "problem_of"]


def _centre(region: Mapping[str, Any]) -> Mapping[str, Any]:
    """The first centre of a region in dict form (empty when it has none)."""
    if region.get("kind") == "ball_intersection":
        balls: Sequence[Mapping[str, Any]] = region.get("balls") or ({},)
        return balls[0].get("centre") or {}
    return region.get("centre") or {}


def _coords(point: Mapping[str, Any], dim: int) -> list[float]:
    if dim == 3:
        return [point["x"], point["y"], point.get("z", 0.0)]
    return [point["x"], point["y"]]


def problem_of(data: Mapping[str, Any]) -> Problem:
    """The core's problem from the service's (already checked) dict form, not validated.

    Equal to :func:`solvers.interchange.problem_from_dict` on the dicts the service makes
    (and on the core's own :func:`~solvers.interchange.problem_to_dict`): the dimension is
    read from the first region, since :func:`~service.schemas.problem.to_core` gives every
    centre of a 3-D team its ``z``; a null budget is no budget.
    """
    regions_in: Sequence[Mapping[str, Any]] = data["regions"]
    dim = 3 if regions_in and "z" in _centre(regions_in[0]) else 2
    regions = []
    for region in regions_in:
        if region["kind"] == "ball":
            centres = [_coords(region["centre"], dim)]
            radii = [region["radius"]]
        else:
            balls = region["balls"]
            centres = [_coords(b["centre"], dim) for b in balls]
            radii = [b["radius"] for b in balls]
        regions.append(
            Region(np.array(centres, dtype=np.float64), np.array(radii, dtype=np.float64))
        )
    return Problem(
        nodes=data["nodes"],
        links=data["links"],
        candidate_links=data.get("candidate_links", ()),
        central_node=data["central_node"],
        regions=regions,
        parameters=parameters_from_dict(data.get("parameters") or {}),
    )


def _number(value: Any) -> Any:
    """A float that JSON can carry, or None (infinite costs and NaN gaps are unknown)."""
    return None if isinstance(value, float) and not math.isfinite(value) else value


def _hops(value: int | None) -> int | None:
    """A hop diameter, or None for a disconnected graph."""
    return None if value is None or value >= UNREACHABLE else value


def decision_of(decision: Decision) -> dict[str, Any]:
    """A decision as the ``Decision`` response's dict (without ``timings.wall`` and
    ``provenance``): links as lists, enums as strings, non-finite numbers and
    unreachable diameters as None."""
    timings = decision.timings
    return {
        "deleted_links": [list(e) for e in decision.deleted_links],
        "added_links": [list(e) for e in decision.added_links],
        "central_node": decision.central_node,
        "fallback_central_node": decision.fallback_central_node,
        "cost_before": _number(decision.cost_before),
        "cost_after_deletion": _number(decision.cost_after_deletion),
        "cost_after": _number(decision.cost_after),
        "diameter_before": _hops(decision.diameter_before),
        "diameter_after_deletion": _hops(decision.diameter_after_deletion),
        "diameter_after": _hops(decision.diameter_after),
        "budget_met": decision.budget_met,
        "method": decision.method,
        "status": decision.status.value,
        "limit": decision.limit.value,
        "message": decision.message,
        "objective": _number(decision.objective),
        "bound": _number(decision.bound),
        "gap": _number(decision.gap),
        "timings": {
            "scoring": timings.scoring,
            "build": timings.build,
            "solve": timings.solve,
            "total": timings.total,
        },
        "options": dict(decision.options),
        "details": dict(decision.details),
    }
