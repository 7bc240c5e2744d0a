"""Request and response of ``POST /v1/scores``: every link's scores, as a decision sees them.

Examples
--------
>>> from service.schemas.examples import SCORES_REQUEST, SCORES_RESPONSE
>>> LinkScoresRequest.model_validate(SCORES_REQUEST).options.seed
0
>>> LinkScoresResponse.model_validate(SCORES_RESPONSE).links[3].risk_score
1.0
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import ConfigDict, Field

from solvers import COMMON_OPTIONS

from .common import Link, StrictModel
from .examples import SCORES_REQUEST, SCORES_RESPONSE
from .meta import OptionValue, Provenance, ResponseModel
from .options import MAX_SCORE_SAMPLES, Reading, ScoreMethod
from .problem import Problem

__all__ = [
    "CandidateLinkScore",
    "LinkScore",
    "LinkScoreOptions",
    "LinkScoresRequest",
    "LinkScoresResponse",
]

#: The largest seed: the largest integer every JSON client (JavaScript included) holds exactly.
_SEED_MAX = 2**53 - 1

# A strict enum field takes only enum members, which no JSON body holds: read the value.
_FROM_VALUE = Field(strict=False)


def _option(name: str, **constraints: Any) -> Any:
    spec = COMMON_OPTIONS[name]
    return Field(None, description=f"{spec.doc} Default {spec.default!r}.", **constraints)


class LinkScoreOptions(StrictModel):
    """The options that change a link's scores (null means the default, as for decisions)."""

    model_config = ConfigDict(
        use_enum_values=True,
        json_schema_extra={"examples": [{"reading": "uniform", "seed": 0}]},
    )

    reading: Annotated[Reading, _FROM_VALUE] | None = _option("reading")
    score_method: Annotated[ScoreMethod, _FROM_VALUE] | None = _option("score_method")
    score_samples: int | None = _option("score_samples", ge=1, le=MAX_SCORE_SAMPLES)
    seed: int | None = _option("seed", ge=0, le=_SEED_MAX)


class LinkScoresRequest(StrictModel):
    """A problem, and the scoring options of the decision its scores are for."""

    model_config = ConfigDict(json_schema_extra={"examples": [SCORES_REQUEST]})

    problem: Problem = Field(description="The decision period whose links are scored.")
    options: LinkScoreOptions = Field(
        default_factory=LinkScoreOptions, description="How the scores are computed."
    )


_STRETCH = (
    "P>(rho_m): the share of the link's distance set in (rho_m R, R] over its share in [0, R]"
    " (1 when no distance within R is possible); it weighs the estimated cost."
)
_CONFIDENCE = "P<(rho_m): the share of the link's distance set below rho_m R."
_COST = "c_max R (1 - rho_m) P>(rho_m), the cost the methods minimise and test."


class LinkScore(ResponseModel):
    """A base link's scores."""

    model_config = ConfigDict(json_schema_extra={"examples": [SCORES_RESPONSE["links"][4]]})

    link: Link = Field(description="The base link, written as in problem.links.")
    risk_score: float = Field(
        description="The paper's risk score P>(alpha): the share of the distance set in"
        " (alpha R, R] over its share in [0, R] (1 when no distance within R is possible)."
        " Reported only: no method uses it.",
        ge=0.0,
        le=1.0,
    )
    stretch_probability: float = Field(description=_STRETCH, ge=0.0, le=1.0)
    confidence_score: float = Field(description=_CONFIDENCE, ge=0.0, le=1.0)
    estimated_cost: float = Field(description=_COST, ge=0.0)


class CandidateLinkScore(ResponseModel):
    """A candidate link's scores; the greedy adds it when confidence_score >= 1 - p."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [SCORES_RESPONSE["candidate_links"][0]]}
    )

    link: Link = Field(description="The candidate link, written as in problem.candidate_links.")
    stretch_probability: float = Field(description=_STRETCH, ge=0.0, le=1.0)
    confidence_score: float = Field(description=_CONFIDENCE, ge=0.0, le=1.0)
    estimated_cost: float = Field(description=_COST, ge=0.0)


class LinkScoresResponse(ResponseModel):
    """Every link's scores: the numbers POST /v1/decisions decides from, for the same options."""

    model_config = ConfigDict(json_schema_extra={"examples": [SCORES_RESPONSE]})

    links: list[LinkScore] = Field(description="Every base link, in the order of problem.links.")
    candidate_links: list[CandidateLinkScore] = Field(
        description="Every candidate link in the order of problem.candidate_links, without"
        " those equal to a base link (ignored: they are in the graph already)."
    )
    alpha: float = Field(description="The risk score's threshold [alpha] (problem.parameters).")
    rho_m: float = Field(description="The stretch threshold [rho_m] (problem.parameters).")
    options: dict[str, OptionValue] = Field(
        description="The scoring options used, defaults filled in."
    )
    provenance: Provenance = Field(description="What produced this answer, to reproduce it.")
