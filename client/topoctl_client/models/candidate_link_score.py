from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define

T = TypeVar("T", bound="CandidateLinkScore")


@_attrs_define
class CandidateLinkScore:
    """A candidate link's scores; the greedy adds it when confidence_score >= 1 - p.

    Attributes:
        confidence_score (float): P<(rho_m): the share of the link's distance set below rho_m R.
        estimated_cost (float): c_max R (1 - rho_m) P>(rho_m), the cost the methods minimise and test.
        link (list[int | str]): A link between two distinct nodes, [u, v] (unordered).
        stretch_probability (float): P>(rho_m): the share of the link's distance set in (rho_m R, R] over its share in
            [0, R] (1 when no distance within R is possible); it weighs the estimated cost.
    """

    confidence_score: float
    estimated_cost: float
    link: list[int | str]
    stretch_probability: float

    def to_dict(self) -> dict[str, Any]:
        confidence_score = self.confidence_score

        estimated_cost = self.estimated_cost

        link = []
        for componentsschemas_link_item_data in self.link:
            componentsschemas_link_item: int | str
            componentsschemas_link_item = componentsschemas_link_item_data
            link.append(componentsschemas_link_item)

        stretch_probability = self.stretch_probability

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "confidence_score": confidence_score,
                "estimated_cost": estimated_cost,
                "link": link,
                "stretch_probability": stretch_probability,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        confidence_score = d.pop("confidence_score")

        estimated_cost = d.pop("estimated_cost")

        link = []
        _link = d.pop("link")
        for componentsschemas_link_item_data in _link:

            def _parse_componentsschemas_link_item(data: object) -> int | str:
                return cast(int | str, data)

            componentsschemas_link_item = _parse_componentsschemas_link_item(
                componentsschemas_link_item_data
            )

            link.append(componentsschemas_link_item)

        stretch_probability = d.pop("stretch_probability")

        candidate_link_score = cls(
            confidence_score=confidence_score,
            estimated_cost=estimated_cost,
            link=link,
            stretch_probability=stretch_probability,
        )

        return candidate_link_score
