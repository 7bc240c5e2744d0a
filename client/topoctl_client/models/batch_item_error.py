from __future__ import annotations

from collections.abc import Mapping
from typing import (
    TYPE_CHECKING,
    Any,
    Literal,
    Self,
    TypeVar,
    cast,
)

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.field_error import FieldError


T = TypeVar("T", bound="BatchItemError")


@_attrs_define
class BatchItemError:
    """A batch item that was not decided (``kind`` "error"): its status code and detail.

    Attributes:
        decision (None): Always null for an error.
        detail (list[FieldError] | str): Validation errors (422) or an error message (other codes).
        index (int): Position of the item in the request.
        kind (Literal['error']): Tells this result from a decision.
        status_code (int): The status the item would get alone: 413, 422, 503 or 500.
    """

    decision: None
    detail: list[FieldError] | str
    index: int
    kind: Literal["error"]
    status_code: int

    def to_dict(self) -> dict[str, Any]:
        decision = self.decision

        detail: list[dict[str, Any]] | str
        if isinstance(self.detail, list):
            detail = []
            for detail_type_0_item_data in self.detail:
                detail_type_0_item = detail_type_0_item_data.to_dict()
                detail.append(detail_type_0_item)

        else:
            detail = self.detail

        index = self.index

        kind = self.kind

        status_code = self.status_code

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "decision": decision,
                "detail": detail,
                "index": index,
                "kind": kind,
                "status_code": status_code,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.field_error import FieldError

        d = dict(src_dict)
        decision = d.pop("decision")

        def _parse_detail(data: object) -> list[FieldError] | str:
            try:
                if not isinstance(data, list):
                    raise TypeError()
                detail_type_0 = []
                _detail_type_0 = data
                for detail_type_0_item_data in _detail_type_0:
                    detail_type_0_item = FieldError.from_dict(detail_type_0_item_data)

                    detail_type_0.append(detail_type_0_item)

                return detail_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[FieldError] | str, data)

        detail = _parse_detail(d.pop("detail"))

        index = d.pop("index")

        kind = cast(Literal["error"], d.pop("kind"))
        if kind != "error":
            raise ValueError(f"kind must match const 'error', got '{kind}'")

        status_code = d.pop("status_code")

        batch_item_error = cls(
            decision=decision,
            detail=detail,
            index=index,
            kind=kind,
            status_code=status_code,
        )

        return batch_item_error
