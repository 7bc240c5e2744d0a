from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.point import Point


T = TypeVar("T", bound="Ball")


@_attrs_define
class Ball:
    """A closed ball: ``centre`` and ``radius >= 0``.

    Attributes:
        centre (Point): A position; ``z`` omitted for a planar team, given on every point of a 3-D team (a
            request that mixes the two is a 422 naming the first point without ``z``).
        radius (float): Radius, >= 0 (0 for an exactly known point).
    """

    centre: Point
    radius: float

    def to_dict(self) -> dict[str, Any]:
        centre = self.centre.to_dict()

        radius = self.radius

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "centre": centre,
                "radius": radius,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.point import Point

        d = dict(src_dict)
        centre = Point.from_dict(d.pop("centre"))

        radius = d.pop("radius")

        ball = cls(
            centre=centre,
            radius=radius,
        )

        return ball
