from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="Parameters")


@_attrs_define
class Parameters:
    """Thresholds of the decision (the paper's symbols in brackets); all optional.

    Attributes:
        alpha (float | Unset): Threshold of the risk score P>(alpha), reported per base link by POST /v1/scores
            (risk_score); no method uses it. Default: 0.8.
        budget (float | None | Unset): Total cost budget [C], >= 0; null for no budget (the server also reads the non-
            standard literal Infinity, which strict JSON encoders refuse to write).
        budget_margin (float | Unset): Safety margin [delta] subtracted from the budget: a decision meets the budget
            when cost_after_deletion <= budget - budget_margin. Default: 0.0.
        c_max (float | Unset): Cost slope of a stretched link. Default: 1.0.
        communication_radius (float | Unset): Communication radius [R], > 0. Default: 1.0.
        cost_threshold (float | Unset): Links costing at least this are deletion candidates [c_bar]. Default: 0.0.
        diameter_bound (int | Unset): Largest admissible hop diameter after deletion [tau_D]. Default: 8.
        p (float | Unset): A candidate link is added when its confidence score is >= 1 - p. Default: 0.1.
        rho_m (float | Unset): Fraction of R above which a link costs. Default: 0.6.
    """

    alpha: float | Unset = 0.8
    budget: float | None | Unset = UNSET
    budget_margin: float | Unset = 0.0
    c_max: float | Unset = 1.0
    communication_radius: float | Unset = 1.0
    cost_threshold: float | Unset = 0.0
    diameter_bound: int | Unset = 8
    p: float | Unset = 0.1
    rho_m: float | Unset = 0.6

    def to_dict(self) -> dict[str, Any]:
        alpha = self.alpha

        budget: float | None | Unset
        if isinstance(self.budget, Unset):
            budget = UNSET
        else:
            budget = self.budget

        budget_margin = self.budget_margin

        c_max = self.c_max

        communication_radius = self.communication_radius

        cost_threshold = self.cost_threshold

        diameter_bound = self.diameter_bound

        p = self.p

        rho_m = self.rho_m

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if alpha is not UNSET:
            field_dict["alpha"] = alpha
        if budget is not UNSET:
            field_dict["budget"] = budget
        if budget_margin is not UNSET:
            field_dict["budget_margin"] = budget_margin
        if c_max is not UNSET:
            field_dict["c_max"] = c_max
        if communication_radius is not UNSET:
            field_dict["communication_radius"] = communication_radius
        if cost_threshold is not UNSET:
            field_dict["cost_threshold"] = cost_threshold
        if diameter_bound is not UNSET:
            field_dict["diameter_bound"] = diameter_bound
        if p is not UNSET:
            field_dict["p"] = p
        if rho_m is not UNSET:
            field_dict["rho_m"] = rho_m

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        alpha = d.pop("alpha", UNSET)

        def _parse_budget(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        budget = _parse_budget(d.pop("budget", UNSET))

        budget_margin = d.pop("budget_margin", UNSET)

        c_max = d.pop("c_max", UNSET)

        communication_radius = d.pop("communication_radius", UNSET)

        cost_threshold = d.pop("cost_threshold", UNSET)

        diameter_bound = d.pop("diameter_bound", UNSET)

        p = d.pop("p", UNSET)

        rho_m = d.pop("rho_m", UNSET)

        parameters = cls(
            alpha=alpha,
            budget=budget,
            budget_margin=budget_margin,
            c_max=c_max,
            communication_radius=communication_radius,
            cost_threshold=cost_threshold,
            diameter_bound=diameter_bound,
            p=p,
            rho_m=rho_m,
        )

        return parameters
