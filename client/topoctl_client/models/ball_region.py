from __future__ import annotations

from collections.abc import Mapping
from typing import (
    TYPE_CHECKING,
    Any,
    Literal,
    Self,
    TypeVar,
    cast,
)

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.point import Point


T = TypeVar("T", bound="BallRegion")


@_attrs_define
class BallRegion:
    """A position region that is one closed ball.

    Attributes:
        centre (Point): A position; ``z`` omitted for a planar team, given on every point of a 3-D team (a
            request that mixes the two is a 422 naming the first point without ``z``).
        kind (Literal['ball']): Tag of the region type.
        radius (float): Radius, >= 0 (0 for an exactly known point).
    """

    centre: Point
    kind: Literal["ball"]
    radius: float

    def to_dict(self) -> dict[str, Any]:
        centre = self.centre.to_dict()

        kind = self.kind

        radius = self.radius

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "centre": centre,
                "kind": kind,
                "radius": radius,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.point import Point

        d = dict(src_dict)
        centre = Point.from_dict(d.pop("centre"))

        kind = cast(Literal["ball"], d.pop("kind"))
        if kind != "ball":
            raise ValueError(f"kind must match const 'ball', got '{kind}'")

        radius = d.pop("radius")

        ball_region = cls(
            centre=centre,
            kind=kind,
            radius=radius,
        )

        return ball_region
