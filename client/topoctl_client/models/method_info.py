from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.option_info import OptionInfo


T = TypeVar("T", bound="MethodInfo")


@_attrs_define
class MethodInfo:
    """A registered method and its options (common ones first).

    Attributes:
        name (str): The method's name, as the request's method.
        options (list[OptionInfo]): Every option it takes.
        summary (str): What the method is, in one line.
        time_limit (bool): Whether the method takes a time limit.
    """

    name: str
    options: list[OptionInfo]
    summary: str
    time_limit: bool

    def to_dict(self) -> dict[str, Any]:
        name = self.name

        options = []
        for options_item_data in self.options:
            options_item = options_item_data.to_dict()
            options.append(options_item)

        summary = self.summary

        time_limit = self.time_limit

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "name": name,
                "options": options,
                "summary": summary,
                "time_limit": time_limit,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.option_info import OptionInfo

        d = dict(src_dict)
        name = d.pop("name")

        options = []
        _options = d.pop("options")
        for options_item_data in _options:
            options_item = OptionInfo.from_dict(options_item_data)

            options.append(options_item)

        summary = d.pop("summary")

        time_limit = d.pop("time_limit")

        method_info = cls(
            name=name,
            options=options,
            summary=summary,
            time_limit=time_limit,
        )

        return method_info
