"""Every endpoint of the HTTP service against the real server (uvicorn on loopback).

References are the decision core called in-process with the same input: the service must
hand back exactly what the core decides, estimates and evaluates.
"""

from __future__ import annotations

import copy
import time
from importlib import metadata
from typing import Any

import httpx
import pytest

from service.schemas.examples import (
    BATCH_REQUEST,
    BATCH_RESPONSE,
    DECISION,
    DECISION_REQUEST,
    EVALUATE_REQUEST,
    PROBLEM,
)
from solvers import METHODS, decide, evaluate, method_options
from solvers.examples import example_problem, random_problem
from solvers.interchange import problem_from_dict, problem_to_dict
from tests.live_server import post

JSON = {"content-type": "application/json"}


def without_timings(body: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(body)
    out.pop("timings")
    return out


# --- decisions -------------------------------------------------------------------------------


@pytest.mark.parametrize("method", ["greedy", "mst", "mst_diameter", "relaxation"])
def test_decision_matches_the_core(live_server: str, method: str) -> None:
    problem = example_problem()
    r = post(live_server, "/v1/decisions", {"problem": problem_to_dict(problem), "method": method})
    assert r.status_code == 200, r.text
    body = r.json()
    ref = decide(problem, method)
    assert body["status"] == ref.status.value
    assert [tuple(e) for e in body["deleted_links"]] == list(ref.deleted_links)
    assert [tuple(e) for e in body["added_links"]] == list(ref.added_links)
    assert body["central_node"] == ref.central_node
    assert body["fallback_central_node"] == ref.fallback_central_node
    assert body["cost_after_deletion"] == pytest.approx(ref.cost_after_deletion, rel=1e-12)
    assert body["diameter_after_deletion"] == ref.diameter_after_deletion
    assert body["options"] == {k: v for k, v in ref.options.items()}
    assert body["details"] == dict(ref.details)
    assert body["provenance"]["method"] == method
    assert body["provenance"]["seed"] == 0
    assert body["timings"]["wall"] >= body["timings"]["total"] > 0


def test_decision_example_and_string_labels(live_server: str) -> None:
    r = post(live_server, "/v1/decisions", DECISION_REQUEST)
    assert r.status_code == 200, r.text
    body = r.json()
    ref = decide(problem_from_dict(PROBLEM), "greedy", seed=0, candidate_order="cost")
    assert [tuple(e) for e in body["deleted_links"]] == list(ref.deleted_links)
    assert body["central_node"] == ref.central_node == "b"


def test_published_examples_are_what_the_server_answers(live_server: str) -> None:
    # the OpenAPI examples of answers are the answers to the examples of requests
    r = post(live_server, "/v1/decisions", DECISION_REQUEST).json()
    skip = {"timings", "provenance"}  # wall times and versions vary
    assert {k: v for k, v in r.items() if k not in skip} == {
        k: v for k, v in DECISION.items() if k not in skip
    }
    batch = post(live_server, "/v1/decisions/batch", BATCH_REQUEST).json()
    expected = BATCH_RESPONSE["items"]
    assert [i["status_code"] for i in batch["items"]] == [i["status_code"] for i in expected]
    assert [i["kind"] for i in batch["items"]] == [i["kind"] for i in expected]
    assert batch["items"][1]["detail"] == expected[1]["detail"]


def test_core_dict_with_no_budget_is_a_valid_body(live_server: str) -> None:
    # problem_to_dict writes no budget as null (strict JSON); the literal Infinity, which
    # Python's json writes for inf, is accepted too
    data = problem_to_dict(example_problem())
    assert data["parameters"]["budget"] is None
    for budget in (None, float("inf")):
        data["parameters"]["budget"] = budget
        r = post(live_server, "/v1/decisions", {"problem": data})
        assert r.status_code == 200, r.text
        assert r.json()["budget_met"] is True


def test_same_input_and_seed_same_answer(live_server: str) -> None:
    options = {"score_method": "montecarlo", "score_samples": 64, "seed": 11}
    request: dict[str, Any] = {
        "problem": problem_to_dict(random_problem(25, seed=4)[0]),
        "method": "greedy",
        "options": options,
    }
    first, second = (post(live_server, "/v1/decisions", request).json() for _ in range(2))
    assert without_timings(first) == without_timings(second)
    other = post(live_server, "/v1/decisions", {**request, "options": {**options, "seed": 12}})
    assert other.status_code == 200
    assert other.json()["provenance"]["input_hash"] != first["provenance"]["input_hash"]
    # Defaults written out explicitly describe the same computation, hence the same hash.
    plain = post(live_server, "/v1/decisions", {"problem": request["problem"]}).json()
    explicit = post(
        live_server,
        "/v1/decisions",
        {"problem": request["problem"], "method": "greedy", "options": {"seed": 0}},
    ).json()
    assert plain["provenance"]["input_hash"] == explicit["provenance"]["input_hash"]


@pytest.mark.parametrize("rounding", ["basic", "many"])
def test_relaxation_rounding_over_http_is_the_cores(live_server: str, rounding: str) -> None:
    problem, _ = random_problem(20, seed=1)
    body = {"problem": problem_to_dict(problem), "method": "relaxation"}
    r = post(live_server, "/v1/decisions", {**body, "options": {"rounding": rounding}})
    assert r.status_code == 200, r.text
    ref = decide(problem, "relaxation", rounding=rounding)
    got = r.json()
    assert got["options"]["rounding"] == rounding
    assert [tuple(e) for e in got["deleted_links"]] == list(ref.deleted_links)
    assert got["details"] == dict(ref.details)
    bad = post(live_server, "/v1/decisions", {**body, "options": {"rounding": "bogus"}})
    assert bad.status_code == 422
    [error] = bad.json()["detail"]
    assert error["loc"] == ["body", "options", "rounding"]
    assert "'many' or 'basic'" in error["msg"]


def test_milp_time_limit_is_a_status(live_server: str) -> None:
    problem, _ = random_problem(150, seed=3)
    start = time.perf_counter()
    r = post(
        live_server,
        "/v1/decisions",
        {"problem": problem_to_dict(problem), "method": "milp", "options": {"time_limit": 1.0}},
    )
    elapsed = time.perf_counter() - start
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["status"] in ("OPTIMAL", "FEASIBLE", "NO_SOLUTION_FOUND")
    if body["status"] != "OPTIMAL":
        assert body["limit"] == "TIME"
    assert body["options"]["time_limit"] == 1.0
    assert elapsed < 2.0  # the requirement: a 1 s limit answers within 2 s


def test_slow_scoring_shortens_the_search_instead_of_missing_the_deadline(
    live_server: str,
) -> None:
    # a reviewer's case: Monte Carlo scoring of 120 robots' links took seconds, then milp
    # spent its whole time_limit, and the hard deadline (time_limit + 1 s) killed it: an
    # empty NO_SOLUTION_FOUND where the core returns a decision
    problem, _ = random_problem(120, seed=0)
    options = {"time_limit": 6.0, "score_method": "montecarlo", "score_samples": 32768}
    body = {"problem": problem_to_dict(problem), "method": "milp", "options": options}
    r = post(live_server, "/v1/decisions", body)
    assert r.status_code == 200, r.text
    got = r.json()
    assert "hard deadline" not in got["message"]
    assert got["status"] == "FEASIBLE" and got["limit"] == "TIME", got["message"]
    assert got["deleted_links"] and got["options"]["time_limit"] == 6.0
    assert got["timings"]["scoring"] > 0.0


def test_time_limit_is_capped_by_the_server(live_server: str) -> None:
    r = post(
        live_server,
        "/v1/decisions",
        {"problem": PROBLEM, "method": "milp", "options": {"time_limit": 1e6}},
    )
    assert r.status_code == 200, r.text
    assert r.json()["options"]["time_limit"] == 120.0  # max_time_limit
    # and the answer says so (the echoed options were the only sign of it)
    assert "time_limit 1000000 s capped to 120 s" in r.json()["message"]
    within = {"problem": PROBLEM, "method": "milp", "options": {"time_limit": 120.0}}
    assert "capped" not in post(live_server, "/v1/decisions", within).json()["message"]


# --- batch -----------------------------------------------------------------------------------


def test_batch_one_bad_item_does_not_sink_the_others(live_server: str) -> None:
    bad = copy.deepcopy(DECISION_REQUEST)
    bad["problem"]["links"].append(["a", "zz"])
    mst = {**DECISION_REQUEST, "method": "mst", "options": {}}
    items = [DECISION_REQUEST, bad, mst, {"problem": 5}]
    r = post(live_server, "/v1/decisions/batch", {"items": items})
    assert r.status_code == 200, r.text
    results = r.json()["items"]
    assert [x["index"] for x in results] == [0, 1, 2, 3]
    assert [x["status_code"] for x in results] == [200, 422, 200, 422]
    assert [x["kind"] for x in results] == ["decision", "error", "decision", "error"]
    alone = post(live_server, "/v1/decisions", DECISION_REQUEST).json()
    assert without_timings(results[0]["decision"]) == without_timings(alone)
    assert results[2]["decision"]["method"] == "mst"
    assert results[1]["decision"] is None
    assert results[1]["detail"][0]["loc"] == ["body", "items", 1, "problem", "links", 5]
    # a schema error inside an item: its loc is a path into the item as sent
    negative = copy.deepcopy(DECISION_REQUEST)
    negative["problem"]["regions"][0]["radius"] = -1.0
    r = post(live_server, "/v1/decisions/batch", {"items": [negative]})
    loc = r.json()["items"][0]["detail"][0]["loc"]
    assert loc == ["body", "items", 0, "problem", "regions", 0, "radius"]
    assert "zz" in results[1]["detail"][0]["msg"]
    assert results[3]["detail"][0]["loc"][:4] == ["body", "items", 3, "problem"]


# --- evaluate --------------------------------------------------------------------------------


def test_evaluate_matches_the_core(live_server: str) -> None:
    r = post(live_server, "/v1/decisions/evaluate", EVALUATE_REQUEST)
    assert r.status_code == 200, r.text
    body = r.json()
    ref = evaluate(problem_from_dict(PROBLEM), [("a", "c")], [], seed=0)
    for key in ("cost_before", "cost_after_deletion", "cost_after"):
        assert body[key] == pytest.approx(getattr(ref, key), rel=1e-12)
    for key in ("diameter_after_deletion", "central_node", "budget_met", "feasible"):
        assert body[key] == getattr(ref, key)
    assert body["provenance"]["method"] == "evaluate"


def test_evaluate_confirms_the_service_decision(live_server: str) -> None:
    problem = problem_to_dict(example_problem())
    decision = post(live_server, "/v1/decisions", {"problem": problem}).json()
    r = post(
        live_server,
        "/v1/decisions/evaluate",
        {
            "problem": problem,
            "deleted_links": decision["deleted_links"],
            "added_links": decision["added_links"],
        },
    )
    assert r.status_code == 200, r.text
    ev = r.json()
    assert ev["feasible"] is True and ev["violations"] == []
    assert ev["cost_after_deletion"] == pytest.approx(decision["cost_after_deletion"], rel=1e-12)
    assert ev["cost_after"] == pytest.approx(decision["cost_after"], rel=1e-12)
    assert ev["diameter_after"] == decision["diameter_after"]
    assert ev["central_node"] == decision["central_node"]


def test_evaluate_takes_a_decisions_own_method_and_options(live_server: str) -> None:
    # a milp decision's options (time_limit, formulation, ...) were refused as extra fields
    problem = problem_to_dict(example_problem())
    body = {"problem": problem, "method": "milp", "options": {"time_limit": 5.0, "seed": 2}}
    decision = post(live_server, "/v1/decisions", body).json()
    proposal = {
        "problem": problem,
        "deleted_links": decision["deleted_links"],
        "added_links": decision["added_links"],
        "options": decision["options"],
    }
    r = post(live_server, "/v1/decisions/evaluate", {**proposal, "method": decision["method"]})
    assert r.status_code == 200, r.text
    ev = r.json()
    assert ev["feasible"] is True
    assert ev["cost_after_deletion"] == pytest.approx(decision["cost_after_deletion"], rel=1e-12)
    without = post(live_server, "/v1/decisions/evaluate", proposal)
    assert without.status_code == 422
    assert ["body", "options", "formulation"] in [e["loc"] for e in without.json()["detail"]]
    typo = {**proposal, "method": "milp", "options": {"time_limt": 1.0}}
    bad = post(live_server, "/v1/decisions/evaluate", typo)
    assert bad.status_code == 422
    assert bad.json()["detail"][0]["loc"][:2] == ["body", "options"]


def test_evaluate_names_a_bad_proposed_link(live_server: str) -> None:
    request = {**EVALUATE_REQUEST, "deleted_links": [["a", "b"], ["a", "d"]]}
    r = post(live_server, "/v1/decisions/evaluate", request)
    assert r.status_code == 422
    detail = r.json()["detail"][0]
    assert detail["loc"] == ["body", "deleted_links", 1]  # a-d is a candidate, not a base link
    assert "base link" in detail["msg"]


# --- methods, health, version ----------------------------------------------------------------


def test_methods_list_the_registry(live_server: str) -> None:
    r = httpx.get(f"{live_server}/v1/methods")
    assert r.status_code == 200
    methods = {m["name"]: m for m in r.json()["methods"]}
    assert list(methods) == list(METHODS)
    for name, info in methods.items():
        specs = method_options(name)
        assert [o["name"] for o in info["options"]] == [n for n in specs if n != "validate"]
        assert info["time_limit"] == ("time_limit" in specs)
        for option in info["options"]:
            spec = specs[option["name"]]
            assert option["choices"] == (None if spec.choices is None else list(spec.choices))
            # The listing may be tighter than the core (the service's caps), never looser.
            for bound, core, tighter in (
                ("minimum", spec.minimum, max),
                ("maximum", spec.maximum, min),
            ):
                if core is not None:
                    assert option[bound] == tighter(option[bound], core)
            if option["name"] != "time_limit":
                assert option["default"] == spec.default
    milp = {o["name"]: o for o in methods["milp"]["options"]}
    assert milp["time_limit"]["default"] == 10.0 and milp["time_limit"]["maximum"] == 120.0
    assert milp["tree"]["type"] == "boolean"


def test_listed_bounds_are_the_ones_enforced(live_server: str) -> None:
    # A client reads GET /v1/methods to pick values: one step beyond a listed bound must be
    # a 422 naming the option, and every integer option must list its maximum (seed's cap of
    # 2**53 - 1 was enforced but not listed).
    listed = {
        option["name"]: option
        for method in httpx.get(f"{live_server}/v1/methods").json()["methods"]
        for option in method["options"]
    }
    for name in ("seed", "score_samples", "max_swaps", "max_lp_size", "lp_max_iter"):
        assert listed[name]["maximum"] is not None, name
    method_of: dict[str, str] = {}
    for method in METHODS:
        for option in method_options(method):
            method_of.setdefault(option, method)
    problem = problem_to_dict(example_problem())
    for name, option in listed.items():
        if option["type"] not in ("integer", "number"):
            continue
        integer = option["type"] == "integer"
        beyond = []
        if option["maximum"] is not None:
            beyond.append(int(option["maximum"]) + 1 if integer else option["maximum"] * 1.001)
        if option["minimum"] is not None:
            low = option["minimum"]
            beyond.append(int(low) - 1 if integer else (low * 0.999 if low > 0 else -1e-9))
        for value in beyond:
            body = {"problem": problem, "method": method_of[name], "options": {name: value}}
            r = post(live_server, "/v1/decisions", body)
            if name == "time_limit" and value > option["maximum"]:  # capped, as documented
                assert r.status_code == 200 and r.json()["options"][name] == option["maximum"]
                continue
            assert r.status_code == 422, (name, value, r.text)
            assert name in str(r.json()["detail"][0]["loc"]), (name, r.text)


def test_health_and_version(live_server: str) -> None:
    live = httpx.get(f"{live_server}/v1/health/live")
    assert live.status_code == 200 and live.json() == {"status": "alive"}
    ready = httpx.get(f"{live_server}/v1/health/ready")
    assert ready.status_code == 200
    assert ready.json()["status"] == "ready" and ready.json()["pool_size"] == 2
    version = httpx.get(f"{live_server}/v1/version").json()
    assert version["api"] == "v1"
    for package in ("numpy", "scipy", "fastapi", "pydantic", "cvxpy"):
        assert version["versions"][package] == metadata.version(package)


def test_operation_ids_are_clean(live_server: str) -> None:
    doc = httpx.get(f"{live_server}/openapi.json").json()
    ids = {op["operationId"] for path in doc["paths"].values() for op in path.values()}
    assert ids == {
        "create_decision",
        "create_decision_batch",
        "evaluate_decision",
        "build_regions",
        "score_links",
        "list_methods",
        "health_live",
        "health_ready",
        "get_version",
    }
    batch = doc["components"]["schemas"]["DecisionBatchRequest"]["properties"]["items"]
    assert batch["items"] == {"$ref": "#/components/schemas/DecisionRequest"}
    for code in ("413", "422", "503"):
        assert code in doc["paths"]["/v1/decisions"]["post"]["responses"]
