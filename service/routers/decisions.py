"""``POST /v1/decisions``, ``/v1/decisions/batch`` and ``/v1/decisions/evaluate``."""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Sequence
from typing import Any

from fastapi import APIRouter, Request, Response

from .. import tasks
from ..config import Settings
from ..deps import PoolDep, SettingsDep
from ..errors import EdgeError, pydantic_errors
from ..pool import DeadlineExceeded, PoolError, SolverPool, WorkerCrashed
from ..prepare import (
    PreparedDecision,
    crashed_decision,
    deadline_decision,
    finish_decision,
    prepare_decision,
    prepare_evaluation,
)
from ..provenance import provenance
from ..schemas import (
    Decision,
    DecisionBatchRequest,
    DecisionBatchResponse,
    DecisionRequest,
    ErrorMessage,
    EvaluateRequest,
    Evaluation,
)
from ..schemas.decisions import InvalidItem
from .common import (
    CLIENT_GONE,
    ERRORS,
    WORKER_ERRORS,
    received_at,
    run_or_504,
    unless_disconnected,
    worker_error,
)

__all__ = ["router"]

router = APIRouter(tags=["decisions"])
logger = logging.getLogger(__name__)


async def _decide(
    prepared: PreparedDecision,
    pool: SolverPool,
    loc: tuple[str | int, ...],
    received: float,
    taken_up: float | None = None,
) -> Any:
    """Solve one prepared decision; ``wall`` counts from ``received``.

    ``received`` (a :func:`time.monotonic` reading) is when the request's body had arrived;
    the time limit and the hard deadline count from it too, unless ``taken_up`` says when a
    batch item's turn came (a batch solves a few items at a time, each with its own clocks).
    """
    start = received if taken_up is None else taken_up
    # the solver must be done by start + time_limit, however long the call waits in line
    limit = prepared.options.get("time_limit")
    finish_by = None if limit is None else start + float(limit)
    left = prepared.deadline - (time.monotonic() - start)
    if left <= 0:
        return deadline_decision(prepared, time.monotonic() - received, "arriving")
    try:
        out = await pool.run(
            tasks.solve,
            prepared.problem,
            prepared.method,
            prepared.options,
            finish_by,
            # a free slot takes the call at once: then the time before it is no wait in line
            # (the hand-over itself takes 10-20 ms for 10 000 links; a reviewer saw it so named)
            None if pool.idle else time.monotonic(),
            deadline=left,
        )
    except DeadlineExceeded as exc:
        where = "running" if exc.ran else "waiting"
        return deadline_decision(prepared, time.monotonic() - received, where)
    except WorkerCrashed as exc:
        # A solver failure is a status of the answer, not a server error (the pool has
        # already started a replacement worker).
        logger.error("solver worker crashed during a %s decision: %s", prepared.method, exc)
        return crashed_decision(prepared, time.monotonic() - received, str(exc))
    if not out["ok"]:
        raise worker_error(out["error"], loc)
    return finish_decision(prepared, out["result"], time.monotonic() - received)


@router.post(
    "/decisions",
    response_model=Decision,
    response_description="The decision (E_d, E_f, the new central node) with its status: a"
    " time limit, the hard deadline or a solver failure is a status here, not an error.",
    responses=ERRORS,
    summary="Decide which links to delete and add, and the next central node",
)
async def create_decision(
    body: DecisionRequest, request: Request, settings: SettingsDep, pool: PoolDep
) -> Any:
    """Solve one decision period with the chosen method.

    A method's time limit (``options.time_limit``, capped by the server) is a status:
    FEASIBLE or NO_SOLUTION_FOUND with ``limit`` TIME. The server also enforces a hard
    deadline (time limit + margin, from the arrival of the whole body); when it passes, the
    answer is NO_SOLUTION_FOUND / TIME with nothing changed, and says where the time went.
    A client that disconnects abandons its solve (its worker is replaced, or it leaves the
    line).
    """
    # the core's validation and the input hash take 70-140 ms at 1000 nodes: off the loop
    prepared = await asyncio.to_thread(prepare_decision, body, settings)
    received = received_at(request)
    answer = await unless_disconnected(request, _decide(prepared, pool, ("body",), received))
    return Response(status_code=CLIENT_GONE) if answer is None else answer


def _item_answer(index: int, status_code: int = 200, detail: Any = None) -> dict[str, Any]:
    """A batch item's result without a decision (yet): an error unless one is set."""
    kind = "decision" if status_code == 200 else "error"
    return {
        "kind": kind,
        "index": index,
        "status_code": status_code,
        "decision": None,
        "detail": detail,
    }


def _prepare_items(
    items: Sequence[DecisionRequest | InvalidItem], settings: Settings
) -> list[PreparedDecision | dict[str, Any]]:
    """Each item prepared for solving, or its result when it is already settled (an error)."""
    out: list[PreparedDecision | dict[str, Any]] = []
    for index, item in enumerate(items):
        loc = ("body", "items", index)
        if isinstance(item, InvalidItem):
            out.append(_item_answer(index, 422, pydantic_errors(item.errors, loc)))
            continue
        try:
            out.append(prepare_decision(item, settings, loc))
        except EdgeError as exc:
            out.append(_item_answer(index, exc.status_code, exc.detail))
        except Exception as exc:  # a bug on one item must not sink the others
            logger.exception("unexpected error preparing batch item %d", index, exc_info=exc)
            out.append(_item_answer(index, 500, f"internal error: {type(exc).__name__}"))
    return out


async def _batch_item(
    index: int,
    prepared: PreparedDecision | dict[str, Any],
    pool: SolverPool,
    gate: asyncio.Semaphore,
    received: float,
) -> dict[str, Any]:
    if isinstance(prepared, dict):  # settled while preparing
        return prepared
    loc = ("body", "items", index)
    answer = _item_answer(index)
    try:
        async with gate:  # FIFO: the items are taken up in their order
            answer["decision"] = await _decide(prepared, pool, loc, received, time.monotonic())
    except EdgeError as exc:
        answer.update(kind="error", status_code=exc.status_code, detail=exc.detail)
    except PoolError as exc:
        answer.update(kind="error", status_code=503, detail=f"no solver slot is available: {exc}")
    except Exception as exc:  # a bug on one item must not sink the others
        logger.exception("unexpected error on batch item %d", index, exc_info=exc)
        answer.update(kind="error", status_code=500, detail=f"internal error: {type(exc).__name__}")
    return answer


@router.post(
    "/decisions/batch",
    response_model=DecisionBatchResponse,
    response_description="One answer per item, in order, each with its own status code.",
    # a full pool is each item's 503 (in its status_code), never the whole batch's
    responses={
        200: {
            "headers": {
                "Retry-After": {
                    "description": "Present when an item was refused with 503: seconds to"
                    " wait before sending those items again.",
                    "schema": {"type": "integer", "format": "int64", "minimum": 0},
                }
            }
        },
        **{code: answer for code, answer in ERRORS.items() if code != 503},
    },
    summary="Decide many problems in one call, each answered with its own status",
)
async def create_decision_batch(
    body: DecisionBatchRequest,
    request: Request,
    response: Response,
    settings: SettingsDep,
    pool: PoolDep,
) -> Any:
    """Validate and solve every item on its own; a bad item does not sink the others.

    Each result carries the status code the item would have had alone (200, 413, 422, 503,
    or 500 for an unexpected error) and either its decision (``kind`` "decision") or its
    error detail (``kind`` "error"); a solver
    that crashed on an item is a decision with status NUMERICAL_ERROR, like a lone request.
    At most ``pool_size`` items of one batch are solved at a time, so that one batch does
    not fill the waiting line; an item's time limit and hard deadline start when it is taken
    up, and its ``timings.wall`` counts from the batch's arrival. A batch therefore takes up
    to ceil(items / pool_size) times the longest item deadline. More than ``max_batch``
    items is a 413 for the whole request; a client that disconnects abandons every item.
    When an item was refused with 503 (no solver slot), the answer carries ``Retry-After``.
    """
    if len(body.items) > settings.max_batch:
        raise EdgeError(
            413,
            f"the batch has {len(body.items)} items; this server takes at most "
            f"{settings.max_batch}",
        )
    received = received_at(request)
    # the core's validation runs off the event loop, the items one after the other
    prepared = await asyncio.to_thread(_prepare_items, body.items, settings)
    gate = asyncio.Semaphore(pool.size)
    every_item = asyncio.gather(
        *(_batch_item(k, p, pool, gate, received) for k, p in enumerate(prepared))
    )
    items = await unless_disconnected(request, every_item)
    if items is None:
        return Response(status_code=CLIENT_GONE)
    if any(item["status_code"] == 503 for item in items):  # as a lone request's 503 says
        response.headers["Retry-After"] = str(settings.retry_after)
    return {"items": items}


@router.post(
    "/decisions/evaluate",
    response_model=Evaluation,
    response_description="The proposal's costs, diameters, budget check and central nodes.",
    responses={
        **WORKER_ERRORS,
        504: {"model": ErrorMessage, "description": "The evaluation overran the hard deadline."},
    },
    summary="Score a decision the caller proposes",
)
async def evaluate_decision(
    body: EvaluateRequest, request: Request, settings: SettingsDep, pool: PoolDep
) -> Any:
    """Costs, connectivity, diameters, central node and constraints of a proposed (E_d, E_f).

    E_d must be base links and E_f candidate links, each given once (either orientation).
    """
    prepared = await asyncio.to_thread(prepare_evaluation, body, settings)
    out = await run_or_504(
        request,
        pool,
        "evaluation",
        settings.default_deadline,
        tasks.evaluate,
        prepared.problem,
        prepared.deleted_links,
        prepared.added_links,
        prepared.options,
    )
    if not out["ok"]:
        raise worker_error(out["error"])
    result: dict[str, Any] = out["result"]
    result["provenance"] = provenance(prepared.digest, prepared.options["seed"], "evaluate")
    return result
