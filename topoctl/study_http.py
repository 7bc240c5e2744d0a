"""Deciding through the HTTP service: the simulator as an external client.

:func:`http_decider` returns the ``decider`` callable that :func:`sim.engine.simulate`
accepts: every decision is posted to ``POST /v1/decisions`` with the client generated from
the OpenAPI document (``client/topoctl_client``), and the answer is turned back into the
:func:`solvers.interchange.decision_to_dict` shape the simulator reads, so that a run through
the service and a run in process see the same decisions.

Only loopback addresses are accepted: the study sends every robot's position, and it is a
tool for a local service, not for a remote one.
"""

from __future__ import annotations

import importlib
import ipaddress
import json
import math
import re
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import httpx

from solvers import Problem
from solvers.errors import TopoctlError
from solvers.graph import UNREACHABLE
from solvers.interchange import problem_to_dict
from topoctl.arguments import UsageError

__all__ = [
    "Decider",
    "check_loopback_url",
    "from_service_decision",
    "http_decider",
    "refusal_reason",
]

#: ``(problem, method, options) -> decision dict`` (the ``decision_to_dict`` shape).
Decider = Callable[[Problem, str, Mapping[str, Any]], dict[str, Any]]

_CLIENT_DIR = Path(__file__).resolve().parents[1] / "client"
_DIAMETERS = ("diameter_before", "diameter_after_deletion", "diameter_after")
_COSTS = ("cost_before", "cost_after_deletion", "cost_after")
_TIMINGS = ("scoring", "build", "solve", "total")


class ServiceError(TopoctlError):
    """The service refused a decision request or could not be reached."""


def check_loopback_url(url: str) -> str:
    """Return ``url`` without a trailing slash if its host is a loopback address.

    Examples
    --------
    >>> check_loopback_url("http://127.0.0.1:8000/")
    'http://127.0.0.1:8000'
    >>> check_loopback_url("http://example.org:8000")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    topoctl.arguments.UsageError: --via: 'example.org' is not a loopback address (use ...)
    """
    parts = urlsplit(url)
    if parts.scheme not in ("http", "https") or not parts.hostname:
        raise UsageError(f"--via: expected http://HOST:PORT, got {url!r}")
    host = parts.hostname
    loopback = host == "localhost"
    if not loopback:
        try:
            loopback = ipaddress.ip_address(host).is_loopback
        except ValueError:
            loopback = False
    if not loopback:
        raise UsageError(
            f"--via: {host!r} is not a loopback address (use 127.0.0.1, ::1 or localhost)"
        )
    return url.rstrip("/")


def _client_modules() -> tuple[Any, Any, Any]:
    # The generated client is not an installed package; it lives beside the sources.
    if str(_CLIENT_DIR) not in sys.path:
        sys.path.insert(0, str(_CLIENT_DIR))
    client = importlib.import_module("topoctl_client")
    api = importlib.import_module("topoctl_client.api.decisions.create_decision")
    models = importlib.import_module("topoctl_client.models")
    return client.Client, api, models.DecisionRequest


def _json_body(problem: Problem, method: str, options: Mapping[str, Any]) -> dict[str, Any]:
    body = problem_to_dict(problem)
    parameters = body["parameters"]
    # Strict JSON has no Infinity; the service reads null as "no budget".
    if isinstance(parameters.get("budget"), float) and math.isinf(parameters["budget"]):
        parameters["budget"] = None
    return {"problem": body, "method": method, "options": dict(options)}


def from_service_decision(answer: Mapping[str, Any]) -> dict[str, Any]:
    """The service's decision JSON in the core's ``decision_to_dict`` shape.

    The service writes unknown costs and the diameter of a disconnected graph as null and
    adds a provenance block and the server's wall time; the core uses ``inf`` and
    :data:`solvers.graph.UNREACHABLE` and has neither.

    Examples
    --------
    >>> out = from_service_decision({"cost_before": None, "diameter_after": None,
    ...     "deleted_links": [[0, 1]], "provenance": {}, "timings": {"total": 0.1, "wall": 0.2}})
    >>> out["cost_before"], out["deleted_links"], "provenance" in out, out["timings"]
    (inf, [[0, 1]], False, {'total': 0.1})
    """
    out = {k: v for k, v in answer.items() if k != "provenance"}
    for key in _COSTS:
        if key in out and out[key] is None:
            out[key] = math.inf
    for key in _DIAMETERS:
        if key in out and out[key] is None:
            out[key] = UNREACHABLE
    for key in ("deleted_links", "added_links"):
        if key in out:
            out[key] = [list(e) for e in out[key]]
    if "timings" in out:
        out["timings"] = {k: v for k, v in out["timings"].items() if k in _TIMINGS}
    return out


def http_decider(url: str, timeout: float = 120.0) -> Decider:
    """A ``decider`` for :func:`sim.engine.simulate` that asks the service at ``url``.

    Parameters
    ----------
    url : str
        Base URL of a running ``topoctl serve`` on a loopback address.
    timeout : float
        Seconds to wait for one answer.

    Examples
    --------
    >>> decide_remotely = http_decider("http://127.0.0.1:8000")  # connects on first use
    >>> callable(decide_remotely)
    True
    """
    base = check_loopback_url(url)
    client_type, api, request_type = _client_modules()
    client = client_type(base_url=base, timeout=timeout)

    def decider(problem: Problem, method: str, options: Mapping[str, Any]) -> dict[str, Any]:
        request = request_type.from_dict(_json_body(problem, method, options))
        # sync_detailed's steps, apart: it parses every documented status's body, so a
        # proxy's plain-text 500 failed as unreadable JSON and hid the status
        give_up = time.monotonic() + _MAX_BUSY_WAIT
        while True:
            try:
                raw = client.get_httpx_client().request(**api._get_kwargs(body=request))
            except httpx.HTTPError as exc:  # could not connect, timed out, ...
                raise ServiceError(f"--via {base}: {type(exc).__name__}: {exc}") from exc
            wait = _retry_after(raw.headers.get("Retry-After"))
            if raw.status_code != 503 or time.monotonic() + wait > give_up:
                break
            # every slot busy, or the pool still warming up: wait as the server asks
            time.sleep(wait)
        if raw.status_code != 200:
            reason = refusal_reason(raw.content)
            raise ServiceError(f"--via {base}: HTTP {raw.status_code}: {reason}")
        try:
            answer = api._parse_response(client=client, response=raw)
            return from_service_decision(answer.to_dict())
        except (ValueError, KeyError, TypeError, AttributeError) as exc:  # a foreign 200
            raise ServiceError(f"--via {base}: {_NOT_TOPOCTL} ({exc!r})") from exc

    return decider


#: How long a decision refused with 503 is sent again (each time after its Retry-After,
#: at most _MAX_RETRY_WAIT seconds), then the study stops with the 503: a pool warming up
#: took 3-8 s on a loaded 2-core machine.
_MAX_BUSY_WAIT = 60.0
_MAX_RETRY_WAIT = 10.0


def _retry_after(header: str | None) -> float:
    """Seconds a 503's Retry-After asks for (1 when absent or unreadable), capped."""
    try:
        wait = float(header) if header is not None else 1.0
    except ValueError:
        wait = 1.0
    return min(max(wait, 0.1), _MAX_RETRY_WAIT) if math.isfinite(wait) else 1.0


_NOT_TOPOCTL = "the answer is not a topoctl decision; is `topoctl serve` listening there?"


def refusal_reason(content: bytes, limit: int = 300) -> str:
    """One line saying why a server refused a request, from its answer's body.

    A topoctl error names the first field and the problem (and counts the rest); any
    other body (a foreign server's HTML page) is squeezed into one shortened line.

    Examples
    --------
    >>> refusal_reason(b'{"detail": [{"loc": ["body", "method"], "msg": "no such method"}]}')
    'body.method: no such method'
    >>> refusal_reason(b"<html>\\n<h1>Not Found</h1>\\n</html>")
    'Not Found (the answer is not a topoctl error; is `topoctl serve` listening there?)'
    """
    text = content.decode("utf-8", "replace")
    try:
        detail = json.loads(text)["detail"]
    except (ValueError, KeyError, TypeError):
        detail = None
    if isinstance(detail, str) and detail:
        return _one_line(detail, limit)
    if isinstance(detail, list) and detail and isinstance(detail[0], dict):
        first = detail[0]
        loc = first.get("loc", ())
        where = ".".join(str(part) for part in (loc if isinstance(loc, list) else [loc]))
        more = f" (and {len(detail) - 1} more)" if len(detail) > 1 else ""
        return _one_line(f"{where}: {first.get('msg', '')}{more}", limit)
    words = _one_line(re.sub(r"<[^>]*>", " ", text), limit) or "an empty answer"
    return f"{words} (the answer is not a topoctl error; is `topoctl serve` listening there?)"


def _one_line(text: str, limit: int) -> str:
    line = " ".join(text.split())
    return line if len(line) <= limit else line[: limit - 3] + "..."
