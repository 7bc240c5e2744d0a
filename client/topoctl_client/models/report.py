from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.point import Point


T = TypeVar("T", bound="Report")


@_attrs_define
class Report:
    """Where a node was (``position``) at ``timestamp``, as the central node's table holds it.

    Attributes:
        position (Point): A position; ``z`` omitted for a planar team, given on every point of a 3-D team (a
            request that mixes the two is a 422 naming the first point without ``z``).
        timestamp (float): Time of the report; not after ``now``. Its age ``now - timestamp`` also bounds how far the
            report travelled: a neighbour of the central node is taken to be within ``signal_speed * age`` (at most
            ``communication_radius``) of it, so a neighbour's report must be at least ``distance / signal_speed`` old (a
            report stamped ``now`` by a synchronous simulator puts its node in ``inconsistent``).
        predicted_position (None | Point | Unset): Where the node's nominal trajectory puts it now, propagated from this
            report (phat of Theorem 1, e.g. its reference path from the mission plan); its Theorem 1 ball is centred here.
            Omitted: the reported position (the node holds it).
    """

    position: Point
    timestamp: float
    predicted_position: None | Point | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.point import Point

        position = self.position.to_dict()

        timestamp = self.timestamp

        predicted_position: dict[str, Any] | None | Unset
        if isinstance(self.predicted_position, Unset):
            predicted_position = UNSET
        elif isinstance(self.predicted_position, Point):
            predicted_position = self.predicted_position.to_dict()
        else:
            predicted_position = self.predicted_position

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "position": position,
                "timestamp": timestamp,
            }
        )
        if predicted_position is not UNSET:
            field_dict["predicted_position"] = predicted_position

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.point import Point

        d = dict(src_dict)
        position = Point.from_dict(d.pop("position"))

        timestamp = d.pop("timestamp")

        def _parse_predicted_position(data: object) -> None | Point | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                predicted_position_type_0 = Point.from_dict(data)

                return predicted_position_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | Point | Unset, data)

        predicted_position = _parse_predicted_position(
            d.pop("predicted_position", UNSET)
        )

        report = cls(
            position=position,
            timestamp=timestamp,
            predicted_position=predicted_position,
        )

        return report
