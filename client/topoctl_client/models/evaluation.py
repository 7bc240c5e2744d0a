from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.provenance import Provenance


T = TypeVar("T", bound="Evaluation")


@_attrs_define
class Evaluation:
    """What the proposed decision does: costs, connectivity, diameters, central node.

    Attributes:
        budget_met (bool): cost_after_deletion <= budget - budget_margin [C - delta]: the budget is tested on E - E_d,
            as in Algorithm 1; the links added (E_f) are not counted (compare cost_after). Never for a disconnected graph.
        central_node (int | str): A node label: an integer (|label| <= 2**53 - 1) or a string of at most 256 characters.
            1 and "1" are different labels. An integer is written without a fraction or exponent (1, not 1.0, which JSON
            Schema counts as an integer and this service refuses as a number).
        connected_after (bool): Whether (E - E_d) + E_f is connected.
        connected_after_deletion (bool): Whether E - E_d is connected.
        cost_after (float | None): Estimated cost of (E - E_d) + E_f: its links' costs summed; null if not finite (a
            disconnected graph's cost is infinite) or unknown.
        cost_after_deletion (float | None): Estimated cost of E - E_d: its links' costs summed; null if not finite (a
            disconnected graph's cost is infinite) or unknown.
        cost_before (float | None): Estimated cost of E: its links' costs summed; null if not finite (a disconnected
            graph's cost is infinite) or unknown.
        diameter_after (int | None): Hop diameter of (E - E_d) + E_f; null for a disconnected graph or when unknown.
        diameter_after_deletion (int | None): Hop diameter of E - E_d; null for a disconnected graph or when unknown.
        diameter_before (int | None): Hop diameter of E; null for a disconnected graph or when unknown.
        diameter_met (bool): diameter_after_deletion <= diameter_bound.
        fallback_central_node (int | str): A node label: an integer (|label| <= 2**53 - 1) or a string of at most 256
            characters. 1 and "1" are different labels. An integer is written without a fraction or exponent (1, not 1.0,
            which JSON Schema counts as an integer and this service refuses as a number).
        feasible (bool): Connected, within the bound and the budget.
        provenance (Provenance): What produced an answer, so that it can be reproduced.
        violations (list[str]): Why it is not feasible (empty when it is).
    """

    budget_met: bool
    central_node: int | str
    connected_after: bool
    connected_after_deletion: bool
    cost_after: float | None
    cost_after_deletion: float | None
    cost_before: float | None
    diameter_after: int | None
    diameter_after_deletion: int | None
    diameter_before: int | None
    diameter_met: bool
    fallback_central_node: int | str
    feasible: bool
    provenance: Provenance
    violations: list[str]

    def to_dict(self) -> dict[str, Any]:
        budget_met = self.budget_met

        central_node: int | str
        central_node = self.central_node

        connected_after = self.connected_after

        connected_after_deletion = self.connected_after_deletion

        cost_after: float | None
        cost_after = self.cost_after

        cost_after_deletion: float | None
        cost_after_deletion = self.cost_after_deletion

        cost_before: float | None
        cost_before = self.cost_before

        diameter_after: int | None
        diameter_after = self.diameter_after

        diameter_after_deletion: int | None
        diameter_after_deletion = self.diameter_after_deletion

        diameter_before: int | None
        diameter_before = self.diameter_before

        diameter_met = self.diameter_met

        fallback_central_node: int | str
        fallback_central_node = self.fallback_central_node

        feasible = self.feasible

        provenance = self.provenance.to_dict()

        violations = self.violations

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "budget_met": budget_met,
                "central_node": central_node,
                "connected_after": connected_after,
                "connected_after_deletion": connected_after_deletion,
                "cost_after": cost_after,
                "cost_after_deletion": cost_after_deletion,
                "cost_before": cost_before,
                "diameter_after": diameter_after,
                "diameter_after_deletion": diameter_after_deletion,
                "diameter_before": diameter_before,
                "diameter_met": diameter_met,
                "fallback_central_node": fallback_central_node,
                "feasible": feasible,
                "provenance": provenance,
                "violations": violations,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.provenance import Provenance

        d = dict(src_dict)
        budget_met = d.pop("budget_met")

        def _parse_central_node(data: object) -> int | str:
            return cast(int | str, data)

        central_node = _parse_central_node(d.pop("central_node"))

        connected_after = d.pop("connected_after")

        connected_after_deletion = d.pop("connected_after_deletion")

        def _parse_cost_after(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        cost_after = _parse_cost_after(d.pop("cost_after"))

        def _parse_cost_after_deletion(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        cost_after_deletion = _parse_cost_after_deletion(d.pop("cost_after_deletion"))

        def _parse_cost_before(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        cost_before = _parse_cost_before(d.pop("cost_before"))

        def _parse_diameter_after(data: object) -> int | None:
            if data is None:
                return data
            return cast(int | None, data)

        diameter_after = _parse_diameter_after(d.pop("diameter_after"))

        def _parse_diameter_after_deletion(data: object) -> int | None:
            if data is None:
                return data
            return cast(int | None, data)

        diameter_after_deletion = _parse_diameter_after_deletion(
            d.pop("diameter_after_deletion")
        )

        def _parse_diameter_before(data: object) -> int | None:
            if data is None:
                return data
            return cast(int | None, data)

        diameter_before = _parse_diameter_before(d.pop("diameter_before"))

        diameter_met = d.pop("diameter_met")

        def _parse_fallback_central_node(data: object) -> int | str:
            return cast(int | str, data)

        fallback_central_node = _parse_fallback_central_node(
            d.pop("fallback_central_node")
        )

        feasible = d.pop("feasible")

        provenance = Provenance.from_dict(d.pop("provenance"))

        violations = cast(list[str], d.pop("violations"))

        evaluation = cls(
            budget_met=budget_met,
            central_node=central_node,
            connected_after=connected_after,
            connected_after_deletion=connected_after_deletion,
            cost_after=cost_after,
            cost_after_deletion=cost_after_deletion,
            cost_before=cost_before,
            diameter_after=diameter_after,
            diameter_after_deletion=diameter_after_deletion,
            diameter_before=diameter_before,
            diameter_met=diameter_met,
            fallback_central_node=fallback_central_node,
            feasible=feasible,
            provenance=provenance,
            violations=violations,
        )

        return evaluation
