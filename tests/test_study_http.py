"""``--via``: what the study says when the server at the URL refuses or is not topoctl."""

from __future__ import annotations

import itertools
import re
import time
from collections.abc import Iterator

import pytest

from solvers.examples import example_problem
from tests.stub_server import Answer, stub_server
from topoctl.study_http import ServiceError, http_decider, refusal_reason

_PAGE = b"<html>\n<head><title>404 Not Found</title></head>\n<body>\n<h1>Not Found</h1>\n</html>"


def _foreign_server(
    status: int, body: bytes, content_type: str, seen: list[float] | None = None
) -> Iterator[str]:
    def answer() -> Answer:
        if seen is not None:
            seen.append(time.monotonic())
        extra = {"retry-after": "0"} if status == 503 else {}
        return status, body, {"content-type": content_type, **extra}

    with stub_server(answer) as url:
        yield url


@pytest.fixture
def html_404() -> Iterator[str]:
    yield from _foreign_server(404, _PAGE, "text/html")


@pytest.fixture(params=[500, 503, 422])
def plain_error(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> Iterator[str]:
    import topoctl.study_http

    monkeypatch.setattr(topoctl.study_http, "_MAX_BUSY_WAIT", 0.0)  # a 503 at once
    yield from _foreign_server(request.param, b"Internal Server Error", "text/plain")


@pytest.fixture
def html_200() -> Iterator[str]:
    yield from _foreign_server(200, b"<html>fine</html>", "text/html")


@pytest.fixture
def other_json_200() -> Iterator[str]:
    yield from _foreign_server(200, b'{"hello": 1}', "application/json")


def _message(url: str, options: dict[str, object] | None = None) -> str:
    with pytest.raises(ServiceError) as caught:
        http_decider(url, timeout=30.0)(example_problem(), "greedy", options or {})
    return str(caught.value)


def test_a_foreign_error_page_is_one_line(html_404: str) -> None:
    message = _message(html_404)
    assert "\n" not in message
    assert message.startswith(f"--via {html_404}: HTTP 404: ")
    assert "Not Found" in message and "<" not in message and "is `topoctl serve`" in message


def test_a_plain_text_error_keeps_its_status(plain_error: str) -> None:
    # a reviewer's finding: the generated client parsed the documented statuses' bodies,
    # so a proxy's plain-text 500 read as "not a topoctl decision" and lost its status
    message = _message(plain_error)
    assert "\n" not in message
    assert re.match(rf"--via {re.escape(plain_error)}: HTTP (500|503|422): Internal", message)


@pytest.mark.parametrize("server", ["html_200", "other_json_200"])
def test_a_foreign_success_is_not_read_as_a_decision(
    server: str, request: pytest.FixtureRequest
) -> None:
    url = request.getfixturevalue(server)
    message = _message(url)
    assert "\n" not in message and "not a topoctl decision" in message


def test_a_topoctl_refusal_names_the_field(live_server: str) -> None:
    message = _message(live_server, {"seed": -1})
    assert "\n" not in message
    assert message.startswith(f"--via {live_server}: HTTP 422: body.options.seed: ")


def test_refusal_reason_counts_the_other_fields_and_shortens() -> None:
    two = b'{"detail": [{"loc": ["body", "a"], "msg": "bad"}, {"loc": ["body", "b"], "msg": "x"}]}'
    assert refusal_reason(two) == "body.a: bad (and 1 more)"
    assert refusal_reason(b'{"detail": "the solver pool is busy"}') == "the solver pool is busy"
    long = refusal_reason(b"word " * 500, limit=50)
    assert long.startswith("word word") and "..." in long and "\n" not in long
    assert refusal_reason(b"").startswith("an empty answer")


def test_a_busy_server_is_asked_again_for_a_bounded_time(monkeypatch: pytest.MonkeyPatch) -> None:
    # a 503 (every slot busy, or the pool warming up after `topoctl serve` started) stopped
    # the study at once; it is now sent again after each Retry-After, for 60 s at most
    import topoctl.study_http

    monkeypatch.setattr(topoctl.study_http, "_MAX_BUSY_WAIT", 0.55)
    seen: list[float] = []
    server = _foreign_server(503, b"busy", "text/plain", seen)
    url = next(server)
    try:
        message = _message(url)
    finally:
        next(server, None)
    assert message.startswith(f"--via {url}: HTTP 503: busy"), message
    # Retry-After 0 reads as the shortest wait, 0.1 s: at most five of them fit in 0.55 s
    assert 2 <= len(seen) <= 6
    assert seen[-1] - seen[0] <= 0.55  # no request after the bound
    assert all(b - a >= 0.09 for a, b in itertools.pairwise(seen))  # it waited
