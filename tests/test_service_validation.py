"""Validation at the edge on a real server: every bad input is a 422 in FastAPI's shape naming
the field in ``loc`` (sizes, saturation and the deadline are in tests/test_service_limits.py).
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from typing import Any

import httpx
import pytest

from service.schemas.examples import DECISION_REQUEST, PROBLEM, REGIONS_REQUEST
from tests.live_server import post

JSON = {"content-type": "application/json"}
BODY = ["body"]
PB = ["body", "problem"]


def request_with(edit: Callable[[dict[str, Any]], None]) -> dict[str, Any]:
    request = copy.deepcopy(DECISION_REQUEST)
    edit(request)
    return request


def assert_422(response: httpx.Response, loc: list[Any], fragment: str = "") -> dict[str, Any]:
    """A 422 in FastAPI's shape whose first error is at ``loc`` and mentions ``fragment``."""
    assert response.status_code == 422, response.text
    detail = response.json()["detail"]
    assert isinstance(detail, list) and detail
    assert all({"loc", "msg", "type"} <= set(d) for d in detail)
    first: dict[str, Any] = detail[0]
    assert first["loc"] == loc, detail
    assert fragment.lower() in first["msg"].lower(), first["msg"]
    return first


def _disjoint_balls(r: dict[str, Any]) -> None:
    r["problem"]["regions"][3] = {
        "kind": "ball_intersection",
        "balls": [
            {"centre": {"x": 0.5, "y": 0.6}, "radius": 0.1},
            {"centre": {"x": 5.0, "y": 0.6}, "radius": 0.1},
        ],
    }


def _isolated_node(r: dict[str, Any]) -> None:
    r["problem"]["nodes"].append("e")
    r["problem"]["regions"].append({"kind": "ball", "centre": {"x": 3, "y": 3}, "radius": 0.1})


CASES: dict[str, tuple[Callable[[dict[str, Any]], None], list[Any], str]] = {
    "unknown node in a link": (
        lambda r: r["problem"]["links"].append(["a", "q"]),
        [*PB, "links", 5],
        "unknown node 'q'",
    ),
    "self-loop": (lambda r: r["problem"]["links"].append(["c", "c"]), [*PB, "links", 5], "self"),
    "duplicate link": (
        lambda r: r["problem"]["links"].append(["b", "a"]),
        [*PB, "links", 5],
        "duplicate",
    ),
    "duplicate candidate link": (
        lambda r: r["problem"]["candidate_links"].append(["d", "a"]),
        [*PB, "candidate_links", 1],
        "duplicate",
    ),
    "NaN coordinate": (
        lambda r: r["problem"]["regions"][2]["centre"].update(x=float("nan")),
        [*PB, "regions", 2, "centre", "x"],
        "finite",
    ),
    "infinite parameter": (
        lambda r: r["problem"]["parameters"].update(c_max=float("inf")),
        [*PB, "parameters", "c_max"],
        "finite",
    ),
    "negative radius": (
        lambda r: r["problem"]["regions"][1].update(radius=-0.1),
        [*PB, "regions", 1, "radius"],
        "greater than or equal",
    ),
    "empty region": (_disjoint_balls, [*PB, "regions", 3], "empty"),
    "disconnected base graph": (_isolated_node, [*PB, "links"], "not connected"),
    "largest link cost underflows": (
        lambda r: r["problem"]["parameters"].update(c_max=1e-300, communication_radius=1e-12),
        [*PB, "parameters", "c_max"],
        "largest link cost",
    ),
    "cost slope whose sums overflow": (  # was a 500 from relaxation, nonsense from greedy
        lambda r: r["problem"]["parameters"].update(c_max=1e308),
        [*PB, "parameters", "c_max"],
        "less than or equal to 1000000000000",
    ),
    "diameter bound beyond a double": (  # was a 500 (OverflowError in the core)
        lambda r: r["problem"]["parameters"].update(diameter_bound=10**400),
        [*PB, "parameters", "diameter_bound"],
        "less than or equal to 9007199254740991",
    ),
    "parameter out of range": (
        lambda r: r["problem"]["parameters"].update(rho_m=1.5),
        [*PB, "parameters", "rho_m"],
        "less than 1",
    ),
    "diameter bound zero": (
        lambda r: r["problem"]["parameters"].update(diameter_bound=0),
        [*PB, "parameters", "diameter_bound"],
        "greater than or equal to 1",
    ),
    "unknown method": (lambda r: r.update(method="simplex"), [*BODY, "method"], "'simplex'"),
    "unknown option": (
        lambda r: r["options"].update(colour="red"),
        [*BODY, "options", "colour"],
        "does not take option 'colour'",
    ),
    "option not for this method": (
        lambda r: r["options"].update(time_limit=1.0),
        [*BODY, "options", "time_limit"],
        "'greedy' does not take option 'time_limit'",
    ),
    "option value out of range": (
        lambda r: r["options"].update(score_samples=0),
        [*BODY, "options", "score_samples"],
        "greater than or equal to 1",
    ),
    "seed beyond what JSON clients hold exactly": (
        lambda r: r["options"].update(seed=2**53),
        [*BODY, "options", "seed"],
        "less than or equal to 9007199254740991",
    ),
    "option not among the choices": (
        lambda r: r["options"].update(candidate_order="random"),
        [*BODY, "options", "candidate_order"],
        "'cost' or 'paper'",
    ),
    "extra field in the problem": (
        lambda r: r["problem"].update(colour="red"),
        [*PB, "colour"],
        "extra",
    ),
    "extra field in the request": (lambda r: r.update(priority=1), [*BODY, "priority"], "extra"),
    "extra coordinate": (
        lambda r: r["problem"]["regions"][0]["centre"].update(w=1.0),
        [*PB, "regions", 0, "centre", "w"],
        "extra",
    ),
    "unknown region kind": (
        lambda r: r["problem"]["regions"][0].update(kind="box"),
        [*PB, "regions", 0],
        "'ball', 'ball_intersection'",
    ),
    "region count differs from node count": (
        lambda r: r["problem"]["regions"].pop(),
        [*PB, "regions"],
        "one region per node",
    ),
    "duplicate node": (
        lambda r: r["problem"]["nodes"].__setitem__(3, "a"),
        [*PB, "nodes", 3],
        "dup",
    ),
    "unknown central node": (
        lambda r: r["problem"].update(central_node="z"),
        [*PB, "central_node"],
        "unknown node",
    ),
    "number given as a string": (
        lambda r: r["problem"]["regions"][0].update(radius="0.1"),
        [*PB, "regions", 0, "radius"],
        "valid number",
    ),
    "node label neither integer nor string": (
        lambda r: r["problem"]["nodes"].__setitem__(0, 1.5),
        [*PB, "nodes", 0],
        "valid",
    ),
    "missing radius of a ball": (
        lambda r: r["problem"]["regions"][1].pop("radius"),
        [*PB, "regions", 1, "radius"],
        "required",
    ),
    "integer label beyond what JSON clients hold": (
        lambda r: r["problem"]["nodes"].__setitem__(0, 10**30),
        [*PB, "nodes", 0],
        "less than or equal to 9007199254740991",
    ),
    "link with three ends": (
        lambda r: r["problem"]["links"][0].append("c"),
        [*PB, "links", 0],
        "at most 2",
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_decision_request_is_422_naming_the_field(live_server: str, case: str) -> None:
    edit, loc, fragment = CASES[case]
    assert_422(post(live_server, "/v1/decisions", request_with(edit)), loc, fragment)


def test_a_bad_label_is_one_error_not_one_per_member_of_the_union(live_server: str) -> None:
    for bad, fragment in ((True, "a boolean"), (None, "null"), ("x" * 300, "256 characters")):
        r = post(live_server, "/v1/decisions", request_with(
            lambda req, bad=bad: req["problem"]["nodes"].__setitem__(0, bad)))  # fmt: skip
        first = assert_422(r, [*PB, "nodes", 0], fragment)
        assert len(r.json()["detail"]) == 1, r.json()["detail"]
        assert first["type"] == "node_label"


def test_nan_sent_as_the_raw_literal(live_server: str) -> None:
    text = json.dumps(DECISION_REQUEST).replace('"radius": 0.05', '"radius": NaN', 1)
    assert "NaN" in text
    r = httpx.post(f"{live_server}/v1/decisions", content=text, headers=JSON)
    assert_422(r, [*PB, "regions", 0, "radius"], "finite")
    text = json.dumps(DECISION_REQUEST).replace('"rho_m": 0.6', '"rho_m": -Infinity')
    r = httpx.post(f"{live_server}/v1/decisions", content=text, headers=JSON)
    assert_422(r, [*PB, "parameters", "rho_m"], "finite")
    # budget takes +Infinity (no budget), so NaN gets a message of its own
    request = copy.deepcopy(DECISION_REQUEST)
    request["problem"]["parameters"]["budget"] = 12345.0
    text = json.dumps(request).replace("12345.0", "NaN")
    r = httpx.post(f"{live_server}/v1/decisions", content=text, headers=JSON)
    assert_422(r, [*PB, "parameters", "budget"], "got NaN")


def test_lengths_too_large_for_double_precision_are_422(live_server: str) -> None:
    request = copy.deepcopy(DECISION_REQUEST)
    request["problem"]["regions"][0]["centre"]["x"] = 1e160
    r = post(live_server, "/v1/decisions", request)
    assert_422(r, [*PB, "regions", 0, "centre", "x"], "less than or equal to 1000000000000")


def test_malformed_json_is_422(live_server: str) -> None:
    r = httpx.post(f"{live_server}/v1/decisions", content=b'{"problem": ', headers=JSON)
    assert r.status_code == 422
    assert r.json()["detail"][0]["type"] == "json_invalid"


def test_malformed_json_says_where(live_server: str) -> None:
    # a reviewer's finding: the offset FastAPI gives was dropped with the path steps, so a
    # 7-line body with a trailing comma was only "JSON decode error"
    text = json.dumps({"problem": PROBLEM, "method": "greedy"}, indent=2)
    broken = text.replace('"method": "greedy"', '"method": "greedy",', 1)
    with pytest.raises(json.JSONDecodeError) as python_says:
        json.loads(broken)
    r = httpx.post(f"{live_server}/v1/decisions", content=broken.encode(), headers=JSON)
    assert r.status_code == 422
    (error,) = r.json()["detail"]
    assert error["loc"] == ["body"] and error["type"] == "json_invalid"
    where = f"line {python_says.value.lineno}, column {python_says.value.colno}"
    assert where in error["msg"] and f"character {python_says.value.pos}" in error["msg"]


@pytest.mark.parametrize(
    ("path", "body", "expected"),
    [
        ("/v1/decisions", {"method": "greedy"}, "method 'greedy' does not take option"),
        ("/v1/decisions/evaluate", {"deleted_links": [], "added_links": []}, "is not an option"),
        ("/v1/scores", {}, "is not an option"),
    ],
)
def test_a_misspelled_option_is_an_unknown_option_with_the_names(
    live_server: str, path: str, body: dict[str, Any], expected: str
) -> None:
    # it came back as pydantic's "Extra inputs are not permitted" (extra_forbidden), where
    # a name the method does not take got unknown_option and the accepted names
    request = {"problem": copy.deepcopy(PROBLEM), **body, "options": {"candidate_ordr": "cost"}}
    r = post(live_server, path, request)
    assert r.status_code == 422, r.text
    (error,) = r.json()["detail"]
    assert error["loc"] == ["body", "options", "candidate_ordr"]
    assert error["type"] == "unknown_option" and expected in error["msg"], error
    # a decision's options for a decision; the scoring ones for evaluate without a method
    assert ("candidate_order" in error["msg"]) == (path == "/v1/decisions")
    assert "seed" in error["msg"]


def test_an_option_the_scores_do_not_take_is_not_listed_as_taken(live_server: str) -> None:
    # a reviewer's finding: "'central_node_rule' is not an option; the options are: ...,
    # central_node_rule" (the decisions' scoring options, not those of /v1/scores)
    for extra in ({}, {"method": "greedy"}):  # a stray method is refused, not read
        request = {"problem": copy.deepcopy(PROBLEM), "options": {"central_node_rule": "fixed"}}
        detail = post(live_server, "/v1/scores", {**request, **extra}).json()["detail"]
        error = next(e for e in detail if e["loc"][-1] == "central_node_rule")
        assert error["type"] == "unknown_option"
        taken = error["msg"].split("the options are: ")[1].split(", ")
        assert "central_node_rule" not in taken and "seed" in taken


def test_a_misspelled_option_in_a_batch_item_is_an_unknown_option(live_server: str) -> None:
    bad = {**DECISION_REQUEST, "options": {"seeed": 1}}
    item = post(live_server, "/v1/decisions/batch", {"items": [bad]}).json()["items"][0]
    (error,) = item["detail"]
    assert error["loc"] == ["body", "items", 0, "options", "seeed"]
    assert error["type"] == "unknown_option" and "does not take option 'seeed'" in error["msg"]


def test_a_body_declared_as_not_json_is_415(live_server: str) -> None:
    body = json.dumps(DECISION_REQUEST).encode()
    for kind in ("text/plain", "application/x-www-form-urlencoded"):
        r = httpx.post(f"{live_server}/v1/decisions", content=body, headers={"content-type": kind})
        assert r.status_code == 415 and kind in r.json()["detail"], r.text
    for headers in ({"content-type": "application/json; charset=utf-8"}, {}):
        r = httpx.post(f"{live_server}/v1/decisions", content=body, headers=headers)
        assert r.status_code == 200, r.text


def test_evaluate_and_regions_validate_too(live_server: str) -> None:
    bad = {"problem": request_with(lambda r: r["problem"]["links"].append(["a", "a"]))["problem"]}
    assert_422(post(live_server, "/v1/decisions/evaluate", bad), [*PB, "links", 5], "self")
    opts = {"problem": PROBLEM, "options": {"candidate_order": "cost"}}
    assert_422(
        post(live_server, "/v1/decisions/evaluate", opts), [*BODY, "options", "candidate_order"]
    )
    regions = copy.deepcopy(REGIONS_REQUEST)
    regions["estimator"]["gain"] = 0.5
    assert_422(
        post(live_server, "/v1/regions", regions), [*BODY, "estimator", "gain"], "greater than 0.5"
    )
    regions = copy.deepcopy(REGIONS_REQUEST)
    regions["links"].append(["r1", "ghost"])
    assert_422(post(live_server, "/v1/regions", regions), [*BODY, "links", 2], "'ghost'")
    regions = copy.deepcopy(REGIONS_REQUEST)
    regions["reports"]["c"] = {"position": {"x": 0.0, "y": 0.0}, "timestamp": 9.0}
    assert_422(post(live_server, "/v1/regions", regions), [*BODY, "reports", "c"], "central")
    regions = copy.deepcopy(REGIONS_REQUEST)
    regions["hop_delay"] = [0.5]
    assert_422(post(live_server, "/v1/regions", regions), [*BODY, "hop_delay"], "1 delays for 2")
    regions = copy.deepcopy(REGIONS_REQUEST)
    regions["links"].append(list(reversed(regions["links"][0])))  # the same link, other way
    body = assert_422(post(live_server, "/v1/regions", regions), [*BODY, "links", 2], "duplicate")
    # in the request's own terms: no core field prefix, no node indices
    assert body["msg"] == "duplicate link: links[0] (either way round)"


def test_a_problem_mixing_planar_and_3d_points_is_a_422_at_the_first_without_z(
    live_server: str,
) -> None:
    # a forgotten z is an error, not a robot at z = 0 (scored as if it flew at sea level)
    mixed = request_with(lambda r: r["problem"]["regions"][2]["centre"].update(z=0.5))
    loc = [*PB, "regions", 0, "centre", "z"]
    assert_422(post(live_server, "/v1/decisions", mixed), loc, "have z")
    assert_422(post(live_server, "/v1/scores", {"problem": mixed["problem"]}), loc, "have z")

    def all_3d(r: dict[str, Any]) -> None:
        for region in r["problem"]["regions"]:
            region["centre"].setdefault("z", 0.0)

    explicit = copy.deepcopy(mixed)
    all_3d(explicit)
    a = post(live_server, "/v1/decisions", explicit)
    assert a.status_code == 200, a.text
    # 3-D balls score unlike planar discs: the z = 0 written out still makes the team 3-D
    planar = post(live_server, "/v1/decisions", DECISION_REQUEST).json()
    assert a.json()["cost_before"] != planar["cost_before"]
    # within one intersection too, named down to the ball
    explicit["problem"]["regions"][1] = {
        "kind": "ball_intersection",
        "balls": [
            {"centre": {"x": 0.5, "y": 0.0, "z": 0.0}, "radius": 0.1},
            {"centre": {"x": 0.5, "y": 0.05}, "radius": 0.1},
        ],
    }
    loc = [*PB, "regions", 1, "balls", 1, "centre", "z"]
    assert_422(post(live_server, "/v1/decisions", explicit), loc, "missing coordinate")


def test_a_regions_request_mixing_planar_and_3d_points_is_a_422(live_server: str) -> None:
    request = copy.deepcopy(REGIONS_REQUEST)
    request["reports"]["r2"]["position"]["z"] = 1.0
    assert_422(post(live_server, "/v1/regions", request), ["body", "central_position", "z"])
    request["central_position"]["z"] = 0.0
    assert_422(
        post(live_server, "/v1/regions", request), ["body", "reports", "r1", "position", "z"]
    )
    request["reports"]["r1"]["position"]["z"] = 0.0
    assert post(live_server, "/v1/regions", request).status_code == 200
    request["reports"]["r1"]["predicted_position"] = {"x": 2.0, "y": 0.1}
    loc = ["body", "reports", "r1", "predicted_position", "z"]
    assert_422(post(live_server, "/v1/regions", request), loc, "have z")


def test_a_batch_items_errors_carry_ctx_as_a_whole_requests_do(live_server: str) -> None:
    bad = {**DECISION_REQUEST, "options": {"seed": -1}}
    alone = post(live_server, "/v1/decisions", bad).json()["detail"][0]
    item = post(live_server, "/v1/decisions/batch", {"items": [bad]}).json()["items"][0]
    assert alone["ctx"] == {"ge": 0}
    assert item["detail"][0]["ctx"] == alone["ctx"]
    assert item["detail"][0]["loc"][-1] == alone["loc"][-1] == "seed"


@pytest.mark.parametrize(
    ("method", "options", "field", "kind"),
    [
        ("relaxation", {"objective": "keep_most"}, "objective", "invalid_option"),
        ("milp", {"formulation": "center"}, "formulation", "invalid_option"),
        ("milp", {"rounding": "many"}, "rounding", "unknown_option"),
        ("relaxation", {"max_lp_size": 2**70}, "max_lp_size", "less_than_equal"),
        ("mst_diameter", {"max_swaps": 2**53}, "max_swaps", "less_than_equal"),
    ],
)
def test_an_option_error_says_whether_the_name_or_the_value_is_wrong(
    live_server: str, method: str, options: dict[str, Any], field: str, kind: str
) -> None:
    # a reviewer's finding: bad values of options a method does take came back as
    # 'unknown_option', and integers beyond 2**53 - 1 were accepted and echoed
    body = {"problem": copy.deepcopy(DECISION_REQUEST["problem"]), "method": method}
    first = assert_422(post(live_server, "/v1/decisions", {**body, "options": options}),
                       ["body", "options", field])  # fmt: skip
    assert first["type"] == kind, first


@pytest.mark.parametrize("path", ["/v1/decisions", "/v1/decisions/evaluate"])
def test_a_tree_only_formulation_outside_tree_mode_is_refused_with_the_options(
    live_server: str, path: str
) -> None:
    # it was refused inside the method, after scoring: a 200 from evaluate, and a decision
    # whose scoring was slow ran into the hard deadline instead of a 422
    body = {
        "problem": copy.deepcopy(DECISION_REQUEST["problem"]),
        "method": "milp",
        "options": {"formulation": "center_split"},
        "deleted_links": [],
        "added_links": [],
    }
    if path == "/v1/decisions":
        del body["deleted_links"], body["added_links"]
    first = assert_422(post(live_server, path, body), ["body", "options", "formulation"],
                       "tree mode only")  # fmt: skip
    assert first["type"] == "invalid_option"
