from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..models.reading import Reading
from ..models.score_method import ScoreMethod
from ..types import UNSET, Unset

T = TypeVar("T", bound="LinkScoreOptions")


@_attrs_define
class LinkScoreOptions:
    """The options that change a link's scores (null means the default, as for decisions).

    Attributes:
        reading (None | Reading | Unset): Reading of the score measure: 'uniform' or 'interval'. Default 'uniform'.
        score_method (None | ScoreMethod | Unset): 'exact' closed forms (balls) / smoothed QMC estimates (intersections
            of balls), or the paper's 'montecarlo'; reading='uniform' only (the interval reading needs no samples: closed
            forms for balls, certified d_min and best-found d_max for intersections). Default 'exact'.
        score_samples (int | None | Unset): Samples per region (exact, intersections) or per link (montecarlo). Default
            512.
        seed (int | None | Unset): Seed of every random choice; same input and seed, same answer. Default 0.
    """

    reading: None | Reading | Unset = UNSET
    score_method: None | ScoreMethod | Unset = UNSET
    score_samples: int | None | Unset = UNSET
    seed: int | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        reading: None | str | Unset
        if isinstance(self.reading, Unset):
            reading = UNSET
        elif isinstance(self.reading, Reading):
            reading = self.reading.value
        else:
            reading = self.reading

        score_method: None | str | Unset
        if isinstance(self.score_method, Unset):
            score_method = UNSET
        elif isinstance(self.score_method, ScoreMethod):
            score_method = self.score_method.value
        else:
            score_method = self.score_method

        score_samples: int | None | Unset
        if isinstance(self.score_samples, Unset):
            score_samples = UNSET
        else:
            score_samples = self.score_samples

        seed: int | None | Unset
        if isinstance(self.seed, Unset):
            seed = UNSET
        else:
            seed = self.seed

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if reading is not UNSET:
            field_dict["reading"] = reading
        if score_method is not UNSET:
            field_dict["score_method"] = score_method
        if score_samples is not UNSET:
            field_dict["score_samples"] = score_samples
        if seed is not UNSET:
            field_dict["seed"] = seed

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)

        def _parse_reading(data: object) -> None | Reading | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                reading_type_0 = Reading(data)

                return reading_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | Reading | Unset, data)

        reading = _parse_reading(d.pop("reading", UNSET))

        def _parse_score_method(data: object) -> None | ScoreMethod | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                score_method_type_0 = ScoreMethod(data)

                return score_method_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | ScoreMethod | Unset, data)

        score_method = _parse_score_method(d.pop("score_method", UNSET))

        def _parse_score_samples(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        score_samples = _parse_score_samples(d.pop("score_samples", UNSET))

        def _parse_seed(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        seed = _parse_seed(d.pop("seed", UNSET))

        link_score_options = cls(
            reading=reading,
            score_method=score_method,
            score_samples=score_samples,
            seed=seed,
        )

        return link_score_options
