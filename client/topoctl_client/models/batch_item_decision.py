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
    from ..models.decision import Decision


T = TypeVar("T", bound="BatchItemDecision")


@_attrs_define
class BatchItemDecision:
    """A batch item that was decided (``kind`` "decision"): status code 200 and its decision.

    Attributes:
        decision (Decision): What to delete (E_d) and add (E_f), the next central node and the evidence.

            Costs and diameters are null when unknown and diameters are null for a disconnected
            graph. When no solver result comes back the answer is still 200, with nothing deleted
            or added, the central node unchanged and costs, diameters and bounds null: status
            NO_SOLUTION_FOUND with limit TIME when the server's hard deadline passed (the solver
            was stopped; more time may help), and status NUMERICAL_ERROR with limit NONE when the
            solver's worker process died (the solver failed rather than ran out of a limit, which
            is what NUMERICAL_ERROR reports; the worker was replaced). ``message`` says which.
        detail (None): Always null for a decided item.
        index (int): Position of the item in the request.
        kind (Literal['decision']): Tells this result from an error.
        status_code (Literal[200]): Always 200.
    """

    decision: Decision
    detail: None
    index: int
    kind: Literal["decision"]
    status_code: Literal[200]

    def to_dict(self) -> dict[str, Any]:
        decision = self.decision.to_dict()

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
        from ..models.decision import Decision

        d = dict(src_dict)
        decision = Decision.from_dict(d.pop("decision"))

        detail = d.pop("detail")

        index = d.pop("index")

        kind = cast(Literal["decision"], d.pop("kind"))
        if kind != "decision":
            raise ValueError(f"kind must match const 'decision', got '{kind}'")

        status_code = cast(Literal[200], d.pop("status_code"))
        if status_code != 200:
            raise ValueError(f"status_code must match const 200, got '{status_code}'")

        batch_item_decision = cls(
            decision=decision,
            detail=detail,
            index=index,
            kind=kind,
            status_code=status_code,
        )

        return batch_item_decision
