from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.link_score_options import LinkScoreOptions
    from ..models.problem import Problem


T = TypeVar("T", bound="LinkScoresRequest")


@_attrs_define
class LinkScoresRequest:
    """A problem, and the scoring options of the decision its scores are for.

    Attributes:
        problem (Problem): One decision period: nodes, base and candidate links, central node, regions.
        options (LinkScoreOptions | Unset): The options that change a link's scores (null means the default, as for
            decisions).
    """

    problem: Problem
    options: LinkScoreOptions | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        problem = self.problem.to_dict()

        options: dict[str, Any] | Unset = UNSET
        if not isinstance(self.options, Unset):
            options = self.options.to_dict()

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "problem": problem,
            }
        )
        if options is not UNSET:
            field_dict["options"] = options

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.link_score_options import LinkScoreOptions
        from ..models.problem import Problem

        d = dict(src_dict)
        problem = Problem.from_dict(d.pop("problem"))

        _options = d.pop("options", UNSET)
        options: LinkScoreOptions | Unset
        if isinstance(_options, Unset):
            options = UNSET
        else:
            options = LinkScoreOptions.from_dict(_options)

        link_scores_request = cls(
            problem=problem,
            options=options,
        )

        return link_scores_request
