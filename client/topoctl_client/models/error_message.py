from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define

T = TypeVar("T", bound="ErrorMessage")


@_attrs_define
class ErrorMessage:
    """A plain error: body too large, too many nodes, solver pool busy, internal error.

    Attributes:
        detail (str): What went wrong, in one sentence.
    """

    detail: str

    def to_dict(self) -> dict[str, Any]:
        detail = self.detail

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "detail": detail,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        detail = d.pop("detail")

        error_message = cls(
            detail=detail,
        )

        return error_message
