from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.field_error_ctx_type_0 import FieldErrorCtxType0


T = TypeVar("T", bound="FieldError")


@_attrs_define
class FieldError:
    """One validation error, in the shape of FastAPI's 422 answers.

    Attributes:
        loc (list[int | str]): Path of the offending field.
        msg (str): What is wrong with the field.
        type_ (str): A machine-readable error kind: pydantic's (e.g. 'missing') or this service's: 'invalid_problem',
            'unknown_method', 'unknown_option' (a name the method does not take), 'invalid_option' (a value it does not
            take, or values that do not go together).
        ctx (FieldErrorCtxType0 | None | Unset): The values the check compared with (e.g. {'gt': 0}), when it has any.
    """

    loc: list[int | str]
    msg: str
    type_: str
    ctx: FieldErrorCtxType0 | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.field_error_ctx_type_0 import FieldErrorCtxType0

        loc = []
        for loc_item_data in self.loc:
            loc_item: int | str
            loc_item = loc_item_data
            loc.append(loc_item)

        msg = self.msg

        type_ = self.type_

        ctx: dict[str, Any] | None | Unset
        if isinstance(self.ctx, Unset):
            ctx = UNSET
        elif isinstance(self.ctx, FieldErrorCtxType0):
            ctx = self.ctx.to_dict()
        else:
            ctx = self.ctx

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "loc": loc,
                "msg": msg,
                "type": type_,
            }
        )
        if ctx is not UNSET:
            field_dict["ctx"] = ctx

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.field_error_ctx_type_0 import FieldErrorCtxType0

        d = dict(src_dict)
        loc = []
        _loc = d.pop("loc")
        for loc_item_data in _loc:

            def _parse_loc_item(data: object) -> int | str:
                return cast(int | str, data)

            loc_item = _parse_loc_item(loc_item_data)

            loc.append(loc_item)

        msg = d.pop("msg")

        type_ = d.pop("type")

        def _parse_ctx(data: object) -> FieldErrorCtxType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                ctx_type_0 = FieldErrorCtxType0.from_dict(data)

                return ctx_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(FieldErrorCtxType0 | None | Unset, data)

        ctx = _parse_ctx(d.pop("ctx", UNSET))

        field_error = cls(
            loc=loc,
            msg=msg,
            type_=type_,
            ctx=ctx,
        )

        return field_error
