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
    from ..models.versions import Versions


T = TypeVar("T", bound="VersionInfo")


@_attrs_define
class VersionInfo:
    """The API version and the versions of everything the service runs on.

    Attributes:
        api (Literal['v1']): The API version, the paths' prefix.
        versions (Versions): Versions of topoctl, Python and the libraries an answer depends on.
    """

    api: Literal["v1"]
    versions: Versions

    def to_dict(self) -> dict[str, Any]:
        api = self.api

        versions = self.versions.to_dict()

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "api": api,
                "versions": versions,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.versions import Versions

        d = dict(src_dict)
        api = cast(Literal["v1"], d.pop("api"))
        if api != "v1":
            raise ValueError(f"api must match const 'v1', got '{api}'")

        versions = Versions.from_dict(d.pop("versions"))

        version_info = cls(
            api=api,
            versions=versions,
        )

        return version_info
