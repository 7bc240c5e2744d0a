"""Points and regions as JSON-ready dicts (re-exported by :mod:`solvers.interchange`).

Points are objects ``{"x": .., "y": .., "z": ..}`` (``z`` omitted for planar teams) and regions
a tagged union on ``"kind"``: ``"ball"`` or ``"ball_intersection"``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .errors import InvalidProblemError
from .geometry import Region

__all__ = ["point_from_dict", "point_to_dict", "region_from_dict", "region_to_dict"]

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


_ONE_DIMENSION = (
    "other points of this team {} z (a team is planar or 3-D throughout; write z = 0 where it is 0)"
)


def point_from_dict(data: Mapping[str, Any], field: str, dim: int | None = None) -> list[float]:
    """``{x, y[, z]}`` to a coordinate list of ``dim`` coordinates.

    Parameters
    ----------
    data : mapping
        The point object: ``x`` and ``y`` required, ``z`` optional, nothing else.
    field : str
        Dotted path of the point in the input, used to name it in errors.
    dim : int, optional
        The dimension of the team the point belongs to: 3 requires ``z`` (a team is planar
        or 3-D throughout, so a forgotten ``z`` is an error, not a robot at ``z = 0``), 2
        forbids it; by default 3 when ``z`` is given, else 2.

    Returns
    -------
    list of float
        ``dim`` coordinates.

    Raises
    ------
    InvalidProblemError
        For a point that is not an object, a missing or unknown coordinate (``z`` included,
        in a team of the other dimension), or a coordinate that is not a finite number
        (naming ``field.x``, ``field.y`` ...).

    Examples
    --------
    >>> point_from_dict({"x": 1, "y": 2, "z": 0.5}, "regions[0].centre")
    [1.0, 2.0, 0.5]
    >>> point_from_dict({"x": 1, "y": 2}, "regions[0].centre", dim=3)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    solvers.errors.InvalidProblemError: regions[0].centre.z: missing coordinate: other points ...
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
    if want == 3 and "z" not in data:
        raise InvalidProblemError(
            f"{field}.z", f"missing coordinate: {_ONE_DIMENSION.format('have')}"
        )
    if want == 2 and "z" in data:
        raise InvalidProblemError(f"{field}.z", f"unexpected: {_ONE_DIMENSION.format('lack')}")
    coords = [data[axis] for axis in _AXES[:want]]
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
    ...     {"centre": {"x": 0, "y": 0, "z": 0}, "radius": 1},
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
