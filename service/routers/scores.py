"""``POST /v1/scores``: every link's risk, stretch and confidence scores and estimated cost.

The numbers are :func:`solvers.score_links`'s, the very ones ``POST /v1/decisions`` decides
from for the same scoring options. As for an evaluation, the request is checked here, off the
event loop (422 naming the field), and the core runs in the solver pool under the hard
deadline (504 when it passes).
"""

from __future__ import annotations

import asyncio
import functools
from dataclasses import dataclass
from typing import Any

from fastapi import APIRouter, Request

from solvers import COMMON_OPTIONS, Problem, TopoctlError
from solvers import score_links as core_score_links
from solvers.decide import check_options
from solvers.errors import UnknownOptionError
from solvers.link_report import SCORE_OPTIONS, LinkScoreTable

from ..config import Settings
from ..core_io import problem_of
from ..deps import PoolDep, SettingsDep
from ..errors import EdgeError
from ..prepare import check_size, core_problem
from ..provenance import input_hash, provenance
from ..schemas import ErrorMessage, LinkScoresRequest, LinkScoresResponse
from ..tasks import error_of
from .common import WORKER_ERRORS, run_or_504, worker_error

__all__ = ["PreparedScores", "prepare_scores", "router", "score_links", "scores_answer"]

router = APIRouter(tags=["scores"])

_SPECS = {name: COMMON_OPTIONS[name] for name in SCORE_OPTIONS}


@dataclass(frozen=True, slots=True)
class PreparedScores:
    """A scores request ready for a worker: the core's problem, options filled in."""

    problem: Problem  # built from the validated dict form; pickled to the worker
    options: dict[str, Any]
    digest: str


def prepare_scores(body: LinkScoresRequest, settings: Settings) -> PreparedScores:
    """Check a scores request: its size, its options, then the problem (413/422 errors).

    Examples
    --------
    >>> from service.schemas.examples import SCORES_REQUEST
    >>> p = prepare_scores(LinkScoresRequest.model_validate(SCORES_REQUEST), Settings())
    >>> p.options, len(p.digest)
    ({'reading': 'uniform', 'score_method': 'exact', 'score_samples': 512, 'seed': 0}, 64)
    """
    check_size(len(body.problem.nodes), settings)
    given = body.options.model_dump(exclude_none=True)
    try:
        # pydantic has checked each option alone; this also checks how they combine
        checked = check_options("scores", _SPECS, given)
    except UnknownOptionError as exc:
        raise EdgeError.invalid(
            ["body", "options", exc.option], str(exc), "invalid_option"
        ) from None
    options = {name: checked[name] for name in SCORE_OPTIONS}  # one order, as the core's
    data = core_problem(body.problem, ("body", "problem"))
    digest = input_hash({"problem": data, "options": options})
    return PreparedScores(problem_of(data), options, digest)


def scores_answer(table: LinkScoreTable, prepared: PreparedScores) -> dict[str, Any]:
    """The response body of a :class:`~solvers.LinkScoreTable`, with its provenance."""
    links = [
        {
            "link": list(link),
            "risk_score": risk,
            "stretch_probability": stretch,
            "confidence_score": confidence,
            "estimated_cost": cost,
        }
        for link, risk, stretch, confidence, cost in zip(
            table.links,
            table.risk_score.tolist(),
            table.stretch_probability.tolist(),
            table.confidence_score.tolist(),
            table.estimated_cost.tolist(),
            strict=True,
        )
    ]
    candidates = [
        {
            "link": list(link),
            "stretch_probability": stretch,
            "confidence_score": confidence,
            "estimated_cost": cost,
        }
        for link, stretch, confidence, cost in zip(
            table.candidate_links,
            table.candidate_stretch_probability.tolist(),
            table.candidate_confidence_score.tolist(),
            table.candidate_estimated_cost.tolist(),
            strict=True,
        )
    ]
    return {
        "links": links,
        "candidate_links": candidates,
        "alpha": table.alpha,
        "rho_m": table.rho_m,
        "options": dict(table.options),
        "provenance": provenance(prepared.digest, prepared.options["seed"], "scores"),
    }


@router.post(
    "/scores",
    response_model=LinkScoresResponse,
    response_description="The risk, confidence and estimated cost of every link asked for.",
    responses={
        **WORKER_ERRORS,
        504: {"model": ErrorMessage, "description": "The scoring overran the hard deadline."},
    },
    summary="Score every base and candidate link of a problem",
)
async def score_links(
    body: LinkScoresRequest, request: Request, settings: SettingsDep, pool: PoolDep
) -> Any:
    """Risk score, stretch probability, confidence score and estimated cost of every link.

    For each base link: the paper's risk score P>(alpha), the stretch probability
    P>(rho_m), the confidence score P<(rho_m) and the estimated cost c_max R (1 - rho_m)
    P>(rho_m); for each candidate link the last three. These are the numbers POST
    /v1/decisions decides from with the same scoring options: the greedy deletes only links
    whose estimated cost reaches cost_threshold, and adds exactly the candidates whose
    confidence score is at least 1 - p.
    """
    prepared = await asyncio.to_thread(prepare_scores, body, settings)
    try:
        # the core's function itself runs in the worker, on the core's problem object
        table: Any = await run_or_504(
            request,
            pool,
            "scoring",
            settings.default_deadline,
            functools.partial(core_score_links, **prepared.options),
            prepared.problem,
        )
    except TopoctlError as exc:  # raised in the worker, re-raised here
        raise worker_error(error_of(exc)) from None
    return scores_answer(table, prepared)
