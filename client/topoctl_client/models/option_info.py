from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..models.option_info_type import OptionInfoType
from ..types import UNSET, Unset

T = TypeVar("T", bound="OptionInfo")


@_attrs_define
class OptionInfo:
    """One option of a method, from the registry.

    Attributes:
        default (bool | float | int | None | str): The value taken when the option is not given.
        description (str): What the option does.
        name (str): The option's name, as a key of the request's options.
        nullable (bool): Whether null is a meaningful value.
        type_ (OptionInfoType): The JSON type of its value.
        choices (list[bool | float | int | None | str] | None | Unset): The values allowed, when only some are (null:
            any of its type).
        maximum (float | None | Unset): The service's cap, when it has one.
        minimum (float | None | Unset): The least value, when it has one.
    """

    default: bool | float | int | None | str
    description: str
    name: str
    nullable: bool
    type_: OptionInfoType
    choices: list[bool | float | int | None | str] | None | Unset = UNSET
    maximum: float | None | Unset = UNSET
    minimum: float | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        default: bool | float | int | None | str
        default = self.default

        description = self.description

        name = self.name

        nullable = self.nullable

        type_ = self.type_.value

        choices: list[bool | float | int | None | str] | None | Unset
        if isinstance(self.choices, Unset):
            choices = UNSET
        elif isinstance(self.choices, list):
            choices = []
            for choices_type_0_item_data in self.choices:
                choices_type_0_item: bool | float | int | None | str
                choices_type_0_item = choices_type_0_item_data
                choices.append(choices_type_0_item)

        else:
            choices = self.choices

        maximum: float | None | Unset
        if isinstance(self.maximum, Unset):
            maximum = UNSET
        else:
            maximum = self.maximum

        minimum: float | None | Unset
        if isinstance(self.minimum, Unset):
            minimum = UNSET
        else:
            minimum = self.minimum

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "default": default,
                "description": description,
                "name": name,
                "nullable": nullable,
                "type": type_,
            }
        )
        if choices is not UNSET:
            field_dict["choices"] = choices
        if maximum is not UNSET:
            field_dict["maximum"] = maximum
        if minimum is not UNSET:
            field_dict["minimum"] = minimum

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)

        def _parse_default(data: object) -> bool | float | int | None | str:
            if data is None:
                return data
            return cast(bool | float | int | None | str, data)

        default = _parse_default(d.pop("default"))

        description = d.pop("description")

        name = d.pop("name")

        nullable = d.pop("nullable")

        type_ = OptionInfoType(d.pop("type"))

        def _parse_choices(
            data: object,
        ) -> list[bool | float | int | None | str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                choices_type_0 = []
                _choices_type_0 = data
                for choices_type_0_item_data in _choices_type_0:

                    def _parse_choices_type_0_item(
                        data: object,
                    ) -> bool | float | int | None | str:
                        if data is None:
                            return data
                        return cast(bool | float | int | None | str, data)

                    choices_type_0_item = _parse_choices_type_0_item(
                        choices_type_0_item_data
                    )

                    choices_type_0.append(choices_type_0_item)

                return choices_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[bool | float | int | None | str] | None | Unset, data)

        choices = _parse_choices(d.pop("choices", UNSET))

        def _parse_maximum(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        maximum = _parse_maximum(d.pop("maximum", UNSET))

        def _parse_minimum(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        minimum = _parse_minimum(d.pop("minimum", UNSET))

        option_info = cls(
            default=default,
            description=description,
            name=name,
            nullable=nullable,
            type_=type_,
            choices=choices,
            maximum=maximum,
            minimum=minimum,
        )

        return option_info
