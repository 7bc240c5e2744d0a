from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.report import Report


T = TypeVar("T", bound="RegionsRequestReports")


@_attrs_define
class RegionsRequestReports:
    """Latest report of every node but the central node (a report of the central node is a 422: its position is
    central_position), keyed by the node label as a string (JSON object keys are strings).

    """

    additional_properties: dict[str, Report] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:

        field_dict: dict[str, Any] = {}
        for prop_name, prop in self.additional_properties.items():
            field_dict[prop_name] = prop.to_dict()

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.report import Report

        d = dict(src_dict)
        regions_request_reports = cls()

        additional_properties = {}
        for prop_name, prop_dict in d.items():
            additional_property = Report.from_dict(prop_dict)

            additional_properties[prop_name] = additional_property

        regions_request_reports.additional_properties = additional_properties
        return regions_request_reports

    @property
    def additional_keys(self) -> list[str]:
        return list(self.additional_properties.keys())

    def __getitem__(self, key: str) -> Report:
        return self.additional_properties[key]

    def __setitem__(self, key: str, value: Report) -> None:
        self.additional_properties[key] = value

    def __delitem__(self, key: str) -> None:
        del self.additional_properties[key]

    def __contains__(self, key: str) -> bool:
        return key in self.additional_properties
