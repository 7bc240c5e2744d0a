from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.batch_item_decision import BatchItemDecision
    from ..models.batch_item_error import BatchItemError


T = TypeVar("T", bound="DecisionBatchResponse")


@_attrs_define
class DecisionBatchResponse:
    """One result per item, in order.

    Attributes:
        items (list[BatchItemDecision | BatchItemError]): One result per request item, in the request's order.
    """

    items: list[BatchItemDecision | BatchItemError]

    def to_dict(self) -> dict[str, Any]:
        from ..models.batch_item_decision import BatchItemDecision

        items = []
        for items_item_data in self.items:
            items_item: dict[str, Any]
            if isinstance(items_item_data, BatchItemDecision):
                items_item = items_item_data.to_dict()
            else:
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
        from ..models.batch_item_decision import BatchItemDecision
        from ..models.batch_item_error import BatchItemError

        d = dict(src_dict)
        items = []
        _items = d.pop("items")
        for items_item_data in _items:

            def _parse_items_item(data: object) -> BatchItemDecision | BatchItemError:
                try:
                    if not isinstance(data, dict):
                        raise TypeError()
                    items_item_type_0 = BatchItemDecision.from_dict(data)

                    return items_item_type_0
                except (TypeError, ValueError, AttributeError, KeyError):
                    pass
                if not isinstance(data, dict):
                    raise TypeError()
                items_item_type_1 = BatchItemError.from_dict(data)

                return items_item_type_1

            items_item = _parse_items_item(items_item_data)

            items.append(items_item)

        decision_batch_response = cls(
            items=items,
        )

        return decision_batch_response
