"""Pure-ASGI guards: a 413 for a request body over the size limit, a 500 for a bug.

:class:`BodyLimit`: a ``Content-Length`` over the limit is refused before anything is
read. Otherwise the body is read here, counting the bytes of every chunk (so chunked
uploads without a ``Content-Length`` are caught too), and replayed to the application once
complete.
Reading the whole body first costs nothing extra: the endpoints parse the whole body anyway.
The moment the last byte arrived is kept as ``request.state.received`` (a
:func:`time.monotonic` reading): the hard deadlines count from it, so the time spent parsing
and validating a large body, or waiting for the event loop, is part of them.

:class:`InternalErrors`: an exception no handler took becomes a JSON 500 and is logged, and
is *not* raised on. Starlette's own last-resort handler answers and then re-raises, and
uvicorn then drops the connection, so a keep-alive client would see its next request reset.

Examples
--------
>>> async def app(scope, receive, send): ...
>>> BodyLimit(app, max_body_bytes=10).max_body_bytes
10
"""

from __future__ import annotations

import asyncio
import json
import logging
import time
from typing import Any

from starlette.types import ASGIApp, Message, Receive, Scope, Send

__all__ = ["BodyLimit", "InternalErrors", "JsonBodies"]

logger = logging.getLogger(__name__)


# A refused body is read and dropped up to this many times the limit, for at most this long,
# before the 413: closing a connection with unread data makes the kernel send a reset, and a
# client that writes its whole body before reading (Node's fetch) then sees ECONNRESET, not
# the answer. Beyond these bounds the connection is closed without reading further.
_DRAIN_FACTOR = 4
_DRAIN_SECONDS = 5.0


async def _drain(receive: Receive, budget: int) -> None:
    """Read and drop the rest of a request body: at most ``budget`` bytes and _DRAIN_SECONDS."""
    deadline = asyncio.get_running_loop().time() + _DRAIN_SECONDS
    while budget > 0:
        left = deadline - asyncio.get_running_loop().time()
        if left <= 0:
            return
        try:
            message = await asyncio.wait_for(receive(), left)
        except TimeoutError:
            return
        if message["type"] != "http.request":
            return
        budget -= len(message.get("body", b""))
        if not message.get("more_body", False):
            return


class BodyLimit:
    """Refuse HTTP request bodies larger than ``max_body_bytes`` with 413 (JSON body)."""

    def __init__(self, app: ASGIApp, max_body_bytes: int) -> None:
        self.app = app
        self.max_body_bytes = max_body_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        limit = self.max_body_bytes
        # a client that asked to be told before it sends (Expect: 100-continue) sends
        # nothing more once refused: reading would invite the upload (uvicorn answers 100)
        drain = all(name != b"expect" for name, _ in scope["headers"])
        for name, value in scope["headers"]:
            if name == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    declared = -1
                if declared > limit:
                    if drain and declared <= _DRAIN_FACTOR * limit:
                        await _drain(receive, _DRAIN_FACTOR * limit)
                    await self._too_large(send)
                    return
                break
        messages: list[Message] = []
        total = 0
        while True:
            message = await receive()
            messages.append(message)
            if message["type"] != "http.request":
                break  # the client went away; let the application see it
            total += len(message.get("body", b""))
            if total > limit:
                if message.get("more_body", False):
                    await _drain(receive, _DRAIN_FACTOR * limit - total)
                await self._too_large(send)
                return
            if not message.get("more_body", False):
                break
        scope.setdefault("state", {})["received"] = time.monotonic()
        if len(messages) > 1 and all(m["type"] == "http.request" for m in messages):
            body = b"".join(m.get("body", b"") for m in messages)
            messages = [{"type": "http.request", "body": body, "more_body": False}]
        pending = iter(messages)

        async def replay() -> Message:
            return next(pending, None) or await receive()

        await self.app(scope, replay, send)

    async def _too_large(self, send: Send) -> None:
        body = json.dumps(
            {"detail": f"the request body exceeds the limit of {self.max_body_bytes} bytes"}
        ).encode()
        headers: list[Any] = [
            (b"content-type", b"application/json"),
            (b"content-length", str(len(body)).encode()),
            (b"connection", b"close"),
        ]
        await send({"type": "http.response.start", "status": 413, "headers": headers})
        await send({"type": "http.response.body", "body": body})


class JsonBodies:
    """Answer 415 to a request body declared as anything but JSON.

    Without it a form or text body reaches the endpoint as a string and fails validation
    with "Input should be a valid dictionary", which does not say what is wrong. A body
    without ``Content-Type`` is read as JSON (FastAPI alone would not parse it at all).
    """

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http" and scope["method"] in ("POST", "PUT", "PATCH"):
            declared = dict(scope["headers"]).get(b"content-type")
            if declared is None:
                scope = {
                    **scope,
                    "headers": [*scope["headers"], (b"content-type", b"application/json")],
                }
            else:
                kind = declared.split(b";")[0].strip().lower()
                if kind != b"application/json" and not kind.endswith(b"+json"):
                    await _answer(
                        send,
                        415,
                        f"Content-Type must be application/json, got {declared.decode('latin-1')}",
                    )
                    return
        await self.app(scope, receive, send)


async def _answer(send: Send, status: int, detail: str) -> None:
    body = json.dumps({"detail": detail}).encode()
    headers: list[Any] = [
        (b"content-type", b"application/json"),
        (b"content-length", str(len(body)).encode()),
    ]
    await send({"type": "http.response.start", "status": status, "headers": headers})
    await send({"type": "http.response.body", "body": body})


class InternalErrors:
    """Answer an unhandled exception with a JSON 500 (once nothing was sent yet); log it."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = False

        async def watch(message: Message) -> None:
            nonlocal started
            started = started or message["type"] == "http.response.start"
            await send(message)

        try:
            await self.app(scope, receive, watch)
        except Exception as exc:
            logger.exception("unexpected error", exc_info=exc)
            if started:
                return  # part of an answer is out: nothing sound can follow on it
            body = json.dumps({"detail": f"internal error: {type(exc).__name__}"}).encode()
            headers: list[Any] = [
                (b"content-type", b"application/json"),
                (b"content-length", str(len(body)).encode()),
            ]
            await send({"type": "http.response.start", "status": 500, "headers": headers})
            await send({"type": "http.response.body", "body": body})
