from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.decision import Decision
    from ..models.field_error import FieldError


T = TypeVar("T", bound="BatchItemResult")


@_attrs_define
class BatchItemResult:
    """The answer to one batch item: the status code it would get alone, and its body.

    Attributes:
        index (int): Position of the item in the request.
        status_code (int): 200, or the error status (413, 422, 503, 500).
        decision (Decision | None | Unset):
        detail (list[FieldError] | None | str | Unset): Validation errors (422) or an error message (other codes).
    """

    index: int
    status_code: int
    decision: Decision | None | Unset = UNSET
    detail: list[FieldError] | None | str | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.decision import Decision

        index = self.index

        status_code = self.status_code

        decision: dict[str, Any] | None | Unset
        if isinstance(self.decision, Unset):
            decision = UNSET
        elif isinstance(self.decision, Decision):
            decision = self.decision.to_dict()
        else:
            decision = self.decision

        detail: list[dict[str, Any]] | None | str | Unset
        if isinstance(self.detail, Unset):
            detail = UNSET
        elif isinstance(self.detail, list):
            detail = []
            for detail_type_0_item_data in self.detail:
                detail_type_0_item = detail_type_0_item_data.to_dict()
                detail.append(detail_type_0_item)

        else:
            detail = self.detail

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "index": index,
                "status_code": status_code,
            }
        )
        if decision is not UNSET:
            field_dict["decision"] = decision
        if detail is not UNSET:
            field_dict["detail"] = detail

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.decision import Decision
        from ..models.field_error import FieldError

        d = dict(src_dict)
        index = d.pop("index")

        status_code = d.pop("status_code")

        def _parse_decision(data: object) -> Decision | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                decision_type_0 = Decision.from_dict(data)

                return decision_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(Decision | None | Unset, data)

        decision = _parse_decision(d.pop("decision", UNSET))

        def _parse_detail(data: object) -> list[FieldError] | None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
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
            return cast(list[FieldError] | None | str | Unset, data)

        detail = _parse_detail(d.pop("detail", UNSET))

        batch_item_result = cls(
            index=index,
            status_code=status_code,
            decision=decision,
            detail=detail,
        )

        return batch_item_result
