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
        busy (int): Slots running a call now.
        pool_size (int): Solver slots (worker processes).
        replacing (int): Slots whose worker is being replaced.
        status (ReadinessStatus): 'ready': a slot can take a call (some may be being replaced, see replacing);
            'starting': the pool is not up yet; 'replacing': every worker is being replaced after a death or an overrun
            deadline, or a replacement keeps failing.
        waiting (int): Calls waiting for a free slot.
    """

    busy: int
    pool_size: int
    replacing: int
    status: ReadinessStatus
    waiting: int

    def to_dict(self) -> dict[str, Any]:
        busy = self.busy

        pool_size = self.pool_size

        replacing = self.replacing

        status = self.status.value

        waiting = self.waiting

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "busy": busy,
                "pool_size": pool_size,
                "replacing": replacing,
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

        replacing = d.pop("replacing")

        status = ReadinessStatus(d.pop("status"))

        waiting = d.pop("waiting")

        readiness = cls(
            busy=busy,
            pool_size=pool_size,
            replacing=replacing,
            status=status,
            waiting=waiting,
        )

        return readiness
