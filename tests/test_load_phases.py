"""The load command's phases against a loopback stub: what counts as a good answer."""

from __future__ import annotations

import itertools
import json
from collections.abc import Iterator

import httpx
import pytest

from benchmarks.load_phases import LIMITS, _quantile, run_phase
from tests.stub_server import Answer, stub_server

_DECISION = {
    "status": "FEASIBLE",
    "deleted_links": [[0, 1]],
    "added_links": [],
    "central_node": 0,
    "fallback_central_node": 0,
}


@pytest.fixture
def stub() -> Iterator[tuple[str, list[tuple[int, bytes]]]]:
    """A server answering each POST with the next (status, body) of its script, cyclically."""
    script: list[tuple[int, bytes]] = []
    turn = itertools.count()

    def answer() -> Answer:
        status, body = script[next(turn) % len(script)]
        return status, body, {}

    with stub_server(answer) as url:
        yield url, script


def _phase(url: str, requests: int, seconds: float, rate: float | None, clients: int = 2):
    http = [httpx.Client(base_url=url, timeout=10.0, trust_env=False, limits=LIMITS)
            for _ in range(clients)]  # fmt: skip
    try:
        return run_phase("p", http, [b"{}"], (requests, seconds, rate), {}, None)
    finally:
        for c in http:
            c.close()


def test_refusals_are_no_throughput_and_no_latency(stub: tuple[str, list]) -> None:
    # a server answering every request 503 passed the latency and throughput targets
    url, script = stub
    script[:] = [(503, b'{"detail": "busy"}')]
    result = _phase(url, 40, 10.0, None)
    assert result.requests == 40 and result.good == 0
    assert result.rate_rps == 0.0 and result.p50_ms is None
    assert result.errors == {"http 503": 40}


def test_each_bad_answer_is_one_error_and_a_non_json_200_no_crash(stub: tuple[str, list]) -> None:
    # a status error that also differed from the first answer counted twice; a 200 whose
    # body was not JSON crashed the run, and an error answer became the reference
    url, script = stub
    good = json.dumps(_DECISION).encode()
    other = json.dumps({**_DECISION, "deleted_links": []}).encode()
    refused = json.dumps({**_DECISION, "status": "INFEASIBLE"}).encode()
    script[:] = [(200, refused), (200, b"<html>"), (200, good), (200, other)]
    result = _phase(url, 8, 10.0, None, clients=1)
    assert result.requests == 8 and result.good == 2
    assert result.errors == {
        "status INFEASIBLE": 2,
        "a 200 whose body is not JSON": 2,
        "differs from the first answer": 2,
    }


def test_a_paced_phase_ends_with_its_seconds(stub: tuple[str, list]) -> None:
    # at 1 request/s, 8 requests and a 1 s cap ran 7 s: the paced turns came after the cap
    url, script = stub
    script[:] = [(200, json.dumps(_DECISION).encode())]
    result = _phase(url, 8, 1.0, 1.0, clients=8)
    assert result.requests == 1 and result.good == 1  # the turn at t0 + 1 s is not taken


def test_the_median_of_an_even_count_is_the_mean_of_the_middle_two() -> None:
    assert _quantile([1.0, 2.0, 3.0, 4.0], 0.5) == 2.5
    assert _quantile([1.0, 2.0, 3.0], 0.5) == 2.0
    assert _quantile([float(k) for k in range(1, 101)], 0.99) == 99.0  # nearest rank
