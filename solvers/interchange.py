"""Interchange formats: plain JSON-ready dicts and networkx graphs.

The dict form is the one the CLI reads and writes, and the shape the HTTP service uses:
points are objects ``{"x": .., "y": .., "z": ..}`` (``z`` omitted for planar teams) and
regions a tagged union on ``"kind"`` (``"ball"`` or ``"ball_intersection"``).

The networkx form (:mod:`solvers.networkx_interchange`, re-exported here): every node
carries its region in the ``region`` attribute and every edge a ``kind`` attribute,
``"base"`` or ``"candidate"``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .decision import Decision
from .errors import InvalidProblemError
from .geometry import Region  # noqa: F401 (the doctests' namespace)
from .networkx_interchange import from_networkx, to_networkx
from .problem import Node, Parameters, Problem
from .region_interchange import (
    point_from_dict,
    point_to_dict,
    region_from_dict,
    region_to_dict,
)

__all__ = [
    "decision_to_dict",
    "from_networkx",
    "parameters_from_dict",
    "point_from_dict",
    "point_to_dict",
    "problem_from_dict",
    "problem_to_dict",
    "region_from_dict",
    "region_to_dict",
    "to_networkx",
]


def problem_to_dict(problem: Problem) -> dict[str, Any]:
    """The JSON-ready dict form of ``problem`` (the inverse of :func:`problem_from_dict`).

    Parameters
    ----------
    problem : Problem
        The problem to write (it need not be validated).

    Returns
    -------
    dict
        ``nodes``, ``links``, ``candidate_links``, ``central_node``, ``regions`` (see
        :func:`region_to_dict`) and every parameter; numpy labels as Python values and no
        budget as None, so that ``json.dumps(..., allow_nan=False)`` accepts it.

    Examples
    --------
    >>> import json
    >>> pb = Problem(nodes=["a", "b", "c"], links=[("a", "b"), ("b", "c")],
    ...              candidate_links=[("a", "c")], central_node="b",
    ...              regions=[Region.ball([x, 0.0], 0.05) for x in (0.0, 0.5, 0.9)])
    >>> data = problem_to_dict(pb)
    >>> data["links"], data["central_node"], data["parameters"]["budget"]
    ([['a', 'b'], ['b', 'c']], 'b', None)
    >>> data["regions"][2]
    {'kind': 'ball', 'centre': {'x': 0.9, 'y': 0.0}, 'radius': 0.05}
    >>> back = problem_from_dict(json.loads(json.dumps(data, allow_nan=False)))
    >>> problem_to_dict(back) == data, back.parameters == pb.parameters
    (True, True)
    """

    # numpy labels (np.int64(3)) as the Python values JSON holds
    def label(v: Any) -> Any:
        return v.item() if isinstance(v, np.generic) else v

    return {
        "nodes": [label(v) for v in problem.nodes],
        "links": [[label(v) for v in e] for e in problem.links],
        "candidate_links": [[label(v) for v in e] for e in problem.candidate_links],
        "central_node": label(problem.central_node),
        "regions": [region_to_dict(r) for r in problem.regions],
        "parameters": _parameters_to_dict(problem.parameters),
    }


def _parameters_to_dict(parameters: Parameters) -> dict[str, Any]:
    """Strict JSON: no budget (``inf``) is written as null, as the service writes it."""
    out = dataclasses.asdict(parameters)
    if math.isinf(out["budget"]):
        out["budget"] = None
    return out


def problem_from_dict(data: Mapping[str, Any]) -> Problem:
    """Build (but do not validate) a problem from its dict form.

    Malformed shapes (a field that is not a list, parameters that are not an object) raise
    :class:`~solvers.InvalidProblemError` naming the field, as bad values do later.

    Parameters
    ----------
    data : mapping
        The dict form (see :func:`problem_to_dict`): ``nodes``, ``links``, ``central_node``
        and ``regions`` required; ``candidate_links`` and ``parameters`` optional (absent
        or null parameters take every default, a null budget is no budget).

    Returns
    -------
    Problem
        Not validated: call :meth:`Problem.validate` (or let :func:`~solvers.decide` do it).

    Raises
    ------
    InvalidProblemError
        For a missing or unknown field, a field of the wrong shape, a malformed point or
        region, or an unknown parameter.

    Examples
    --------
    >>> pb = problem_from_dict({
    ...     "nodes": [0, 1], "links": [[0, 1]], "central_node": 0,
    ...     "regions": [{"kind": "ball", "centre": {"x": 0, "y": 0, "z": 0}, "radius": 0.1},
    ...                 {"kind": "ball", "centre": {"x": 0.5, "y": 0, "z": 0}, "radius": 0.1}],
    ...     "parameters": {"diameter_bound": 3, "budget": None}})
    >>> pb.links, pb.regions[0].dim, pb.parameters.budget, pb.parameters.diameter_bound
    (((0, 1),), 3, inf, 3)
    >>> problem_from_dict({"nodes": [0], "links": [], "central_node": 0, "regions": [],
    ...                    "extra": 1})
    Traceback (most recent call last):
    ...
    solvers.errors.InvalidProblemError: extra: unknown field

    A team is planar or 3-D throughout: a centre without ``z`` beside one with it is an
    error, not a robot at ``z = 0``.
    """
    if not isinstance(data, Mapping):
        raise InvalidProblemError("problem", f"must be an object, got {type(data).__name__}")
    for key in ("nodes", "links", "central_node", "regions"):
        if key not in data:
            raise InvalidProblemError(key, "missing field")
    known = {"nodes", "links", "candidate_links", "central_node", "regions", "parameters"}
    extra = set(data) - known
    if extra:
        raise InvalidProblemError(sorted(extra)[0], "unknown field")
    for key in ("nodes", "links", "candidate_links", "regions"):
        if key in data and not isinstance(data[key], list | tuple):
            raise InvalidProblemError(key, f"must be a list, got {type(data[key]).__name__}")
    given = data.get("parameters")
    if given is None:  # absent or null: every default
        given = {}
    if not isinstance(given, Mapping):  # [] or 0 are errors, not the defaults
        raise InvalidProblemError("parameters", f"must be an object, got {type(given).__name__}")
    regions_in = data["regions"]
    dim = _dimension(regions_in)
    regions = [region_from_dict(r, f"regions[{k}]", dim) for k, r in enumerate(regions_in)]
    parameters = parameters_from_dict(given)
    links = [_link(e, f"links[{k}]") for k, e in enumerate(data["links"])]
    cands = [
        _link(e, f"candidate_links[{k}]") for k, e in enumerate(data.get("candidate_links", []))
    ]
    return Problem(
        nodes=list(data["nodes"]),
        links=links,
        candidate_links=cands,
        central_node=data["central_node"],
        regions=regions,
        parameters=parameters,
    )


def parameters_from_dict(data: Mapping[str, Any]) -> Parameters:
    """:class:`Parameters` from their dict form: unknown names refused, a null budget is none.

    >>> parameters_from_dict({"budget": None, "diameter_bound": 4}).budget
    inf
    """
    names = {f.name for f in dataclasses.fields(Parameters)}
    for key in data:
        if key not in names:
            raise InvalidProblemError(f"parameters.{key}", "unknown parameter")
    values = dict(data)
    if "budget" in values and values["budget"] is None:  # null: no budget
        values["budget"] = math.inf
    return Parameters(**values)


def _dimension(regions: Any) -> int:
    """3 as soon as one centre has a ``z``, else 2.

    Every centre is looked at, so that a ``z`` given anywhere is neither dropped nor left
    unchecked: in a 3-D team the parser then names the first centre without one (a team is
    planar or 3-D throughout); shape errors are left to the parser.
    """
    if not isinstance(regions, list | tuple):
        return 2
    for region in regions:
        if not isinstance(region, Mapping):
            continue
        balls = region.get("balls")
        centres = (
            [b.get("centre") for b in balls if isinstance(b, Mapping)]
            if isinstance(balls, list)
            else [region.get("centre")]
        )
        if any(isinstance(c, Mapping) and "z" in c for c in centres):
            return 3
    return 2


def _link(value: Any, field: str) -> tuple[Node, Node]:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise InvalidProblemError(field, "a link is a pair of nodes [u, v]")
    return (value[0], value[1])


def decision_to_dict(decision: Decision) -> dict[str, Any]:
    """The decision as strict-JSON data: a non-finite number (the infinite cost of a
    disconnected graph) is None, as the service writes it.

    Parameters
    ----------
    decision : Decision
        What :func:`~solvers.decide` returned.

    Returns
    -------
    dict
        Every field of the decision; links as lists ``[u, v]``, ``status`` and ``limit`` as
        their string values, ``inf`` and ``nan`` as None.

    Examples
    --------
    >>> import json
    >>> from solvers.decide import decide
    >>> pb = Problem(nodes=[0, 1, 2], links=[(0, 1), (1, 2), (0, 2)], candidate_links=[],
    ...              central_node=1,
    ...              regions=[Region.ball([x, 0.0], 0.05) for x in (0.0, 0.5, 0.95)])
    >>> data = decision_to_dict(decide(pb, "greedy"))
    >>> data["status"], data["deleted_links"], round(data["cost_before"], 3)
    ('FEASIBLE', [[0, 2]], 0.4)

    A disconnected base graph (possible only without validation) has an infinite cost,
    written as None so that the result stays strict JSON:

    >>> apart = Problem(nodes=[0, 1, 2], links=[(0, 1)], candidate_links=[], central_node=0,
    ...                 regions=[Region.ball([x, 0.0], 0.05) for x in (0.0, 0.5, 3.0)])
    >>> data = decision_to_dict(decide(apart, "greedy", validate=False))
    >>> data["status"], data["cost_before"], data["diameter_before"]
    ('INFEASIBLE', None, None)
    >>> json.loads(json.dumps(data, allow_nan=False))["cost_before"] is None
    True
    """
    out = {
        k: None if isinstance(v, float) and not math.isfinite(v) else v
        for k, v in dataclasses.asdict(decision).items()
    }
    out["deleted_links"] = [list(e) for e in decision.deleted_links]
    out["added_links"] = [list(e) for e in decision.added_links]
    out["status"] = decision.status.value
    out["limit"] = decision.limit.value
    out["options"] = dict(decision.options)
    return out
