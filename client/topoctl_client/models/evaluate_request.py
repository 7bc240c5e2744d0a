from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.problem import Problem
    from ..models.scoring_options import ScoringOptions


T = TypeVar("T", bound="EvaluateRequest")


@_attrs_define
class EvaluateRequest:
    """A problem and a proposed decision (E_d, E_f) to score.

    Attributes:
        problem (Problem): One decision period: nodes, base and candidate links, central node, regions.
        added_links (list[list[int | str]] | Unset): E_f (candidate links).
        deleted_links (list[list[int | str]] | Unset): E_d (base links).
        options (ScoringOptions | Unset): Options that change how links are scored, and the central node rule.
    """

    problem: Problem
    added_links: list[list[int | str]] | Unset = UNSET
    deleted_links: list[list[int | str]] | Unset = UNSET
    options: ScoringOptions | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        problem = self.problem.to_dict()

        added_links: list[list[int | str]] | Unset = UNSET
        if not isinstance(self.added_links, Unset):
            added_links = []
            for added_links_item_data in self.added_links:
                added_links_item = []
                for added_links_item_item_data in added_links_item_data:
                    added_links_item_item: int | str
                    added_links_item_item = added_links_item_item_data
                    added_links_item.append(added_links_item_item)

                added_links.append(added_links_item)

        deleted_links: list[list[int | str]] | Unset = UNSET
        if not isinstance(self.deleted_links, Unset):
            deleted_links = []
            for deleted_links_item_data in self.deleted_links:
                deleted_links_item = []
                for deleted_links_item_item_data in deleted_links_item_data:
                    deleted_links_item_item: int | str
                    deleted_links_item_item = deleted_links_item_item_data
                    deleted_links_item.append(deleted_links_item_item)

                deleted_links.append(deleted_links_item)

        options: dict[str, Any] | Unset = UNSET
        if not isinstance(self.options, Unset):
            options = self.options.to_dict()

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "problem": problem,
            }
        )
        if added_links is not UNSET:
            field_dict["added_links"] = added_links
        if deleted_links is not UNSET:
            field_dict["deleted_links"] = deleted_links
        if options is not UNSET:
            field_dict["options"] = options

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.problem import Problem
        from ..models.scoring_options import ScoringOptions

        d = dict(src_dict)
        problem = Problem.from_dict(d.pop("problem"))

        _added_links = d.pop("added_links", UNSET)
        added_links: list[list[int | str]] | Unset = UNSET
        if _added_links is not UNSET:
            added_links = []
            for added_links_item_data in _added_links:
                added_links_item = []
                _added_links_item = added_links_item_data
                for added_links_item_item_data in _added_links_item:

                    def _parse_added_links_item_item(data: object) -> int | str:
                        return cast(int | str, data)

                    added_links_item_item = _parse_added_links_item_item(
                        added_links_item_item_data
                    )

                    added_links_item.append(added_links_item_item)

                added_links.append(added_links_item)

        _deleted_links = d.pop("deleted_links", UNSET)
        deleted_links: list[list[int | str]] | Unset = UNSET
        if _deleted_links is not UNSET:
            deleted_links = []
            for deleted_links_item_data in _deleted_links:
                deleted_links_item = []
                _deleted_links_item = deleted_links_item_data
                for deleted_links_item_item_data in _deleted_links_item:

                    def _parse_deleted_links_item_item(data: object) -> int | str:
                        return cast(int | str, data)

                    deleted_links_item_item = _parse_deleted_links_item_item(
                        deleted_links_item_item_data
                    )

                    deleted_links_item.append(deleted_links_item_item)

                deleted_links.append(deleted_links_item)

        _options = d.pop("options", UNSET)
        options: ScoringOptions | Unset
        if isinstance(_options, Unset):
            options = UNSET
        else:
            options = ScoringOptions.from_dict(_options)

        evaluate_request = cls(
            problem=problem,
            added_links=added_links,
            deleted_links=deleted_links,
            options=options,
        )

        return evaluate_request
