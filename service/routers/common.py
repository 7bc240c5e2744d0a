"""What the routers share: the declared error answers and the mapping of worker errors."""

from __future__ import annotations

import asyncio
import contextlib
import logging
import time
from collections.abc import Awaitable, Callable
from typing import Any, TypeVar

from fastapi import Request

from ..errors import EdgeError, Loc, field_loc
from ..pool import DeadlineExceeded, SolverPool
from ..schemas import ErrorMessage, Problem, ValidationErrors

__all__ = [
    "CLIENT_GONE",
    "ERRORS",
    "INTERNAL_ERROR",
    "WORKER_ERRORS",
    "received_at",
    "run_or_504",
    "unless_disconnected",
    "worker_error",
]

T = TypeVar("T")
logger = logging.getLogger(__name__)

#: Seconds between two looks at whether the client is still connected.
_DISCONNECT_POLL = 0.1

#: The status of an answer nobody waits for (nginx's convention): the client is gone, so
#: nothing is sent and uvicorn logs no line; the service logs the abandoned call.
CLIENT_GONE = 499

_RETRY_AFTER = {
    "Retry-After": {
        "description": "Seconds to wait before retrying.",
        "required": True,
        "schema": {"type": "integer", "format": "int64", "minimum": 0},
    }
}

#: The JSON 500 that the middleware sends for an unexpected error, on any endpoint.
INTERNAL_ERROR: dict[str, Any] = {
    "model": ErrorMessage,
    "description": "An unexpected internal error.",
}

#: Error answers every solving endpoint declares. The 422 is this service's shape (FastAPI's
#: default declares ``detail`` optional and an ``input`` echo the answers never carry). A
#: crashed solver worker is no 500 for a decision: the answer is 200 with NUMERICAL_ERROR.
ERRORS: dict[int | str, dict[str, Any]] = {
    422: {"model": ValidationErrors, "description": "Bad input: each error names its field."},
    413: {"model": ErrorMessage, "description": "Body too large, or too many nodes or items."},
    415: {
        "model": ErrorMessage,
        "description": "The body is declared as something other than JSON.",
    },
    500: INTERNAL_ERROR,
    503: {
        "model": ErrorMessage,
        "description": "Every solver slot is busy (or the pool is starting): retry later.",
        "headers": _RETRY_AFTER,
    },
}

#: The error answers of the endpoints that are not decisions (evaluate, regions): for
#: them a crashed solver worker is a 500.
WORKER_ERRORS: dict[int | str, dict[str, Any]] = {
    **ERRORS,
    500: {
        "model": ErrorMessage,
        "description": "A solver worker crashed (it was replaced), or an unexpected "
        "internal error.",
    },
}

# Fields of a worker's error that belong to the request itself, not to its problem.
_REQUEST_FIELDS = frozenset({"options", "method", "deleted_links", "added_links"})


def worker_error(error: dict[str, Any], loc: Loc = ("body",)) -> EdgeError:
    """A 422 for the core error a worker reported (``error`` from :mod:`service.tasks`)."""
    parts = field_loc(error["field"])
    if not parts or parts[0] not in _REQUEST_FIELDS:
        # A name of the core's own (a derived quantity) points at the problem as a whole.
        parts = ["problem", *parts] if parts and parts[0] in Problem.model_fields else ["problem"]
    return EdgeError.invalid([*loc, *parts], error["message"], error["kind"])


def received_at(request: Request) -> float:
    """When the request's body had arrived whole (:func:`time.monotonic`), as the body-limit
    middleware noted it; now for a request that did not pass through it."""
    received = getattr(request.state, "received", None)
    return float(received) if received is not None else time.monotonic()


async def run_or_504(
    request: Request,
    pool: SolverPool,
    what: str,
    deadline: float,
    fn: Callable[..., Any],
    *args: Any,
) -> Any:
    """Run ``fn(*args)`` in the pool within ``deadline`` seconds of the request's arrival.

    For the endpoints whose answer has no status field to carry a time limit: overrunning
    the hard deadline is a 504 naming ``what``. A client that disconnects abandons the call
    (as for a decision: it leaves the line, or its worker is replaced) and gets a 499.
    """
    left = deadline - (time.monotonic() - received_at(request))

    def overran(where: str) -> EdgeError:
        return EdgeError(504, f"the {what} overran the hard deadline of {deadline:g} s {where}")

    if left <= 0:
        raise overran("while the request was read and checked, before it reached a solver")
    try:
        out = await unless_disconnected(request, pool.run(fn, *args, deadline=left))
    except DeadlineExceeded as exc:
        if exc.ran:
            raise overran("(it was stopped and its worker replaced)") from None
        raise overran("while the request waited for a solver slot") from None
    if out is None:
        raise EdgeError(CLIENT_GONE, f"the client disconnected; its {what} was abandoned")
    return out


async def unless_disconnected(request: Request, work: Awaitable[T]) -> T | None:
    """Await ``work``, or cancel it and return None as soon as the client disconnects.

    A solve nobody waits for would hold its slot (or its place in line) until its time limit;
    cancelling the pool call drops a queued call and replaces a running worker.
    """
    task = asyncio.ensure_future(work)

    async def watch() -> None:
        while not await request.is_disconnected():
            await asyncio.sleep(_DISCONNECT_POLL)

    watcher = asyncio.ensure_future(watch())
    try:
        await asyncio.wait({task, watcher}, return_when=asyncio.FIRST_COMPLETED)
    except asyncio.CancelledError:
        task.cancel()
        watcher.cancel()
        raise
    watcher.cancel()
    if task.done():
        return task.result()
    task.cancel()
    logger.warning(
        "%s %s: the client disconnected; its solve was abandoned",
        request.method,
        request.url.path,
    )
    with contextlib.suppress(asyncio.CancelledError):
        await task
    return None
