from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

if TYPE_CHECKING:
    from ..models.versions import Versions


T = TypeVar("T", bound="Provenance")


@_attrs_define
class Provenance:
    """What produced an answer, so that it can be reproduced.

    Attributes:
        input_hash (str): sha256 of the canonical JSON of the input (problem, method, every option with defaults filled
            in).
        method (str): The method, or 'evaluate' / 'regions' / 'scores'.
        seed (int | None): Seed of the random choices (null when none).
        versions (Versions): Versions of topoctl, Python and the libraries an answer depends on.
    """

    input_hash: str
    method: str
    seed: int | None
    versions: Versions

    def to_dict(self) -> dict[str, Any]:
        input_hash = self.input_hash

        method = self.method

        seed: int | None
        seed = self.seed

        versions = self.versions.to_dict()

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "input_hash": input_hash,
                "method": method,
                "seed": seed,
                "versions": versions,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.versions import Versions

        d = dict(src_dict)
        input_hash = d.pop("input_hash")

        method = d.pop("method")

        def _parse_seed(data: object) -> int | None:
            if data is None:
                return data
            return cast(int | None, data)

        seed = _parse_seed(d.pop("seed"))

        versions = Versions.from_dict(d.pop("versions"))

        provenance = cls(
            input_hash=input_hash,
            method=method,
            seed=seed,
            versions=versions,
        )

        return provenance
