from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.ball_intersection_region import BallIntersectionRegion
    from ..models.ball_region import BallRegion
    from ..models.provenance import Provenance


T = TypeVar("T", bound="RegionsResponse")


@_attrs_define
class RegionsResponse:
    """One region per node, in the order of ``nodes``.

    Attributes:
        inconsistent (list[int | str]): Nodes whose report contradicts the path constraints (an empty region), in the
            order of ``nodes``; with on_inconsistent 'fallback' their region is the Theorem 1 ball alone. A sign of a faulty
            report, clock or estimator constant (or of reports younger than their travel time, see ``Report.timestamp``).
        nodes (list[int | str]): The request's nodes, in its order.
        provenance (Provenance): What produced an answer, so that it can be reproduced.
        regions (list[BallIntersectionRegion | BallRegion]): One region per node, in the order of ``nodes``.
    """

    inconsistent: list[int | str]
    nodes: list[int | str]
    provenance: Provenance
    regions: list[BallIntersectionRegion | BallRegion]

    def to_dict(self) -> dict[str, Any]:
        from ..models.ball_region import BallRegion

        inconsistent = []
        for inconsistent_item_data in self.inconsistent:
            inconsistent_item: int | str
            inconsistent_item = inconsistent_item_data
            inconsistent.append(inconsistent_item)

        nodes = []
        for nodes_item_data in self.nodes:
            nodes_item: int | str
            nodes_item = nodes_item_data
            nodes.append(nodes_item)

        provenance = self.provenance.to_dict()

        regions = []
        for regions_item_data in self.regions:
            regions_item: dict[str, Any]
            if isinstance(regions_item_data, BallRegion):
                regions_item = regions_item_data.to_dict()
            else:
                regions_item = regions_item_data.to_dict()

            regions.append(regions_item)

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "inconsistent": inconsistent,
                "nodes": nodes,
                "provenance": provenance,
                "regions": regions,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.ball_intersection_region import BallIntersectionRegion
        from ..models.ball_region import BallRegion
        from ..models.provenance import Provenance

        d = dict(src_dict)
        inconsistent = []
        _inconsistent = d.pop("inconsistent")
        for inconsistent_item_data in _inconsistent:

            def _parse_inconsistent_item(data: object) -> int | str:
                return cast(int | str, data)

            inconsistent_item = _parse_inconsistent_item(inconsistent_item_data)

            inconsistent.append(inconsistent_item)

        nodes = []
        _nodes = d.pop("nodes")
        for nodes_item_data in _nodes:

            def _parse_nodes_item(data: object) -> int | str:
                return cast(int | str, data)

            nodes_item = _parse_nodes_item(nodes_item_data)

            nodes.append(nodes_item)

        provenance = Provenance.from_dict(d.pop("provenance"))

        regions = []
        _regions = d.pop("regions")
        for regions_item_data in _regions:

            def _parse_regions_item(
                data: object,
            ) -> BallIntersectionRegion | BallRegion:
                try:
                    if not isinstance(data, dict):
                        raise TypeError()
                    regions_item_type_0 = BallRegion.from_dict(data)

                    return regions_item_type_0
                except (TypeError, ValueError, AttributeError, KeyError):
                    pass
                if not isinstance(data, dict):
                    raise TypeError()
                regions_item_type_1 = BallIntersectionRegion.from_dict(data)

                return regions_item_type_1

            regions_item = _parse_regions_item(regions_item_data)

            regions.append(regions_item)

        regions_response = cls(
            inconsistent=inconsistent,
            nodes=nodes,
            provenance=provenance,
            regions=regions,
        )

        return regions_response
