from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

T = TypeVar("T", bound="DecisionDetails")


@_attrs_define
class DecisionDetails:
    """What the method reports of its own work (nodes as labels): milp its formulation, rounds and cuts, presolve ('mst'
    when no model was built), and per formulation lp_rounds, mip_rounds, diameter_cuts, directed_cuts (covering),
    aggregated, strict, sources (layered), variables, depth, centre (center); relaxation its lp_bound, mst_bound,
    sources, source_mode and rounds; mst_diameter its swaps; empty for the others and when no solver result came back.

    """

    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        decision_details = cls()

        decision_details.additional_properties = d
        return decision_details

    @property
    def additional_keys(self) -> list[str]:
        return list(self.additional_properties.keys())

    def __getitem__(self, key: str) -> Any:
        return self.additional_properties[key]

    def __setitem__(self, key: str, value: Any) -> None:
        self.additional_properties[key] = value

    def __delitem__(self, key: str) -> None:
        del self.additional_properties[key]

    def __contains__(self, key: str) -> bool:
        return key in self.additional_properties
