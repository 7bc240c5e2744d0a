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
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .decision import Decision
from .errors import InvalidProblemError
from .geometry import Region
from .networkx_interchange import from_networkx, to_networkx
from .problem import Node, Parameters, Problem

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

_AXES = ("x", "y", "z")


def point_to_dict(point: Sequence[float]) -> dict[str, float]:
    """A point as the object ``{x, y[, z]}`` (the inverse of :func:`point_from_dict`).

    Parameters
    ----------
    point : sequence of float
        Two or three coordinates.

    Returns
    -------
    dict
        ``{"x": .., "y": ..}``, with ``"z"`` for a 3-D point; values as Python floats.

    Examples
    --------
    >>> point_to_dict(np.array([1.5, -2.0, 0.25]))
    {'x': 1.5, 'y': -2.0, 'z': 0.25}
    >>> point_from_dict(point_to_dict([1.5, -2.0]), "centre")
    [1.5, -2.0]
    """
    return {axis: float(v) for axis, v in zip(_AXES, point, strict=False)}


def point_from_dict(data: Mapping[str, Any], field: str, dim: int | None = None) -> list[float]:
    """``{x, y[, z]}`` to a coordinate list; ``z`` defaults to 0 when ``dim`` is 3.

    Parameters
    ----------
    data : mapping
        The point object: ``x`` and ``y`` required, ``z`` optional, nothing else.
    field : str
        Dotted path of the point in the input, used to name it in errors.
    dim : int, optional
        The dimension the caller expects (3 puts a missing ``z`` at 0); by default 3
        when ``z`` is given, else 2.

    Returns
    -------
    list of float
        ``dim`` coordinates.

    Raises
    ------
    InvalidProblemError
        For a point that is not an object, a missing or unknown coordinate, or a
        coordinate that is not a finite number (naming ``field.x``, ``field.y`` ...).

    Examples
    --------
    >>> point_from_dict({"x": 1, "y": 2}, "regions[0].centre", dim=3)
    [1.0, 2.0, 0.0]
    >>> point_from_dict({"x": 1}, "regions[0].centre")
    Traceback (most recent call last):
    ...
    solvers.errors.InvalidProblemError: regions[0].centre.y: missing coordinate
    """
    if not isinstance(data, Mapping):
        raise InvalidProblemError(field, "a point is an object {x, y, z}")
    unknown = set(data) - set(_AXES)
    if unknown:
        raise InvalidProblemError(field, f"unknown coordinate(s) {sorted(unknown)}")
    for axis in ("x", "y"):
        if axis not in data:
            raise InvalidProblemError(f"{field}.{axis}", "missing coordinate")
    want = dim or (3 if "z" in data else 2)
    coords = [data.get(axis, 0.0) for axis in _AXES[:want]]
    for axis, v in zip(_AXES, coords, strict=False):
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise InvalidProblemError(f"{field}.{axis}", f"must be a finite number, got {v!r}")
    return [float(v) for v in coords]


def region_to_dict(region: Region) -> dict[str, Any]:
    """A region in the tagged dict form (the inverse of :func:`region_from_dict`).

    Parameters
    ----------
    region : Region
        One ball or an intersection of balls.

    Returns
    -------
    dict
        ``{"kind": "ball", "centre", "radius"}`` for a single ball, else
        ``{"kind": "ball_intersection", "balls": [{"centre", "radius"}, ...]}``.

    Examples
    --------
    >>> region_to_dict(Region.ball([1.0, 2.0], 0.5))
    {'kind': 'ball', 'centre': {'x': 1.0, 'y': 2.0}, 'radius': 0.5}
    >>> lens = Region(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([0.8, 0.8]))
    >>> data = region_to_dict(lens)
    >>> data["kind"], [ball["centre"]["x"] for ball in data["balls"]]
    ('ball_intersection', [0.0, 1.0])
    >>> back = region_from_dict(data, "regions[0]")
    >>> back.centres.tolist(), back.radii.tolist()
    ([[0.0, 0.0], [1.0, 0.0]], [0.8, 0.8])
    """
    if region.n_balls == 1:
        return {
            "kind": "ball",
            "centre": point_to_dict(region.centres[0]),
            "radius": float(region.radii[0]),
        }
    return {
        "kind": "ball_intersection",
        "balls": [
            {"centre": point_to_dict(c), "radius": float(r)}
            for c, r in zip(region.centres, region.radii, strict=True)
        ],
    }


def region_from_dict(data: Mapping[str, Any], field: str, dim: int | None = None) -> Region:
    """A :class:`Region` from its tagged dict form (see :func:`region_to_dict`).

    Parameters
    ----------
    data : mapping
        ``{"kind": "ball", "centre", "radius"}`` or
        ``{"kind": "ball_intersection", "balls": [{"centre", "radius"}, ...]}``.
    field : str
        Dotted path of the region in the input, used to name it in errors.
    dim : int, optional
        Dimension of every centre (see :func:`point_from_dict`).

    Returns
    -------
    Region
        Built, not validated (an empty intersection is found by :meth:`Region.validate`).

    Raises
    ------
    InvalidProblemError
        For an unknown ``kind``, no balls, a malformed centre, or a radius that is not a
        finite number >= 0.

    Examples
    --------
    >>> data = {"kind": "ball_intersection", "balls": [
    ...     {"centre": {"x": 0, "y": 0}, "radius": 1},
    ...     {"centre": {"x": 1, "y": 0, "z": 0.5}, "radius": 1}]}
    >>> region = region_from_dict(data, "regions[2]", dim=3)
    >>> region.kind, region.centres.tolist()
    ('ball_intersection', [[0.0, 0.0, 0.0], [1.0, 0.0, 0.5]])
    >>> region_to_dict(region)["balls"][1]
    {'centre': {'x': 1.0, 'y': 0.0, 'z': 0.5}, 'radius': 1.0}
    >>> region_from_dict({"kind": "ball", "centre": {"x": 0, "y": 0}, "radius": -1}, "r")
    Traceback (most recent call last):
    ...
    solvers.errors.InvalidProblemError: r.radius: must be finite and >= 0, got -1
    """
    kind = data.get("kind") if isinstance(data, Mapping) else None
    if kind == "ball":
        balls = [data]
    elif kind == "ball_intersection":
        balls = data.get("balls") or []
        if not balls:
            raise InvalidProblemError(f"{field}.balls", "at least one ball is required")
    else:
        raise InvalidProblemError(f"{field}.kind", "must be 'ball' or 'ball_intersection'")
    centres, radii = [], []
    if not isinstance(balls, list | tuple):
        raise InvalidProblemError(f"{field}.balls", "must be a list of balls")
    for k, ball in enumerate(balls):
        where = field if kind == "ball" else f"{field}.balls[{k}]"
        if not isinstance(ball, Mapping):
            raise InvalidProblemError(where, "a ball is an object {centre, radius}")
        centres.append(point_from_dict(ball.get("centre") or {}, f"{where}.centre", dim))
        radius = ball.get("radius")
        if isinstance(radius, bool) or not isinstance(radius, int | float):
            raise InvalidProblemError(f"{where}.radius", "must be a number")
        if not (math.isfinite(radius) and radius >= 0):  # named as the file names it
            raise InvalidProblemError(f"{where}.radius", f"must be finite and >= 0, got {radius!r}")
        radii.append(float(radius))
    return Region(np.array(centres), np.array(radii))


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
    ...     "regions": [{"kind": "ball", "centre": {"x": 0, "y": 0}, "radius": 0.1},
    ...                 {"kind": "ball", "centre": {"x": 0.5, "y": 0, "z": 0}, "radius": 0.1}],
    ...     "parameters": {"diameter_bound": 3, "budget": None}})
    >>> pb.links, pb.regions[0].dim, pb.parameters.budget, pb.parameters.diameter_bound
    (((0, 1),), 3, inf, 3)
    >>> problem_from_dict({"nodes": [0], "links": [], "central_node": 0, "regions": [],
    ...                    "extra": 1})
    Traceback (most recent call last):
    ...
    solvers.errors.InvalidProblemError: extra: unknown field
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
    """3 as soon as one centre has a ``z`` (the others then sit at ``z = 0``), else 2.

    Every centre is looked at, so that a ``z`` given anywhere is neither dropped nor left
    unchecked; shape errors are left to the parser.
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
