"""Method options: one typed model holding every option of every registered method.

Every field is optional (null means "the method's default"). Which options a method takes
is checked against the registry (:func:`solvers.decide.resolve_options`) when a request is
prepared, so an option given to a method that does not take it is rejected by name.
Descriptions come from the registry, so they say which methods take an option.

Examples
--------
>>> Options.model_validate({"seed": 3}).model_dump(exclude_none=True)
{'seed': 3}
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import ConfigDict, Field

from solvers import COMMON_OPTIONS, METHODS

from .common import StrictModel

__all__ = ["HIDDEN_OPTIONS", "MAX_SCORE_SAMPLES", "Options", "ScoringOptions"]

#: Core options the service does not expose: it always validates at the edge.
HIDDEN_OPTIONS = frozenset({"validate"})

#: The service's cap on ``score_samples`` (memory grows with samples x regions).
MAX_SCORE_SAMPLES = 65536

#: The largest seed: the largest integer every JSON client (JavaScript included) holds exactly.
_SEED_MAX = 2**53 - 1


def _describe(name: str) -> str:
    """The registry's text for ``name`` and the methods (with defaults) that take it."""
    spec = COMMON_OPTIONS.get(name)
    if spec is not None:
        return f"{spec.doc} All methods; default {spec.default!r}."
    takers = [(m, s.options[name]) for m, s in METHODS.items() if name in s.options]
    if not takers:
        return "Not taken by any registered method."
    uses = ", ".join(f"{m} (default {opt.default!r})" for m, opt in takers)
    return f"{takers[0][1].doc} Methods: {uses}."


def _opt(name: str, note: str = "", **constraints: Any) -> Any:
    description = f"{_describe(name)} {note}".rstrip()
    return Field(None, description=description, **constraints)


class ScoringOptions(StrictModel):
    """Options that change how links are scored, and the central node rule."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"seed": 0, "reading": "uniform"}]})

    reading: Literal["uniform", "interval"] | None = _opt("reading")
    score_method: Literal["exact", "montecarlo"] | None = _opt("score_method")
    score_samples: int | None = _opt("score_samples", ge=1, le=MAX_SCORE_SAMPLES)
    seed: int | None = _opt("seed", ge=0, le=_SEED_MAX)
    central_node_rule: Literal["reelect", "fixed"] | None = _opt("central_node_rule")


class Options(ScoringOptions):
    """Every option of every method; give only those the chosen method takes."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"seed": 0, "candidate_order": "cost"}]}
    )

    candidate_order: Literal["cost", "paper"] | None = _opt("candidate_order")
    budget_rule: Literal["final", "paper"] | None = _opt("budget_rule")
    max_swaps: int | None = _opt("max_swaps", ge=0)
    formulation: Literal["auto", "covering", "center", "layered", "layered_plain"] | None = _opt(
        "formulation"
    )
    objective: Literal["cost", "keep_most"] | None = _opt("objective")
    tree: bool | None = _opt("tree")
    time_limit: float | None = _opt(
        "time_limit",
        ge=0.001,
        note="The server caps it at its max_time_limit (listed by GET /v1/methods; default"
        " 120 s) and echoes the value used in the answer's options.",
    )
    mip_rel_gap: float | None = _opt("mip_rel_gap", ge=0.0)
    aggregated: bool | None = _opt("aggregated")
    strict: bool | None = _opt("strict")
    lp_sources: Literal["auto", "all", "generate"] | None = _opt("lp_sources")
    max_lp_size: int | None = _opt("max_lp_size", ge=1)
    lp_tolerance: float | None = _opt("lp_tolerance", ge=1e-12)
    kkt_solver: Literal["faer", "qdldl"] | None = _opt("kkt_solver")
