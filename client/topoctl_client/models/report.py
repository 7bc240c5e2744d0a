from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.point import Point


T = TypeVar("T", bound="Report")


@_attrs_define
class Report:
    """Where a node was (``position``) at ``timestamp``, as the central node's table holds it.

    Attributes:
        position (Point): A position; ``z`` omitted for a planar team (a team is 3-D when any point has ``z``).
        timestamp (float): Time of the report; not after ``now``.
    """

    position: Point
    timestamp: float

    def to_dict(self) -> dict[str, Any]:
        position = self.position.to_dict()

        timestamp = self.timestamp

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "position": position,
                "timestamp": timestamp,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.point import Point

        d = dict(src_dict)
        position = Point.from_dict(d.pop("position"))

        timestamp = d.pop("timestamp")

        report = cls(
            position=position,
            timestamp=timestamp,
        )

        return report
