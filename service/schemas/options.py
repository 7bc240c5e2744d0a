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

from enum import StrEnum
from typing import Annotated, Any

from pydantic import ConfigDict, Field

from solvers import COMMON_OPTIONS, METHODS

from .common import StrictModel

__all__ = [
    "CHOICE_OPTIONS",
    "HIDDEN_OPTIONS",
    "HTTP_TIME_LIMIT_NOTE",
    "MAX_SCORE_SAMPLES",
    "BudgetRule",
    "CandidateOrder",
    "CentralNodeRule",
    "Formulation",
    "KktSolver",
    "LpSources",
    "Objective",
    "Options",
    "Reading",
    "Rounding",
    "ScoreMethod",
    "ScoringOptions",
]

#: Core options the service does not expose: it always validates at the edge.
HIDDEN_OPTIONS = frozenset({"validate"})

#: What ``time_limit`` means over HTTP, where the clock starts at the request's arrival.
HTTP_TIME_LIMIT_NOTE = (
    "Over HTTP the limit counts from the arrival of the whole request body: reading and"
    " checking it, waiting for a solver slot and scoring the links all come out of it (the"
    " answer's message says when they cut the method's time)."
)

#: The service's cap on ``score_samples`` (memory grows with samples x regions).
MAX_SCORE_SAMPLES = 65536

#: The largest integer option (a seed, max_lp_size, max_swaps): the largest integer every
#: JSON client (JavaScript included) holds exactly; larger ones were accepted and echoed,
#: beyond what a client with 64-bit integer fields can read back.
_INT_MAX = 2**53 - 1


# One named enum per option with choices: the document then holds each set of choices once
# (a component referenced by ScoringOptions and Options alike), so a generated client has one
# type per choice set. Their values are the registry's choices (pinned by a test).


class Reading(StrEnum):
    """How a position-estimate region is read when a link is scored."""

    UNIFORM = "uniform"
    INTERVAL = "interval"


class ScoreMethod(StrEnum):
    """How the scores are evaluated."""

    EXACT = "exact"
    MONTECARLO = "montecarlo"


class CentralNodeRule(StrEnum):
    """Whether the central node is re-elected after the decision."""

    REELECT = "reelect"
    FIXED = "fixed"


class CandidateOrder(StrEnum):
    """The order in which the greedy tries deletion candidates."""

    COST = "cost"
    PAPER = "paper"


class BudgetRule(StrEnum):
    """When the greedy checks the cost budget."""

    FINAL = "final"
    PAPER = "paper"


class Formulation(StrEnum):
    """The milp method's model."""

    AUTO = "auto"
    COVERING = "covering"
    CENTER = "center"
    CENTER_SPLIT = "center_split"
    LAYERED = "layered"
    LAYERED_PLAIN = "layered_plain"


class Objective(StrEnum):
    """What the exact methods optimise."""

    COST = "cost"
    KEEP_MOST = "keep_most"


class LpSources(StrEnum):
    """Which sources the relaxation's LP holds."""

    AUTO = "auto"
    ALL = "all"
    GENERATE = "generate"


class Rounding(StrEnum):
    """How the relaxation rounds its LP answer."""

    MANY = "many"
    BASIC = "basic"


class KktSolver(StrEnum):
    """Clarabel's linear-system solver."""

    FAER = "faer"
    QDLDL = "qdldl"


#: The option each enum holds the choices of.
CHOICE_OPTIONS: dict[str, type[StrEnum]] = {
    "reading": Reading,
    "score_method": ScoreMethod,
    "central_node_rule": CentralNodeRule,
    "candidate_order": CandidateOrder,
    "budget_rule": BudgetRule,
    "formulation": Formulation,
    "objective": Objective,
    "lp_sources": LpSources,
    "rounding": Rounding,
    "kkt_solver": KktSolver,
}


def _describe(name: str) -> str:
    """The registry's text for ``name`` and the methods (with defaults) that take it."""
    spec = COMMON_OPTIONS.get(name)
    if spec is not None:
        return f"{spec.doc} All methods; default {spec.default!r}."
    takers = [(m, s.options[name]) for m, s in METHODS.items() if name in s.options]
    if not takers:
        return "Not taken by any registered method."
    # an enum field lists every method's values: say which method takes which
    choices = {tuple(opt.choices or ()) for _, opt in takers}

    def use(method: str, opt: Any) -> str:
        only = " only" if len(opt.choices or ()) == 1 else ""
        values = f"; {' or '.join(map(repr, opt.choices))}{only}" if len(choices) > 1 else ""
        return f"{method} (default {opt.default!r}{values})"

    uses = ", ".join(use(m, opt) for m, opt in takers)
    return f"{takers[0][1].doc} Methods: {uses}."


def _opt(name: str, note: str = "", **constraints: Any) -> Any:
    description = f"{_describe(name)} {note}".rstrip()
    return Field(None, description=description, **constraints)


# The models are strict, and a strict enum field takes only enum members, which no JSON body
# holds: the choice fields read the enums from their string values.
_FROM_VALUE = Field(strict=False)


class ScoringOptions(StrictModel):
    """Options that change how links are scored, and the central node rule."""

    model_config = ConfigDict(
        use_enum_values=True,
        json_schema_extra={"examples": [{"seed": 0, "reading": "uniform"}]},
    )

    reading: Annotated[Reading, _FROM_VALUE] | None = _opt("reading")
    score_method: Annotated[ScoreMethod, _FROM_VALUE] | None = _opt("score_method")
    score_samples: int | None = _opt("score_samples", ge=1, le=MAX_SCORE_SAMPLES)
    seed: int | None = _opt("seed", ge=0, le=_INT_MAX)
    central_node_rule: Annotated[CentralNodeRule, _FROM_VALUE] | None = _opt("central_node_rule")


class Options(ScoringOptions):
    """Every option of every method; give only those the chosen method takes."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"seed": 0, "candidate_order": "cost"}]}
    )

    candidate_order: Annotated[CandidateOrder, _FROM_VALUE] | None = _opt("candidate_order")
    budget_rule: Annotated[BudgetRule, _FROM_VALUE] | None = _opt("budget_rule")
    max_swaps: int | None = _opt("max_swaps", ge=0, le=_INT_MAX)
    formulation: Annotated[Formulation, _FROM_VALUE] | None = _opt("formulation")
    objective: Annotated[Objective, _FROM_VALUE] | None = _opt("objective")
    tree: bool | None = _opt("tree")
    time_limit: float | None = _opt(
        "time_limit",
        ge=0.001,
        note=f"{HTTP_TIME_LIMIT_NOTE} The server caps it at its max_time_limit (listed by GET"
        " /v1/methods; default 120 s) and echoes the value used in the answer's options.",
    )
    mip_rel_gap: float | None = _opt("mip_rel_gap", ge=0.0, le=1.0)
    aggregated: bool | None = _opt("aggregated")
    strict: bool | None = _opt("strict")
    lp_sources: Annotated[LpSources, _FROM_VALUE] | None = _opt("lp_sources")
    max_lp_size: int | None = _opt("max_lp_size", ge=1, le=_INT_MAX)
    lp_tolerance: float | None = _opt("lp_tolerance", ge=1e-12)
    lp_max_iter: int | None = _opt("lp_max_iter", ge=1, le=100_000)
    rounding: Annotated[Rounding, _FROM_VALUE] | None = _opt("rounding")
    kkt_solver: Annotated[KktSolver, _FROM_VALUE] | None = _opt("kkt_solver")
