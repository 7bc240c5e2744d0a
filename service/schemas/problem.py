"""The decision problem as a request part: the core's dict form, checked field by field.

:class:`Problem` mirrors :func:`solvers.interchange.problem_to_dict`, so the dict the core
writes (serialised with Python's ``json``) is a valid ``problem``. :func:`to_core` turns a
validated model back into that dict form for :func:`solvers.interchange.problem_from_dict`.

Examples
--------
>>> from service.schemas.examples import PROBLEM
>>> core = to_core(Problem.model_validate(PROBLEM))
>>> core["nodes"], "budget" in core["parameters"]
(['a', 'b', 'c', 'd'], True)
"""

from __future__ import annotations

import math
from typing import Any

from pydantic import ConfigDict, Field, field_validator

from solvers import InvalidProblemError
from solvers import Parameters as CoreParameters

from .common import MAX_LENGTH, Link, NodeId, Region, StrictModel
from .examples import PARAMETERS, PROBLEM

__all__ = ["Parameters", "Problem", "to_core"]

_DEFAULT = CoreParameters()

_ONE_DIMENSION = (
    "other points of this team have z (a team is planar or 3-D throughout; write z = 0 where"
    " it is 0)"
)


#: Largest cost slope taken: with R at most MAX_LENGTH, sums of link costs stay finite.
MAX_COST_SLOPE = 1e12

#: Largest diameter bound taken (any bound above N - 1 reads as N - 1): exact in every JSON
#: client (JavaScript included).
MAX_DIAMETER_BOUND = 2**53 - 1


class Parameters(StrictModel):
    """Thresholds of the decision (the paper's symbols in brackets); all optional."""

    model_config = ConfigDict(json_schema_extra={"examples": [PARAMETERS]})

    communication_radius: float = Field(
        default=_DEFAULT.communication_radius,
        gt=0.0,
        le=MAX_LENGTH,
        description="Communication radius [R], > 0.",
    )
    rho_m: float = Field(
        default=_DEFAULT.rho_m,
        gt=0.0,
        lt=1.0,
        description="Fraction of R above which a link costs.",
    )
    c_max: float = Field(
        default=_DEFAULT.c_max,
        gt=0.0,
        le=MAX_COST_SLOPE,
        description="Cost slope of a stretched link.",
    )
    alpha: float = Field(
        default=_DEFAULT.alpha,
        gt=0.0,
        lt=1.0,
        description="Threshold of the risk score P>(alpha), reported per base link by POST"
        " /v1/scores (risk_score); no method uses it.",
    )
    p: float = Field(
        default=_DEFAULT.p,
        ge=0.0,
        le=1.0,
        description="A candidate link is added when its confidence score is >= 1 - p.",
    )
    diameter_bound: int = Field(
        default=_DEFAULT.diameter_bound,
        ge=1,
        le=MAX_DIAMETER_BOUND,
        description="Largest admissible hop diameter after deletion [tau_D].",
    )
    cost_threshold: float = Field(
        default=_DEFAULT.cost_threshold,
        ge=0.0,
        description="Links costing at least this are deletion candidates [c_bar].",
    )
    budget_margin: float = Field(
        default=_DEFAULT.budget_margin,
        ge=0.0,
        description="Safety margin [delta] subtracted from the budget: a decision meets the"
        " budget when cost_after_deletion <= budget - budget_margin.",
    )
    budget: float | None = Field(
        default=None,
        ge=0.0,
        allow_inf_nan=True,
        description="Total cost budget [C], >= 0; null for no budget (the server also reads"
        " the non-standard literal Infinity, which strict JSON encoders refuse to write).",
    )

    @field_validator("budget", mode="before")
    @classmethod
    def _not_nan(cls, value: Any) -> Any:
        if isinstance(value, float) and math.isnan(value):
            raise ValueError("must be a number >= 0, or null for no budget; got NaN")
        return value

    @field_validator("budget")
    @classmethod
    def _no_budget(cls, value: float | None) -> float | None:
        # +inf is the core's "no budget"; keep one spelling so hashes agree.
        return None if value is not None and math.isinf(value) else value


class Problem(StrictModel):
    """One decision period: nodes, base and candidate links, central node, regions."""

    model_config = ConfigDict(json_schema_extra={"examples": [PROBLEM]})

    nodes: list[NodeId] = Field(
        min_length=1,
        description="Node labels, each once. Their order breaks ties (links of equal"
        " estimated cost, which are common since every link shorter than rho_m R costs 0,"
        " and central nodes of equal eccentricity): keep it stable between calls, since the"
        " same team listed in another order can get other links of the same cost.",
    )
    links: list[Link] = Field(description="Base links E; the graph they form must be connected.")
    candidate_links: list[Link] = Field(
        default_factory=list,
        description=(
            "Links the central node may add (E_f is chosen here). A candidate equal to a base"
            " link is ignored: it is in the graph already."
        ),
    )
    central_node: NodeId = Field(description="The current central node.")
    regions: list[Region] = Field(
        description="One position region per node, in the order of ``nodes``."
    )
    parameters: Parameters = Field(
        default_factory=Parameters,
        description="The decision's parameters (communication radius, bounds, budget, ...);"
        " omitted fields take their defaults.",
    )


def to_core(problem: Problem) -> dict[str, Any]:
    """The core's dict form of a validated problem (planar points get no ``z``).

    Raises
    ------
    InvalidProblemError
        When some centres have ``z`` and others do not (a team is planar or 3-D
        throughout), naming the first centre without it: a forgotten ``z`` would otherwise
        put a robot at ``z = 0``, a wrong position and no error.
    """
    data = problem.model_dump(exclude_none=True)
    centres = [
        (f"regions[{k}].centre", r["centre"])
        if "centre" in r
        else (f"regions[{k}].balls[{j}].centre", b["centre"])
        for k, r in enumerate(data["regions"])
        for j, b in enumerate(r.get("balls") or (r,))
    ]
    if any("z" in c for _, c in centres):
        for field, c in centres:
            if "z" not in c:
                raise InvalidProblemError(f"{field}.z", f"missing coordinate: {_ONE_DIMENSION}")
    return data
