"""Errors at the edge and the exception handlers that turn them into answers.

- Core validation errors (:class:`~solvers.InvalidProblemError`, unknown method or
  option) become 422 in FastAPI's shape ``{"detail": [{"loc", "msg", "type"}]}``, with
  ``loc`` built from the core's field path (``regions[2].balls[0].radius`` ->
  ``["body", "problem", "regions", 2, "balls", 0, "radius"]``).
- :class:`EdgeError` carries any other status the edge decides (413 for too many nodes).
- :class:`~service.pool.PoolBusy` (and a pool that is not running yet) becomes 503 with
  ``Retry-After``; :class:`~service.pool.WorkerCrashed` (evaluate, regions: a decision
  turns it into the status NUMERICAL_ERROR) becomes 500 with a JSON body; any other
  exception is answered by :class:`~service.middleware.InternalErrors`.

Examples
--------
>>> field_loc("regions[2].balls[0].radius")
['regions', 2, 'balls', 0, 'radius']
>>> field_loc("parameters.rho_m")
['parameters', 'rho_m']
"""

from __future__ import annotations

import logging
import re
from collections.abc import Sequence
from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, Response
from starlette.exceptions import HTTPException as StarletteHTTPException

from .json_path import json_path
from .option_errors import json_position_message, unknown_option_message, unreadable_body_message
from .pool import PoolError, WorkerCrashed

__all__ = [
    "EdgeError",
    "Loc",
    "field_error",
    "field_loc",
    "install_handlers",
    "pydantic_errors",
]

logger = logging.getLogger(__name__)

Loc = tuple[str | int, ...]

_TOKEN = re.compile(r"\[(\d+)\]|\[([^\]]*)\]|([^.\[\]]+)")


def field_loc(field: str) -> list[str | int]:
    """Split a core field path (``links[3]``, ``parameters.rho_m``) into ``loc`` parts."""
    parts: list[str | int] = []
    for index, key, name in _TOKEN.findall(field):
        if index:
            parts.append(int(index))
        elif name:
            parts.append(name)
        else:
            parts.append(key)
    return parts


def field_error(loc: Sequence[str | int], msg: str, kind: str) -> dict[str, Any]:
    """One entry of a 422 ``detail`` list."""
    return {"loc": list(loc), "msg": msg, "type": kind}


def pydantic_errors(errors: Sequence[Any], prefix: Loc) -> list[dict[str, Any]]:
    """Pydantic's errors as ``detail`` entries under ``prefix`` (no input echo; ``ctx``
    kept, as in a whole request's 422)."""
    out = []
    for e in errors:
        item = field_error([*prefix, *e["loc"]], e["msg"], e["type"])
        if "ctx" in e:
            item["ctx"] = error_context(e["ctx"])
        out.append(item)
    return out


def error_context(ctx: Any) -> Any:
    """A pydantic error's ``ctx`` as JSON (an exception in it as its message)."""
    return jsonable_encoder(ctx, custom_encoder={Exception: str})


class EdgeError(Exception):
    """An answer decided at the edge: a status, a ``detail`` and optional headers.

    Parameters
    ----------
    status_code : int
        HTTP status of the answer.
    detail : list of dict or str
        ``detail`` entries (422) or a message.
    headers : dict, optional
        Extra response headers.
    """

    def __init__(
        self,
        status_code: int,
        detail: list[dict[str, Any]] | str,
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(detail if isinstance(detail, str) else detail[0]["msg"])
        self.status_code = status_code
        self.detail = detail
        self.headers = headers

    @classmethod
    def invalid(cls, loc: Sequence[str | int], msg: str, kind: str) -> EdgeError:
        """A 422 answer with one field error."""
        return cls(422, [field_error(loc, msg, kind)])


def _at(document: Any, path: Sequence[str | int]) -> Any:
    """The value at ``path`` (steps that exist, from :func:`json_path`) in ``document``."""
    for step in path:
        document = document[step]
    return document


def install_handlers(app: FastAPI, retry_after: int) -> None:
    """Register the service's exception handlers on ``app``."""

    async def edge(_: Request, exc: Exception) -> JSONResponse:
        assert isinstance(exc, EdgeError)
        return JSONResponse({"detail": exc.detail}, exc.status_code, headers=exc.headers)

    async def request_validation(request: Request, exc: Exception) -> JSONResponse:
        # FastAPI's shape without the echo of the input (bodies may be megabytes).
        assert isinstance(exc, RequestValidationError)
        detail = []
        for e in exc.errors():
            loc, msg, kind = list(e["loc"]), e["msg"], e["type"]
            if kind == "json_invalid" and len(loc) == 2 and isinstance(exc.body, str):
                # FastAPI puts the offset into loc; say where it is instead
                msg = json_position_message(e.get("ctx", {}).get("error", ""), exc.body, loc[1])
                loc = ["body"]
            elif loc[:1] == ["body"] and exc.body is not None:  # a path into what was sent
                loc = ["body", *json_path(loc[1:], exc.body, kind)]
                if kind == "extra_forbidden" and len(loc) >= 3 and loc[-2] == "options":
                    owner = _at(exc.body, loc[1:-2])
                    msg = unknown_option_message(str(loc[-1]), owner, request.url.path)
                    kind = "unknown_option"
            item = field_error(loc, msg, kind)
            if "ctx" in e and kind != "unknown_option":
                item["ctx"] = error_context(e["ctx"])
            detail.append(item)
        return JSONResponse({"detail": detail}, 422)

    async def http_error(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, StarletteHTTPException)
        if exc.status_code == 400:
            # FastAPI's answer to a body it cannot decode (not UTF-8, nested too deeply), with
            # the decoder's error as its cause: bad input, so 422, saying what is wrong.
            msg = unreadable_body_message(exc.__cause__)
            return JSONResponse({"detail": [field_error(["body"], msg, "json_invalid")]}, 422)
        return await http_exception_handler(request, exc)

    async def pool_error(_: Request, exc: Exception) -> JSONResponse:
        if isinstance(exc, WorkerCrashed):
            logger.error("solver worker crashed: %s", exc)
            return JSONResponse({"detail": f"the solver worker crashed ({exc})"}, 500)
        # PoolBusy, or a pool still starting: come back later.
        return JSONResponse(
            {"detail": f"no solver slot is available: {exc}"},
            503,
            headers={"Retry-After": str(retry_after)},
        )

    app.add_exception_handler(EdgeError, edge)
    app.add_exception_handler(RequestValidationError, request_validation)
    app.add_exception_handler(StarletteHTTPException, http_error)
    app.add_exception_handler(PoolError, pool_error)
