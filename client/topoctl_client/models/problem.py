from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.ball_intersection_region import BallIntersectionRegion
    from ..models.ball_region import BallRegion
    from ..models.parameters import Parameters


T = TypeVar("T", bound="Problem")


@_attrs_define
class Problem:
    """One decision period: nodes, base and candidate links, central node, regions.

    Attributes:
        central_node (int | str): A node label: an integer (|label| <= 2**53 - 1) or a string of at most 256 characters.
            1 and "1" are different labels. An integer is written without a fraction or exponent (1, not 1.0, which JSON
            Schema counts as an integer and this service refuses as a number).
        links (list[list[int | str]]): Base links E; the graph they form must be connected.
        nodes (list[int | str]): Node labels, each once. Their order breaks ties (links of equal estimated cost, which
            are common since every link shorter than rho_m R costs 0, and central nodes of equal eccentricity): keep it
            stable between calls, since the same team listed in another order can get other links of the same cost.
        regions (list[BallIntersectionRegion | BallRegion]): One position region per node, in the order of ``nodes``.
        candidate_links (list[list[int | str]] | Unset): Links the central node may add (E_f is chosen here). A
            candidate equal to a base link is ignored: it is in the graph already.
        parameters (Parameters | Unset): Thresholds of the decision (the paper's symbols in brackets); all optional.
    """

    central_node: int | str
    links: list[list[int | str]]
    nodes: list[int | str]
    regions: list[BallIntersectionRegion | BallRegion]
    candidate_links: list[list[int | str]] | Unset = UNSET
    parameters: Parameters | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.ball_region import BallRegion

        central_node: int | str
        central_node = self.central_node

        links = []
        for links_item_data in self.links:
            links_item = []
            for componentsschemas_link_item_data in links_item_data:
                componentsschemas_link_item: int | str
                componentsschemas_link_item = componentsschemas_link_item_data
                links_item.append(componentsschemas_link_item)

            links.append(links_item)

        nodes = []
        for nodes_item_data in self.nodes:
            nodes_item: int | str
            nodes_item = nodes_item_data
            nodes.append(nodes_item)

        regions = []
        for regions_item_data in self.regions:
            regions_item: dict[str, Any]
            if isinstance(regions_item_data, BallRegion):
                regions_item = regions_item_data.to_dict()
            else:
                regions_item = regions_item_data.to_dict()

            regions.append(regions_item)

        candidate_links: list[list[int | str]] | Unset = UNSET
        if not isinstance(self.candidate_links, Unset):
            candidate_links = []
            for candidate_links_item_data in self.candidate_links:
                candidate_links_item = []
                for componentsschemas_link_item_data in candidate_links_item_data:
                    componentsschemas_link_item: int | str
                    componentsschemas_link_item = componentsschemas_link_item_data
                    candidate_links_item.append(componentsschemas_link_item)

                candidate_links.append(candidate_links_item)

        parameters: dict[str, Any] | Unset = UNSET
        if not isinstance(self.parameters, Unset):
            parameters = self.parameters.to_dict()

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "central_node": central_node,
                "links": links,
                "nodes": nodes,
                "regions": regions,
            }
        )
        if candidate_links is not UNSET:
            field_dict["candidate_links"] = candidate_links
        if parameters is not UNSET:
            field_dict["parameters"] = parameters

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.ball_intersection_region import BallIntersectionRegion
        from ..models.ball_region import BallRegion
        from ..models.parameters import Parameters

        d = dict(src_dict)

        def _parse_central_node(data: object) -> int | str:
            return cast(int | str, data)

        central_node = _parse_central_node(d.pop("central_node"))

        links = []
        _links = d.pop("links")
        for links_item_data in _links:
            links_item = []
            _links_item = links_item_data
            for componentsschemas_link_item_data in _links_item:

                def _parse_componentsschemas_link_item(data: object) -> int | str:
                    return cast(int | str, data)

                componentsschemas_link_item = _parse_componentsschemas_link_item(
                    componentsschemas_link_item_data
                )

                links_item.append(componentsschemas_link_item)

            links.append(links_item)

        nodes = []
        _nodes = d.pop("nodes")
        for nodes_item_data in _nodes:

            def _parse_nodes_item(data: object) -> int | str:
                return cast(int | str, data)

            nodes_item = _parse_nodes_item(nodes_item_data)

            nodes.append(nodes_item)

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

        _candidate_links = d.pop("candidate_links", UNSET)
        candidate_links: list[list[int | str]] | Unset = UNSET
        if _candidate_links is not UNSET:
            candidate_links = []
            for candidate_links_item_data in _candidate_links:
                candidate_links_item = []
                _candidate_links_item = candidate_links_item_data
                for componentsschemas_link_item_data in _candidate_links_item:

                    def _parse_componentsschemas_link_item(data: object) -> int | str:
                        return cast(int | str, data)

                    componentsschemas_link_item = _parse_componentsschemas_link_item(
                        componentsschemas_link_item_data
                    )

                    candidate_links_item.append(componentsschemas_link_item)

                candidate_links.append(candidate_links_item)

        _parameters = d.pop("parameters", UNSET)
        parameters: Parameters | Unset
        if isinstance(_parameters, Unset):
            parameters = UNSET
        else:
            parameters = Parameters.from_dict(_parameters)

        problem = cls(
            central_node=central_node,
            links=links,
            nodes=nodes,
            regions=regions,
            candidate_links=candidate_links,
            parameters=parameters,
        )

        return problem
