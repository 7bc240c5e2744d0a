"""Limits on a real server: sizes over the limits are 413; a full pool is 503 with
Retry-After; a solve that overruns its hard deadline is a 200 with NO_SOLUTION_FOUND / TIME,
a solver worker killed mid-solve a 200 with NUMERICAL_ERROR, and the server keeps serving.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx
import pytest

from benchmarks.procstats import server_pid
from service.schemas.examples import DECISION_REQUEST, REGIONS_REQUEST
from solvers.examples import random_problem
from solvers.interchange import problem_to_dict
from tests.live_server import post, running_server

JSON = {"content-type": "application/json"}
BODY = ["body"]
PB = ["body", "problem"]

TIGHT = {
    "TOPOCTL_POOL_SIZE": "1",
    "TOPOCTL_MAX_QUEUE": "0",
    "TOPOCTL_MAX_BODY_BYTES": "1000000",
    "TOPOCTL_MAX_NODES": "200",
    "TOPOCTL_MAX_BATCH": "3",
    "TOPOCTL_DEADLINE_MARGIN": "0.001",
    "TOPOCTL_RETRY_AFTER": "2",
}


@pytest.fixture(scope="module")
def tight_server() -> Iterator[str]:
    """One solver slot, no waiting line, small limits and a tiny deadline margin."""
    with running_server(TIGHT) as url:
        yield url


# --- sizes -----------------------------------------------------------------------------------


def test_body_over_the_limit_is_413(tight_server: str) -> None:
    big = json.dumps({"problem": {"nodes": list(range(200_000))}}).encode()
    assert len(big) > 1_000_000
    r = httpx.post(f"{tight_server}/v1/decisions", content=big, headers=JSON)
    assert r.status_code == 413 and "1000000 bytes" in r.json()["detail"]

    def chunks() -> Iterator[bytes]:  # no Content-Length: chunked transfer encoding
        for k in range(0, len(big), 65536):
            yield big[k : k + 65536]

    r = httpx.post(f"{tight_server}/v1/decisions/batch", content=chunks(), headers=JSON)
    assert r.request.headers.get("transfer-encoding") == "chunked"
    assert r.status_code == 413
    small = json.dumps(DECISION_REQUEST).encode()
    r = httpx.post(
        f"{tight_server}/v1/decisions", content=iter([small[:100], small[100:]]), headers=JSON
    )
    assert r.status_code == 200, r.text  # a small chunked body goes through whole


def _post_whole_body_then_read(url: str, body: bytes, chunked: bool) -> bytes:
    """POST over a raw socket, writing the whole body before reading the answer."""
    host, port = url.removeprefix("http://").rsplit(":", 1)
    head = f"POST /v1/decisions HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json\r\n"
    if chunked:
        head += "Transfer-Encoding: chunked\r\n\r\n"
        step = 65536
        parts = [b"%x\r\n%s\r\n" % (len(body[k : k + step]), body[k : k + step])
                 for k in range(0, len(body), step)]  # fmt: skip
        payload = head.encode() + b"".join(parts) + b"0\r\n\r\n"
    else:
        payload = head.encode() + f"Content-Length: {len(body)}\r\n\r\n".encode() + body
    with socket.create_connection((host, int(port)), timeout=30) as sock:
        sock.sendall(payload)
        answer = b""
        while chunk := sock.recv(65536):
            answer += chunk
    return answer


@pytest.mark.parametrize("chunked", [False, True])
def test_a_client_that_sends_its_whole_body_first_reads_the_413(
    tight_server: str, chunked: bool
) -> None:
    # the 413 went out before the body was read and the connection closed with data unread:
    # the kernel then resets it, and a client that writes everything before reading (Node's
    # fetch) got ECONNRESET instead of the answer
    big = json.dumps({"problem": {"nodes": list(range(400_000))}}).encode()
    assert 1_000_000 < len(big) < 4 * 1_000_000
    for _ in range(3):
        answer = _post_whole_body_then_read(tight_server, big, chunked)
        assert answer.startswith(b"HTTP/1.1 413"), answer[:200]
        assert b"1000000 bytes" in answer


def test_a_client_that_waits_for_100_continue_gets_the_413_without_uploading(
    tight_server: str,
) -> None:
    # reading the body to drain it made uvicorn answer "100 Continue", inviting the upload
    host, port = tight_server.removeprefix("http://").rsplit(":", 1)
    head = (
        f"POST /v1/decisions HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json\r\n"
        "Content-Length: 2000000\r\nExpect: 100-continue\r\n\r\n"
    )
    with socket.create_connection((host, int(port)), timeout=30) as sock:
        sock.sendall(head.encode())
        answer = b""
        while chunk := sock.recv(65536):
            answer += chunk
    assert answer.startswith(b"HTTP/1.1 413"), answer[:200]


def test_too_many_nodes_or_items_is_413(tight_server: str) -> None:
    problem = problem_to_dict(random_problem(201, seed=1)[0])
    r = post(tight_server, "/v1/decisions", {"problem": problem})
    assert r.status_code == 413 and "201 nodes" in r.json()["detail"]
    regions = {**REGIONS_REQUEST, "nodes": list(range(201))}
    assert post(tight_server, "/v1/regions", regions).status_code == 413
    r = post(tight_server, "/v1/decisions/batch", {"items": [DECISION_REQUEST] * 4})
    assert r.status_code == 413 and "at most 3" in r.json()["detail"]
    r = post(
        tight_server, "/v1/decisions/batch", {"items": [DECISION_REQUEST, {"problem": problem}]}
    )
    assert r.status_code == 200
    assert [(x["kind"], x["status_code"]) for x in r.json()["items"]] == [
        ("decision", 200),
        ("error", 413),
    ]


# --- saturation and the hard deadline ----------------------------------------------------------


def post_when_free(url: str, path: str, payload: Any) -> httpx.Response:
    """POST, retrying while the single solver slot is busy or being replaced (503)."""
    deadline = time.monotonic() + 30.0
    while True:
        r = post(url, path, payload)
        if r.status_code != 503 or time.monotonic() > deadline:
            return r
        time.sleep(0.05)


def _wait_until(predicate: Callable[[], bool], timeout: float = 30.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.02)
    return False


@contextmanager
def while_busy(url: str, path: str, payload: Any) -> Iterator[list[httpx.Response]]:
    """POST ``payload`` in a thread and enter once the single slot is busy with it; the list
    holds the answer after the block."""
    answers: list[httpx.Response] = []
    caller = threading.Thread(target=lambda: answers.append(post_when_free(url, path, payload)))
    caller.start()
    try:
        assert _wait_until(lambda: httpx.get(f"{url}/v1/health/ready").json()["busy"] == 1)
        yield answers
    finally:
        caller.join()


def test_full_pool_is_503_with_retry_after(tight_server: str) -> None:
    slow = {
        "problem": problem_to_dict(random_problem(150, seed=3)[0]),
        "method": "milp",
        "options": {"time_limit": 1.5},
    }
    with while_busy(tight_server, "/v1/decisions", slow) as answers:
        r = post(tight_server, "/v1/decisions", DECISION_REQUEST)
        assert r.status_code == 503
        assert r.headers["retry-after"] == "2"
        assert "busy" in r.json()["detail"]
        batch = post(tight_server, "/v1/decisions/batch", {"items": [DECISION_REQUEST]})
        assert batch.status_code == 200, batch.text
        item = batch.json()["items"][0]
        assert (item["kind"], item["status_code"], item["decision"]) == ("error", 503, None)
        assert "no solver slot" in item["detail"]
        assert batch.headers["retry-after"] == "2"  # as the lone request's 503 says
    assert answers[0].status_code == 200
    end = time.monotonic() + 30.0
    while True:  # once the slot is free again, a served batch carries no Retry-After
        calm = post(tight_server, "/v1/decisions/batch", {"items": [DECISION_REQUEST]})
        if calm.json()["items"][0]["status_code"] != 503 or time.monotonic() > end:
            break
        time.sleep(0.2)
    assert calm.json()["items"][0]["status_code"] == 200
    assert "retry-after" not in calm.headers
    assert answers[0].json()["status"] in ("OPTIMAL", "FEASIBLE", "NO_SOLUTION_FOUND")


def test_hard_deadline_answers_no_solution_and_the_server_keeps_serving(
    tight_server: str,
) -> None:
    problem = problem_to_dict(random_problem(150, seed=3)[0])
    # Deadline = time_limit + margin = 2 ms: far less than scoring 150 nodes takes.
    request = {"problem": problem, "method": "milp", "options": {"time_limit": 0.001}}
    r = post_when_free(tight_server, "/v1/decisions", request)
    assert r.status_code == 200, r.text
    body = r.json()
    assert (body["status"], body["limit"]) == ("NO_SOLUTION_FOUND", "TIME")
    assert "deadline" in body["message"]
    assert body["deleted_links"] == [] and body["added_links"] == []
    assert body["central_node"] == body["fallback_central_node"] == problem["central_node"]
    assert body["cost_before"] is None and body["diameter_after"] is None
    assert body["provenance"]["method"] == "milp"
    # The overrunning worker was replaced: the next request is served (503 until then).
    assert post_when_free(tight_server, "/v1/decisions", DECISION_REQUEST).status_code == 200
    assert httpx.get(f"{tight_server}/v1/health/ready").status_code == 200


def _children(pid: int) -> list[int]:
    out: list[int] = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        out += [int(c) for c in (task / "children").read_text().split()]
    return out


def solver_workers(url: str) -> list[int]:
    """Pids of the server's live solver workers: the children of its children (uvicorn ->
    multiprocessing's fork server -> workers; the resource tracker has no children)."""
    pid = server_pid(int(url.rsplit(":", 1)[1]))
    assert pid is not None
    workers = []
    for child in _children(pid):
        for grandchild in _children(child):
            stat = Path(f"/proc/{grandchild}/stat").read_text().rsplit(")", 1)[1].split()
            if stat[0] not in ("Z", "X"):
                workers.append(grandchild)
    return workers


@pytest.mark.parametrize("path", ["/v1/decisions", "/v1/decisions/batch"])
def test_killed_worker_is_a_numerical_error_and_is_replaced(tight_server: str, path: str) -> None:
    problem = problem_to_dict(random_problem(150, seed=3)[0])
    slow = {"problem": problem, "method": "milp", "options": {"time_limit": 20.0}}
    payload = slow if path == "/v1/decisions" else {"items": [slow]}
    with while_busy(tight_server, path, payload) as answers:
        # One slot, and it is busy: no replacement is warming up, so every live worker is
        # the one running the slow request (or one already being reaped).
        workers = solver_workers(tight_server)
        assert workers
        for pid in workers:
            os.kill(pid, signal.SIGKILL)
    r = answers[0]
    assert r.status_code == 200, r.text
    if path == "/v1/decisions":
        body = r.json()
    else:
        (item,) = r.json()["items"]
        assert item["status_code"] == 200 and item["detail"] is None
        body = item["decision"]
    assert (body["status"], body["limit"]) == ("NUMERICAL_ERROR", "NONE")
    assert "died" in body["message"] and "replaced" in body["message"]
    assert body["deleted_links"] == [] and body["added_links"] == []
    assert body["central_node"] == body["fallback_central_node"] == problem["central_node"]
    assert body["cost_before"] is None and body["cost_after"] is None
    assert body["diameter_after"] is None and body["budget_met"] is None
    assert body["provenance"]["method"] == "milp"
    assert body["options"]["time_limit"] == 20.0
    assert post_when_free(tight_server, "/v1/decisions", DECISION_REQUEST).status_code == 200
    assert _wait_until(lambda: httpx.get(f"{tight_server}/v1/health/ready").status_code == 200)
    assert all(pid not in solver_workers(tight_server) for pid in workers)


def test_a_killed_worker_off_the_decision_path_is_a_500_and_is_replaced(
    tight_server: str,
) -> None:
    # /v1/scores has no status field to carry a crash: a 500 naming it, without Retry-After
    # (200 nodes scored by 65536 samples take about 10 s, time enough to kill the worker)
    problem = problem_to_dict(random_problem(200, seed=3)[0])
    slow = {"problem": problem, "options": {"score_method": "montecarlo", "score_samples": 65536}}
    with while_busy(tight_server, "/v1/scores", slow) as answers:
        workers = solver_workers(tight_server)
        assert workers
        for pid in workers:
            os.kill(pid, signal.SIGKILL)

        # its only slot is being replaced (0.3-0.5 s): not ready, and said so
        def replacing() -> bool:
            ready = httpx.get(f"{tight_server}/v1/health/ready")
            return ready.status_code == 503 and ready.json()["status"] == "replacing"

        assert _wait_until(replacing, timeout=5.0)
    r = answers[0]
    assert r.status_code == 500, r.text
    assert "crashed" in r.json()["detail"] and "retry-after" not in r.headers
    assert post_when_free(tight_server, "/v1/decisions", DECISION_REQUEST).status_code == 200
