from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..models.method import Method
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.options import Options
    from ..models.problem import Problem


T = TypeVar("T", bound="EvaluateRequest")


@_attrs_define
class EvaluateRequest:
    """A problem and a proposed decision (E_d, E_f) to score.

    Attributes:
        problem (Problem): One decision period: nodes, base and candidate links, central node, regions.
        added_links (list[list[int | str]] | Unset): E_f (candidate links).
        deleted_links (list[list[int | str]] | Unset): E_d (base links).
        method (Method | None | Unset): The method whose options `options` may carry: a decision's `method`, to score
            its proposal with the decision's own `options` (checked as for that method). Without it only the scoring options
            (reading, score_method, score_samples, seed) and central_node_rule are accepted.
        options (Options | Unset): Every option of every method; give only those the chosen method takes.
    """

    problem: Problem
    added_links: list[list[int | str]] | Unset = UNSET
    deleted_links: list[list[int | str]] | Unset = UNSET
    method: Method | None | Unset = UNSET
    options: Options | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        problem = self.problem.to_dict()

        added_links: list[list[int | str]] | Unset = UNSET
        if not isinstance(self.added_links, Unset):
            added_links = []
            for added_links_item_data in self.added_links:
                added_links_item = []
                for componentsschemas_link_item_data in added_links_item_data:
                    componentsschemas_link_item: int | str
                    componentsschemas_link_item = componentsschemas_link_item_data
                    added_links_item.append(componentsschemas_link_item)

                added_links.append(added_links_item)

        deleted_links: list[list[int | str]] | Unset = UNSET
        if not isinstance(self.deleted_links, Unset):
            deleted_links = []
            for deleted_links_item_data in self.deleted_links:
                deleted_links_item = []
                for componentsschemas_link_item_data in deleted_links_item_data:
                    componentsschemas_link_item: int | str
                    componentsschemas_link_item = componentsschemas_link_item_data
                    deleted_links_item.append(componentsschemas_link_item)

                deleted_links.append(deleted_links_item)

        method: None | str | Unset
        if isinstance(self.method, Unset):
            method = UNSET
        elif isinstance(self.method, Method):
            method = self.method.value
        else:
            method = self.method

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
        if method is not UNSET:
            field_dict["method"] = method
        if options is not UNSET:
            field_dict["options"] = options

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.options import Options
        from ..models.problem import Problem

        d = dict(src_dict)
        problem = Problem.from_dict(d.pop("problem"))

        _added_links = d.pop("added_links", UNSET)
        added_links: list[list[int | str]] | Unset = UNSET
        if _added_links is not UNSET:
            added_links = []
            for added_links_item_data in _added_links:
                added_links_item = []
                _added_links_item = added_links_item_data
                for componentsschemas_link_item_data in _added_links_item:

                    def _parse_componentsschemas_link_item(data: object) -> int | str:
                        return cast(int | str, data)

                    componentsschemas_link_item = _parse_componentsschemas_link_item(
                        componentsschemas_link_item_data
                    )

                    added_links_item.append(componentsschemas_link_item)

                added_links.append(added_links_item)

        _deleted_links = d.pop("deleted_links", UNSET)
        deleted_links: list[list[int | str]] | Unset = UNSET
        if _deleted_links is not UNSET:
            deleted_links = []
            for deleted_links_item_data in _deleted_links:
                deleted_links_item = []
                _deleted_links_item = deleted_links_item_data
                for componentsschemas_link_item_data in _deleted_links_item:

                    def _parse_componentsschemas_link_item(data: object) -> int | str:
                        return cast(int | str, data)

                    componentsschemas_link_item = _parse_componentsschemas_link_item(
                        componentsschemas_link_item_data
                    )

                    deleted_links_item.append(componentsschemas_link_item)

                deleted_links.append(deleted_links_item)

        def _parse_method(data: object) -> Method | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                method_type_0 = Method(data)

                return method_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(Method | None | Unset, data)

        method = _parse_method(d.pop("method", UNSET))

        _options = d.pop("options", UNSET)
        options: Options | Unset
        if isinstance(_options, Unset):
            options = UNSET
        else:
            options = Options.from_dict(_options)

        evaluate_request = cls(
            problem=problem,
            added_links=added_links,
            deleted_links=deleted_links,
            method=method,
            options=options,
        )

        return evaluate_request
