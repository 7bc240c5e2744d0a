from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.decision_request import DecisionRequest


T = TypeVar("T", bound="DecisionBatchRequest")


@_attrs_define
class DecisionBatchRequest:
    """Many decision requests; each item is validated and answered on its own.

    Attributes:
        items (list[DecisionRequest]): At most the server's max_batch items (default 64); more is a 413.
    """

    items: list[DecisionRequest]

    def to_dict(self) -> dict[str, Any]:
        items = []
        for items_item_data in self.items:
            items_item = items_item_data.to_dict()
            items.append(items_item)

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "items": items,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.decision_request import DecisionRequest

        d = dict(src_dict)
        items = []
        _items = d.pop("items")
        for items_item_data in _items:
            items_item = DecisionRequest.from_dict(items_item_data)

            items.append(items_item)

        decision_batch_request = cls(
            items=items,
        )

        return decision_batch_request
