from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define

from ..models.readiness_status import ReadinessStatus

T = TypeVar("T", bound="Readiness")


@_attrs_define
class Readiness:
    """Whether the solver pool is warm, and how loaded it is.

    Attributes:
        busy (int):
        pool_size (int):
        status (ReadinessStatus):
        waiting (int):
    """

    busy: int
    pool_size: int
    status: ReadinessStatus
    waiting: int

    def to_dict(self) -> dict[str, Any]:
        busy = self.busy

        pool_size = self.pool_size

        status = self.status.value

        waiting = self.waiting

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "busy": busy,
                "pool_size": pool_size,
                "status": status,
                "waiting": waiting,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        busy = d.pop("busy")

        pool_size = d.pop("pool_size")

        status = ReadinessStatus(d.pop("status"))

        waiting = d.pop("waiting")

        readiness = cls(
            busy=busy,
            pool_size=pool_size,
            status=status,
            waiting=waiting,
        )

        return readiness
