from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.candidate_link_score import CandidateLinkScore
    from ..models.link_score import LinkScore
    from ..models.link_scores_response_options import LinkScoresResponseOptions
    from ..models.provenance import Provenance


T = TypeVar("T", bound="LinkScoresResponse")


@_attrs_define
class LinkScoresResponse:
    """Every link's scores: the numbers POST /v1/decisions decides from, for the same options.

    Attributes:
        alpha (float): The risk score's threshold [alpha] (problem.parameters).
        candidate_links (list[CandidateLinkScore]): Every candidate link in the order of problem.candidate_links,
            without those equal to a base link (ignored: they are in the graph already).
        links (list[LinkScore]): Every base link, in the order of problem.links.
        options (LinkScoresResponseOptions): The scoring options used, defaults filled in.
        provenance (Provenance): What produced an answer, so that it can be reproduced.
        rho_m (float): The stretch threshold [rho_m] (problem.parameters).
    """

    alpha: float
    candidate_links: list[CandidateLinkScore]
    links: list[LinkScore]
    options: LinkScoresResponseOptions
    provenance: Provenance
    rho_m: float

    def to_dict(self) -> dict[str, Any]:
        alpha = self.alpha

        candidate_links = []
        for candidate_links_item_data in self.candidate_links:
            candidate_links_item = candidate_links_item_data.to_dict()
            candidate_links.append(candidate_links_item)

        links = []
        for links_item_data in self.links:
            links_item = links_item_data.to_dict()
            links.append(links_item)

        options = self.options.to_dict()

        provenance = self.provenance.to_dict()

        rho_m = self.rho_m

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "alpha": alpha,
                "candidate_links": candidate_links,
                "links": links,
                "options": options,
                "provenance": provenance,
                "rho_m": rho_m,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.candidate_link_score import CandidateLinkScore
        from ..models.link_score import LinkScore
        from ..models.link_scores_response_options import LinkScoresResponseOptions
        from ..models.provenance import Provenance

        d = dict(src_dict)
        alpha = d.pop("alpha")

        candidate_links = []
        _candidate_links = d.pop("candidate_links")
        for candidate_links_item_data in _candidate_links:
            candidate_links_item = CandidateLinkScore.from_dict(
                candidate_links_item_data
            )

            candidate_links.append(candidate_links_item)

        links = []
        _links = d.pop("links")
        for links_item_data in _links:
            links_item = LinkScore.from_dict(links_item_data)

            links.append(links_item)

        options = LinkScoresResponseOptions.from_dict(d.pop("options"))

        provenance = Provenance.from_dict(d.pop("provenance"))

        rho_m = d.pop("rho_m")

        link_scores_response = cls(
            alpha=alpha,
            candidate_links=candidate_links,
            links=links,
            options=options,
            provenance=provenance,
            rho_m=rho_m,
        )

        return link_scores_response
