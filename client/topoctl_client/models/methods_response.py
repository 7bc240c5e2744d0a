from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.method_info import MethodInfo


T = TypeVar("T", bound="MethodsResponse")


@_attrs_define
class MethodsResponse:
    """Every registered method.

    Attributes:
        methods (list[MethodInfo]): The methods, in registration order.
    """

    methods: list[MethodInfo]

    def to_dict(self) -> dict[str, Any]:
        methods = []
        for methods_item_data in self.methods:
            methods_item = methods_item_data.to_dict()
            methods.append(methods_item)

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "methods": methods,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.method_info import MethodInfo

        d = dict(src_dict)
        methods = []
        _methods = d.pop("methods")
        for methods_item_data in _methods:
            methods_item = MethodInfo.from_dict(methods_item_data)

            methods.append(methods_item)

        methods_response = cls(
            methods=methods,
        )

        return methods_response
