from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..models.regions_request_on_inconsistent import RegionsRequestOnInconsistent
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.estimator_constants import EstimatorConstants
    from ..models.point import Point
    from ..models.regions_request_reports import RegionsRequestReports


T = TypeVar("T", bound="RegionsRequest")


@_attrs_define
class RegionsRequest:
    """The central node's view: its position, the report table, the base links, the delays.

    Attributes:
        central_node (int | str): A node label: an integer (|label| <= 2**53 - 1) or a string of at most 256 characters.
            1 and "1" are different labels. An integer is written without a fraction or exponent (1, not 1.0, which JSON
            Schema counts as an integer and this service refuses as a number).
        central_position (Point): A position; ``z`` omitted for a planar team, given on every point of a 3-D team (a
            request that mixes the two is a 422 naming the first point without ``z``).
        estimator (EstimatorConstants): Constants of the estimator (Assumption 1, the medium and the radius).
        hop_delay (float | list[float]): One-hop delay (s) of every link, or one per link in the order of ``links``; > 0
            on every link of the reports' paths that does not end at the central node (a message crossing a link of length d
            takes at least d / signal_speed). The links into the central node are not read: that hop uses the report's age
            instead.
        links (list[list[int | str]]): Base links (the paths the reports travel).
        nodes (list[int | str]): Node labels, each once.
        now (float): Current time, in the clock of the timestamps.
        reports (RegionsRequestReports): Latest report of every node but the central node (a report of the central node
            is a 422: its position is central_position), keyed by the node label as a string (JSON object keys are strings).
        kept_links (bool | Unset): Cap every hop's travel radius at the communication radius R (the ends of a kept base
            link are within R): min(v dt, R). false: the paper's literal v dt. Default: True.
        on_inconsistent (RegionsRequestOnInconsistent | Unset): When reports contradict the premises (an empty region):
            keep the Theorem 1 ball ('fallback') or reject the request ('raise'). Default:
            RegionsRequestOnInconsistent.FALLBACK.
        shrink (bool | Unset): Shrink regions using the kept links' radius. Default: False.
        shrink_rounds (int | Unset): Rounds of shrinking. Default: 1.
    """

    central_node: int | str
    central_position: Point
    estimator: EstimatorConstants
    hop_delay: float | list[float]
    links: list[list[int | str]]
    nodes: list[int | str]
    now: float
    reports: RegionsRequestReports
    kept_links: bool | Unset = True
    on_inconsistent: RegionsRequestOnInconsistent | Unset = (
        RegionsRequestOnInconsistent.FALLBACK
    )
    shrink: bool | Unset = False
    shrink_rounds: int | Unset = 1

    def to_dict(self) -> dict[str, Any]:
        central_node: int | str
        central_node = self.central_node

        central_position = self.central_position.to_dict()

        estimator = self.estimator.to_dict()

        hop_delay: float | list[float]
        if isinstance(self.hop_delay, list):
            hop_delay = self.hop_delay

        else:
            hop_delay = self.hop_delay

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

        now = self.now

        reports = self.reports.to_dict()

        kept_links = self.kept_links

        on_inconsistent: str | Unset = UNSET
        if not isinstance(self.on_inconsistent, Unset):
            on_inconsistent = self.on_inconsistent.value

        shrink = self.shrink

        shrink_rounds = self.shrink_rounds

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "central_node": central_node,
                "central_position": central_position,
                "estimator": estimator,
                "hop_delay": hop_delay,
                "links": links,
                "nodes": nodes,
                "now": now,
                "reports": reports,
            }
        )
        if kept_links is not UNSET:
            field_dict["kept_links"] = kept_links
        if on_inconsistent is not UNSET:
            field_dict["on_inconsistent"] = on_inconsistent
        if shrink is not UNSET:
            field_dict["shrink"] = shrink
        if shrink_rounds is not UNSET:
            field_dict["shrink_rounds"] = shrink_rounds

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.estimator_constants import EstimatorConstants
        from ..models.point import Point
        from ..models.regions_request_reports import RegionsRequestReports

        d = dict(src_dict)

        def _parse_central_node(data: object) -> int | str:
            return cast(int | str, data)

        central_node = _parse_central_node(d.pop("central_node"))

        central_position = Point.from_dict(d.pop("central_position"))

        estimator = EstimatorConstants.from_dict(d.pop("estimator"))

        def _parse_hop_delay(data: object) -> float | list[float]:
            try:
                if not isinstance(data, list):
                    raise TypeError()
                hop_delay_type_1 = cast(list[float], data)

                return hop_delay_type_1
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(float | list[float], data)

        hop_delay = _parse_hop_delay(d.pop("hop_delay"))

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

        now = d.pop("now")

        reports = RegionsRequestReports.from_dict(d.pop("reports"))

        kept_links = d.pop("kept_links", UNSET)

        _on_inconsistent = d.pop("on_inconsistent", UNSET)
        on_inconsistent: RegionsRequestOnInconsistent | Unset
        if isinstance(_on_inconsistent, Unset):
            on_inconsistent = UNSET
        else:
            on_inconsistent = RegionsRequestOnInconsistent(_on_inconsistent)

        shrink = d.pop("shrink", UNSET)

        shrink_rounds = d.pop("shrink_rounds", UNSET)

        regions_request = cls(
            central_node=central_node,
            central_position=central_position,
            estimator=estimator,
            hop_delay=hop_delay,
            links=links,
            nodes=nodes,
            now=now,
            reports=reports,
            kept_links=kept_links,
            on_inconsistent=on_inconsistent,
            shrink=shrink,
            shrink_rounds=shrink_rounds,
        )

        return regions_request
