"""A request that waits in line for a solver still answers within its hard deadline."""

from __future__ import annotations

import json
import re
import socket
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from urllib.parse import urlsplit

import httpx
import pytest

from solvers import Parameters
from solvers.examples import random_problem
from solvers.interchange import problem_to_dict
from tests.live_server import running_server

TIME_LIMIT = 1.5


@pytest.fixture(scope="module")
def one_slot_server() -> Iterator[str]:
    # one solver, a waiting line, the default deadline margin (1 s)
    with running_server({"TOPOCTL_POOL_SIZE": "1", "TOPOCTL_MAX_QUEUE": "4"}) as url:
        yield url


def test_a_queued_request_gets_the_time_left_not_a_deadline_kill(one_slot_server: str) -> None:
    par = Parameters(diameter_bound=8, cost_threshold=0.02)
    problem = problem_to_dict(random_problem(50, seed=0, diameter_slack=None, parameters=par)[0])
    # the general N = 50 model is not closed in 1.5 s: the first call uses its whole limit
    request = {"problem": problem, "method": "milp", "options": {"time_limit": TIME_LIMIT}}
    body = json.dumps(request)

    def post(_: int) -> httpx.Response:
        return httpx.post(
            f"{one_slot_server}/v1/decisions",
            content=body,
            headers={"content-type": "application/json"},
            timeout=30.0,
        )

    with ThreadPoolExecutor(2) as pool:
        answers = [r.json() for r in pool.map(post, range(2))]
    for a in answers:
        # a second call served its full limit after waiting would overrun limit + margin
        # and come back NO_SOLUTION_FOUND "the hard deadline ... passed"
        assert "hard deadline" not in a["message"], a["message"]
        assert a["status"] in ("FEASIBLE", "OPTIMAL")
        assert a["deleted_links"]
    # the one that waited says so: its limit was cut by its wait in line, not by scoring
    waits = [re.search(r"before the call, ([\d.]+) s of it waiting for a solver slot", a["message"])
             for a in answers]  # fmt: skip
    assert sum(w is not None for w in waits) == 1, [a["message"] for a in answers]
    waited = next(float(w.group(1)) for w in waits if w is not None)
    assert 0.5 * TIME_LIMIT < waited < 3 * TIME_LIMIT


def _ready(url: str) -> dict[str, int]:
    r = httpx.get(f"{url}/v1/health/ready", timeout=5.0)
    return {k: r.json()[k] for k in ("busy", "waiting")}


def _wait_for(url: str, state: dict[str, int], timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if _ready(url) == state:
            return True
        time.sleep(0.05)
    return False


def test_a_client_that_disconnects_gives_up_its_slot_and_its_place(one_slot_server: str) -> None:
    par = Parameters(diameter_bound=8, cost_threshold=0.02)
    problem = problem_to_dict(random_problem(50, seed=0, diameter_slack=None, parameters=par)[0])
    # a minute of milp: the general N = 50 model is not closed in that time
    body = json.dumps({"problem": problem, "method": "milp", "options": {"time_limit": 60}})
    parts = urlsplit(one_slot_server)
    head = (
        f"POST /v1/decisions HTTP/1.1\r\nHost: {parts.netloc}\r\n"
        f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n\r\n"
    )
    clients = []
    try:
        for expected in ({"busy": 1, "waiting": 0}, {"busy": 1, "waiting": 1}):
            sock = socket.create_connection((parts.hostname, parts.port), timeout=10.0)
            sock.sendall(head.encode() + body.encode())
            clients.append(sock)
            assert _wait_for(one_slot_server, expected, timeout=15.0), _ready(one_slot_server)
    finally:
        for sock in clients:
            sock.close()
    # both walked away: the queued call leaves the line, the running one's worker is
    # replaced, instead of a minute of solving for nobody
    assert _wait_for(one_slot_server, {"busy": 0, "waiting": 0}, timeout=10.0)
    greedy = {"problem": problem, "method": "greedy"}
    end = time.monotonic() + 15.0
    while True:  # the replacement worker warms up; until then the pool answers 503
        r = httpx.post(f"{one_slot_server}/v1/decisions", json=greedy, timeout=30.0)
        if r.status_code != 503 or time.monotonic() > end:
            break
        time.sleep(0.1)
    assert r.status_code == 200 and r.json()["status"] in ("FEASIBLE", "OPTIMAL")


@pytest.mark.parametrize("path", ["/v1/scores", "/v1/decisions/evaluate"])
def test_a_client_that_disconnects_off_the_decision_path_gives_up_its_slot(
    one_slot_server: str, path: str
) -> None:
    # Monte Carlo scoring of 600 robots, 65536 samples a link (the service's most): 20 s here.
    # Only the decisions were abandoned on a disconnect: a reviewer's scoring held the only
    # slot for 11 s after its client left, and the decisions behind it missed their deadlines.
    problem = problem_to_dict(random_problem(600, seed=3)[0])
    options = {"score_method": "montecarlo", "score_samples": 65536}
    body = json.dumps({"problem": problem, "options": options})
    parts = urlsplit(one_slot_server)
    head = (
        f"POST {path} HTTP/1.1\r\nHost: {parts.netloc}\r\n"
        f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n\r\n"
    )
    sock = socket.create_connection((parts.hostname, parts.port), timeout=10.0)
    try:
        sock.sendall(head.encode() + body.encode())
        assert _wait_for(one_slot_server, {"busy": 1, "waiting": 0}, timeout=15.0)
    finally:
        sock.close()
    left = time.monotonic()
    assert _wait_for(one_slot_server, {"busy": 0, "waiting": 0}, timeout=10.0)
    assert time.monotonic() - left < 5.0
    end = time.monotonic() + 15.0  # its worker was replaced: let the next test find it warm
    while httpx.get(f"{one_slot_server}/v1/health/ready").json()["replacing"]:
        assert time.monotonic() < end
        time.sleep(0.05)


def test_batch_items_start_their_clocks_when_taken_up_and_report_the_wait(
    one_slot_server: str,
) -> None:
    par = Parameters(diameter_bound=8, cost_threshold=0.02)
    problem = problem_to_dict(random_problem(50, seed=0, diameter_slack=None, parameters=par)[0])
    item = {"problem": problem, "method": "milp", "options": {"time_limit": 1.0}}
    with ThreadPoolExecutor(1) as pool:
        answer = pool.submit(
            httpx.post,
            f"{one_slot_server}/v1/decisions/batch",
            json={"items": [item] * 3},
            timeout=60,
        )
        # a batch hands the pool pool_size items at a time: none of them waits in its line
        seen = []
        while not answer.done():
            seen.append(httpx.get(f"{one_slot_server}/v1/health/ready").json())
            time.sleep(0.02)
        r = answer.result()
    assert r.status_code == 200
    assert max(x["busy"] for x in seen) == 1 and max(x["waiting"] for x in seen) == 0, seen
    decisions = [it["decision"] for it in r.json()["items"]]
    # one slot: the items run one after the other, each for its own whole second (the third
    # would be past a deadline counted from the batch's arrival), and wall includes the wait
    for d in decisions:
        assert "hard deadline" not in d["message"] and d["status"] == "FEASIBLE", d["message"]
        assert d["timings"]["wall"] >= d["timings"]["total"]
    walls = [d["timings"]["wall"] for d in decisions]
    assert walls == sorted(walls) and walls[2] >= 2.0


@pytest.fixture(scope="module")
def no_margin_server() -> Iterator[str]:
    # one solver and no deadline margin: a decision's hard deadline is its time limit, and
    # work without a time limit (evaluate, scores, regions) has 1 s
    env = {"TOPOCTL_POOL_SIZE": "1", "TOPOCTL_MAX_QUEUE": "4", "TOPOCTL_DEADLINE_MARGIN": "0",
           "TOPOCTL_DEFAULT_DEADLINE": "1"}  # fmt: skip
    with running_server(env) as url:
        yield url


def test_the_hard_deadline_counts_from_the_arrival_of_the_body(no_margin_server: str) -> None:
    # Reading and checking 1000 robots takes far more than the 1 ms this request allows. The
    # deadline used to start only once the request was checked, so the answer blamed the
    # solver, and under load (a reviewer's 12 such requests at once) it came 1.5 s late.
    problem = problem_to_dict(random_problem(1000, seed=0)[0])
    request = {"problem": problem, "method": "milp", "options": {"time_limit": 0.001}}
    r = httpx.post(f"{no_margin_server}/v1/decisions", json=request, timeout=30.0)
    assert r.status_code == 200, r.text
    answer = r.json()
    assert (answer["status"], answer["limit"]) == ("NO_SOLUTION_FOUND", "TIME")
    assert "while the request was read and checked" in answer["message"], answer["message"]
    assert answer["timings"]["wall"] > 0.001 and answer["deleted_links"] == []


def test_an_idle_server_does_not_say_a_request_waited_for_a_slot(one_slot_server: str) -> None:
    # Reading and checking 1000 robots takes more than 5% of 0.3 s, so the method's limit is
    # cut; with the deadline counted from arrival that time was called a wait in line on an
    # idle server (a reviewer's single request)
    assert _wait_for(one_slot_server, {"busy": 0, "waiting": 0}, timeout=15.0)
    # 20 000 links: handing them to the worker takes over 10 ms, once also called a wait
    dense = random_problem(1000, seed=0, comm_degree=52.0, base_degree=40.0)[0]
    problem = problem_to_dict(dense)
    request = {"problem": problem, "method": "milp", "options": {"time_limit": 0.5}}
    r = httpx.post(f"{one_slot_server}/v1/decisions", json=request, timeout=30.0)
    assert r.status_code == 200, r.text
    message = r.json()["message"]
    assert "had passed before the call" in message and "solver slot" not in message, message


def test_a_deadline_that_passes_in_line_says_the_request_waited(no_margin_server: str) -> None:
    par = Parameters(diameter_bound=8, cost_threshold=0.02)
    problem = problem_to_dict(random_problem(50, seed=0, diameter_slack=None, parameters=par)[0])
    slow = {"problem": problem, "method": "milp", "options": {"time_limit": 3.0}}
    quick = {"problem": problem, "method": "milp", "options": {"time_limit": 0.3}}
    with ThreadPoolExecutor(1) as pool:
        first = pool.submit(httpx.post, f"{no_margin_server}/v1/decisions", json=slow, timeout=30)
        assert _wait_for(no_margin_server, {"busy": 1, "waiting": 0}, timeout=15.0)
        r = httpx.post(f"{no_margin_server}/v1/decisions", json=quick, timeout=30.0)
        assert first.result().status_code == 200
    answer = r.json()
    assert (answer["status"], answer["limit"]) == ("NO_SOLUTION_FOUND", "TIME")
    # it never reached a solver: the answer used to say one was stopped
    assert "while the request waited for a solver slot" in answer["message"], answer["message"]


def test_an_evaluation_whose_deadline_passes_in_line_says_it_waited(no_margin_server: str) -> None:
    par = Parameters(diameter_bound=8, cost_threshold=0.02)
    problem = problem_to_dict(random_problem(50, seed=0, diameter_slack=None, parameters=par)[0])
    slow = {"problem": problem, "method": "milp", "options": {"time_limit": 3.0}}
    evaluation = {"problem": problem, "deleted_links": [], "added_links": []}
    with ThreadPoolExecutor(1) as pool:
        first = pool.submit(httpx.post, f"{no_margin_server}/v1/decisions", json=slow, timeout=30)
        assert _wait_for(no_margin_server, {"busy": 1, "waiting": 0}, timeout=15.0)
        r = httpx.post(f"{no_margin_server}/v1/decisions/evaluate", json=evaluation, timeout=30)
        assert first.result().status_code == 200
    assert r.status_code == 504, r.text
    assert r.json()["detail"] == (
        "the evaluation overran the hard deadline of 1 s while the request waited for a solver slot"
    )
