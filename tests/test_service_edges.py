"""The service at its edges: limits taken inclusively, a 504 off the decision path, media types,
the regions request's own checks, provenance seeds.

A mutation run over the service layer left these unpinned: every limit was tested only past
it (``max_nodes``, ``max_batch``, the body bytes, a report stamped ``now``, the label sizes),
and a 504 of evaluate, regions or scores, a body that is not UTF-8, a media type in capitals,
labels sharing a report key, a self-loop in the regions links and evaluate's seed were never
tried.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Iterator
from typing import Any

import httpx
import pytest
from pydantic import ValidationError

from service.config import Settings
from service.prepare import (
    check_size,
    crashed_decision,
    deadline_decision,
    prepare_decision,
)
from service.schemas import DecisionRequest
from service.schemas import Problem as ProblemModel
from service.schemas.examples import (
    DECISION_REQUEST,
    EVALUATE_REQUEST,
    REGIONS_REQUEST,
    SCORES_REQUEST,
)
from solvers.examples import random_problem
from solvers.interchange import problem_to_dict
from tests.live_server import post, running_server

JSON = {"content-type": "application/json"}


def test_a_problem_of_exactly_max_nodes_is_taken() -> None:
    n = len(DECISION_REQUEST["problem"]["nodes"])
    prepare_decision(DecisionRequest.model_validate(DECISION_REQUEST), Settings(max_nodes=n))
    check_size(n, Settings(max_nodes=n))
    with pytest.raises(Exception, match=f"{n + 1} nodes"):
        check_size(n + 1, Settings(max_nodes=n))


@pytest.mark.parametrize("kind", ["deadline", "crash"])
def test_answers_without_a_solver_result_report_the_wall_time(kind: str) -> None:
    prepared = prepare_decision(DecisionRequest.model_validate(DECISION_REQUEST), Settings())
    if kind == "deadline":
        body = deadline_decision(prepared, 1.25)
    else:
        body = crashed_decision(prepared, 1.25, "pid 1")
    assert body["timings"]["wall"] == body["timings"]["total"] == 1.25


def test_a_body_that_is_not_utf8_is_a_422(live_server: str) -> None:
    r = httpx.post(f"{live_server}/v1/decisions", content=b'{"problem": "\xff\xfe"}', headers=JSON)
    assert r.status_code == 422, r.text
    (error,) = r.json()["detail"]
    assert error["loc"] == ["body"] and error["type"] == "json_invalid"
    # says what is wrong and where, not FastAPI's "There was an error parsing the body"
    assert "not UTF-8" in error["msg"] and "0xff at offset 13" in error["msg"], error

    # any other decoding failure keeps its reason (here Python's limit on integer digits)
    r = httpx.post(
        f"{live_server}/v1/decisions", content=b'{"a": ' + b"9" * 5000 + b"}", headers=JSON
    )
    (error,) = r.json()["detail"]
    assert r.status_code == 422 and "cannot be read as JSON (ValueError: Exceeds" in error["msg"]


def test_a_body_nested_past_the_recursion_limit_is_a_422_that_says_so(live_server: str) -> None:
    deep = b"[" * 100_000 + b"]" * 100_000
    r = httpx.post(f"{live_server}/v1/decisions", content=deep, headers=JSON)
    assert r.status_code == 422, r.text
    (error,) = r.json()["detail"]
    assert error["loc"] == ["body"] and error["type"] == "json_invalid"
    assert "nested too deeply" in error["msg"], error


@pytest.mark.parametrize("kind", ["Application/JSON", "application/problem+json"])
def test_json_media_types_are_json_in_any_case(live_server: str, kind: str) -> None:
    body = json.dumps(DECISION_REQUEST).encode()
    r = httpx.post(f"{live_server}/v1/decisions", content=body, headers={"content-type": kind})
    assert r.status_code == 200, r.text


@pytest.mark.parametrize(
    ("path", "base"), [("/v1/decisions/evaluate", EVALUATE_REQUEST), ("/v1/scores", SCORES_REQUEST)]
)
def test_provenance_carries_the_seed(live_server: str, path: str, base: dict[str, Any]) -> None:
    request = copy.deepcopy(base)
    request["options"] = {**request.get("options", {}), "seed": 7}
    r = post(live_server, path, request)
    assert r.status_code == 200, r.text
    assert r.json()["provenance"]["seed"] == 7


def _regions_422(live_server: str, edit: Any) -> list[Any]:
    request = copy.deepcopy(REGIONS_REQUEST)
    edit(request)
    r = post(live_server, "/v1/regions", request)
    assert r.status_code == 422, r.text
    loc: list[Any] = r.json()["detail"][0]["loc"]
    return loc


def test_labels_that_share_a_report_key_are_a_422(live_server: str) -> None:
    # reports are keyed by str(label): 1 and "1" could not be told apart there
    def edit(r: dict[str, Any]) -> None:
        r["nodes"] = ["c", 1, "1"]
        r["reports"] = {"1": r["reports"]["r1"]}
        r["links"] = [["c", 1], [1, "1"]]

    assert _regions_422(live_server, edit) == ["body", "nodes", 2]


def test_a_self_loop_in_the_regions_links_is_a_422(live_server: str) -> None:
    loc = _regions_422(live_server, lambda r: r["links"].append(["r2", "r2"]))
    assert loc == ["body", "links", 2]


def test_a_report_stamped_now_is_taken_and_one_after_it_is_not(live_server: str) -> None:
    request = copy.deepcopy(REGIONS_REQUEST)
    request["reports"]["r1"]["timestamp"] = request["now"]
    assert post(live_server, "/v1/regions", request).status_code == 200

    def later(r: dict[str, Any]) -> None:
        r["reports"]["r1"]["timestamp"] = r["now"] + 1e-9

    assert _regions_422(live_server, later) == ["body", "reports", "r1", "timestamp"]


def _relabel(first: Any) -> dict[str, Any]:
    problem = copy.deepcopy(DECISION_REQUEST["problem"])
    old = problem["nodes"][0]

    def swap(v: Any) -> Any:
        return first if v == old else v

    problem["nodes"] = [swap(v) for v in problem["nodes"]]
    problem["links"] = [[swap(u), swap(v)] for u, v in problem["links"]]
    problem["candidate_links"] = [[swap(u), swap(v)] for u, v in problem["candidate_links"]]
    problem["central_node"] = swap(problem["central_node"])
    return problem


@pytest.mark.parametrize("label", [2**53 - 1, -(2**53 - 1), "x" * 256])
def test_labels_at_the_limit_are_taken(label: Any) -> None:
    ProblemModel.model_validate(_relabel(label))


@pytest.mark.parametrize("label", [2**53, -(2**53), "x" * 257])
def test_labels_past_the_limit_are_refused(label: Any) -> None:
    with pytest.raises(ValidationError, match="label"):
        ProblemModel.model_validate(_relabel(label))


LIMITS = {"TOPOCTL_MAX_BODY_BYTES": "400000", "TOPOCTL_MAX_BATCH": "3"}


@pytest.fixture(scope="module")
def small_server() -> Iterator[str]:
    """Small body and batch limits, and a hard deadline far below any real work."""
    with running_server({**LIMITS, "TOPOCTL_DEFAULT_DEADLINE": "0.000001"}) as url:
        yield url


def _padded(size: int) -> bytes:
    body = json.dumps(DECISION_REQUEST).encode()
    assert len(body) <= size
    return body + b" " * (size - len(body))  # JSON allows trailing white space


@pytest.mark.parametrize("declared", [True, False])
def test_a_body_of_exactly_max_body_bytes_is_taken(small_server: str, declared: bool) -> None:
    limit = int(LIMITS["TOPOCTL_MAX_BODY_BYTES"])
    for size, code in ((limit, 200), (limit + 1, 413)):
        body = _padded(size)

        def chunks(body: bytes = body) -> Iterator[bytes]:  # chunked: no Content-Length
            yield body[: len(body) // 2]
            yield body[len(body) // 2 :]

        content = body if declared else chunks()
        r = httpx.post(f"{small_server}/v1/decisions", content=content, headers=JSON)
        assert r.status_code == code, (size, r.text[:200])


def test_a_batch_of_exactly_max_batch_items_is_taken(small_server: str) -> None:
    bad = {"problem": 5}  # refused while preparing: no solver involved
    r = post(small_server, "/v1/decisions/batch", {"items": [bad] * 3})
    assert r.status_code == 200, r.text
    assert [x["status_code"] for x in r.json()["items"]] == [422] * 3
    r = post(small_server, "/v1/decisions/batch", {"items": [bad] * 4})
    assert r.status_code == 413 and "at most 3" in r.json()["detail"]


@pytest.mark.parametrize(
    ("path", "what"),
    [
        ("/v1/decisions/evaluate", "evaluation"),
        ("/v1/regions", "estimator"),
        ("/v1/scores", "scoring"),
    ],
)
def test_overrunning_the_hard_deadline_off_the_decision_path_is_a_504(
    small_server: str, path: str, what: str
) -> None:
    # no time limit here: the 1 us default deadline is below any call to a worker
    problem = problem_to_dict(random_problem(150, seed=3)[0])
    if path == "/v1/regions":
        request: dict[str, Any] = copy.deepcopy(REGIONS_REQUEST)
    elif path == "/v1/scores":
        request = {"problem": problem}
    else:
        request = {"problem": problem, "deleted_links": [], "added_links": []}
    r = post(small_server, path, request)
    assert r.status_code == 504, r.text
    assert "overran the hard deadline of 1e-06 s" in r.json()["detail"]
    assert what in r.json()["detail"]
    # reading and checking the request took the whole microsecond: said so, no solver blamed
    assert "while the request was read and checked" in r.json()["detail"]
