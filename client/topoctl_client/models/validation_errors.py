from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.field_error import FieldError


T = TypeVar("T", bound="ValidationErrors")


@_attrs_define
class ValidationErrors:
    """A 422 answer: every error names the offending field in ``loc``.

    Attributes:
        detail (list[FieldError]): Every schema error found, one per field; a request that meets the schema gets the
            first error of its options, else of the problem's consistency checks.
    """

    detail: list[FieldError]

    def to_dict(self) -> dict[str, Any]:
        detail = []
        for detail_item_data in self.detail:
            detail_item = detail_item_data.to_dict()
            detail.append(detail_item)

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "detail": detail,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.field_error import FieldError

        d = dict(src_dict)
        detail = []
        _detail = d.pop("detail")
        for detail_item_data in _detail:
            detail_item = FieldError.from_dict(detail_item_data)

            detail.append(detail_item)

        validation_errors = cls(
            detail=detail,
        )

        return validation_errors
