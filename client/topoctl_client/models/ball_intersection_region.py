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
    from ..models.ball import Ball


T = TypeVar("T", bound="BallIntersectionRegion")


@_attrs_define
class BallIntersectionRegion:
    """A position region that is the intersection of closed balls (it must not be empty).

    Attributes:
        balls (list[Ball]): The balls; their intersection.
        kind (Literal['ball_intersection']): Tag of the region type.
    """

    balls: list[Ball]
    kind: Literal["ball_intersection"]

    def to_dict(self) -> dict[str, Any]:
        balls = []
        for balls_item_data in self.balls:
            balls_item = balls_item_data.to_dict()
            balls.append(balls_item)

        kind = self.kind

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "balls": balls,
                "kind": kind,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.ball import Ball

        d = dict(src_dict)
        balls = []
        _balls = d.pop("balls")
        for balls_item_data in _balls:
            balls_item = Ball.from_dict(balls_item_data)

            balls.append(balls_item)

        kind = cast(Literal["ball_intersection"], d.pop("kind"))
        if kind != "ball_intersection":
            raise ValueError(f"kind must match const 'ball_intersection', got '{kind}'")

        ball_intersection_region = cls(
            balls=balls,
            kind=kind,
        )

        return ball_intersection_region
