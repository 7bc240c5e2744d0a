"""POST /v1/regions on a real server: the estimator's regions, chained into decisions, and
its errors naming the field."""

from __future__ import annotations

import copy
from typing import Any

from service.schemas.examples import (
    REGIONS_REQUEST,
)
from solvers.interchange import region_to_dict
from solvers.regions import EstimatorParameters, ReportTable, estimate_regions
from tests.live_server import post

JSON = {"content-type": "application/json"}


# --- regions ---------------------------------------------------------------------------------


def test_regions_match_the_estimator_and_chain_into_a_decision(live_server: str) -> None:
    r = post(live_server, "/v1/regions", REGIONS_REQUEST)
    assert r.status_code == 200, r.text
    body = r.json()
    table = ReportTable(0)
    table.record(1, [2.0, 0.0], 9.5)
    table.record(2, [4.0, 0.0], 9.0)
    ref = estimate_regions(
        0, [0.0, 0.0], table, [[0, 1], [1, 2]], 10.0, EstimatorParameters(1.0, 0.1, 4.0, 3.0), 0.5
    )
    assert body["nodes"] == ["c", "r1", "r2"]
    assert body["regions"] == [region_to_dict(x) for x in ref]
    assert "z" not in body["regions"][0]["centre"]  # planar team, planar answer
    problem = {
        "nodes": body["nodes"],
        "links": REGIONS_REQUEST["links"],
        "central_node": "c",
        "regions": body["regions"],
        "parameters": {"communication_radius": 3.0},
    }
    decision = post(live_server, "/v1/decisions", {"problem": problem})
    assert decision.status_code == 200, decision.text
    assert decision.json()["status"] == "FEASIBLE"


def test_regions_in_3d_with_per_link_delays_and_shrink(live_server: str) -> None:
    request = copy.deepcopy(REGIONS_REQUEST)
    request["central_position"]["z"] = 1.0
    for report in request["reports"].values():  # a 3-D team gives z on every point
        report["position"]["z"] = 0.0
    request["hop_delay"] = [0.5, 0.25]
    request["shrink"] = True
    r = post(live_server, "/v1/regions", request)
    assert r.status_code == 200, r.text
    table = ReportTable(0)
    table.record(1, [2.0, 0.0, 0.0], 9.5)
    table.record(2, [4.0, 0.0, 0.0], 9.0)
    ref = estimate_regions(
        0,
        [0.0, 0.0, 1.0],
        table,
        [[0, 1], [1, 2]],
        10.0,
        EstimatorParameters(1.0, 0.1, 4.0, 3.0),
        [0.5, 0.25],
        shrink=True,
    )
    assert r.json()["regions"] == [region_to_dict(x) for x in ref]


def test_regions_list_the_nodes_whose_report_contradicts_the_path(live_server: str) -> None:
    assert post(live_server, "/v1/regions", REGIONS_REQUEST).json()["inconsistent"] == []
    request = copy.deepcopy(REGIONS_REQUEST)
    # r2 claims to be 20 away from r1 one hop (R = 3) and 1 s ago: no such position exists
    request["reports"]["r2"]["position"]["x"] = 22.0
    r = post(live_server, "/v1/regions", request)
    assert r.status_code == 200, r.text
    assert r.json()["inconsistent"] == ["r2"]
    assert r.json()["regions"][2]["kind"] == "ball"  # the Theorem 1 ball alone
    r = post(live_server, "/v1/regions", {**request, "on_inconsistent": "raise"})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "reports", "r2"]


def test_regions_name_a_report_from_the_future(live_server: str) -> None:
    request = copy.deepcopy(REGIONS_REQUEST)
    request["reports"]["r2"]["timestamp"] = 11.0
    r = post(live_server, "/v1/regions", request)
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "reports", "r2", "timestamp"]
    request = copy.deepcopy(REGIONS_REQUEST)
    del request["reports"]["r1"]
    r = post(live_server, "/v1/regions", request)
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "reports", "r1"]
    assert "'r1'" in r.json()["detail"][0]["msg"]


def test_a_near_tangent_region_the_service_returns_is_one_it_accepts(live_server: str) -> None:
    # the estimator certified the two balls as meeting to 1e-10, the problem's validation
    # demanded 1e-12: /v1/regions answered a region that /v1/decisions refused with a 422
    eps = float(EstimatorParameters(1.0, 0.3, 1e4, 2.0).eps(0.5))
    request = {
        **REGIONS_REQUEST,
        "now": 0.0,
        "reports": {
            "r1": {"position": {"x": 2.0 + eps + 5e-11 * (3.0 + eps), "y": 0.0}, "timestamp": -0.5},
            "r2": {"position": {"x": 0.0, "y": 1.0}, "timestamp": -0.5},
        },
        "links": [["c", "r1"], ["c", "r2"]],
        "estimator": {
            "gain": 1.0,
            "disturbance_bound": 0.3,
            "signal_speed": 1e4,
            "communication_radius": 2.0,
        },
    }
    r = post(live_server, "/v1/regions", request)
    assert r.status_code == 200, r.text
    assert r.json()["inconsistent"] == [] and len(r.json()["regions"][1]["balls"]) == 2
    problem = {
        "nodes": r.json()["nodes"],
        "links": request["links"],
        "candidate_links": [["r1", "r2"]],
        "central_node": "c",
        "regions": r.json()["regions"],
        "parameters": {"communication_radius": 2.0, "diameter_bound": 3},
    }
    decision = post(live_server, "/v1/decisions", {"problem": problem})
    assert decision.status_code == 200, decision.text


def test_regions_beyond_the_lengths_an_answer_carries_are_a_422(live_server: str) -> None:
    # radii above 1e12 failed the answer's own schema: a 500
    request = copy.deepcopy(REGIONS_REQUEST)
    request["estimator"]["disturbance_bound"] = 1e13
    request["links"] = []  # unreached nodes keep their (huge) Theorem 1 ball
    r = post(live_server, "/v1/regions", request)
    assert r.status_code == 422, r.text
    detail = r.json()["detail"][0]
    assert detail["loc"] == ["body", "reports", "r1"]
    assert "radius" in detail["msg"] and "disturbance_bound" in detail["msg"]


def test_regions_name_an_age_that_overflows_and_a_zero_delay(live_server: str) -> None:
    request = copy.deepcopy(REGIONS_REQUEST)
    request["now"] = 1.7e308
    request["reports"]["r1"]["timestamp"] = -1.7e308
    r = post(live_server, "/v1/regions", request)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["body", "reports", "r1", "timestamp"]
    for delay, loc in ((0.0, ["body", "hop_delay"]), ([0.5, 0.0], ["body", "hop_delay", 1])):
        r = post(live_server, "/v1/regions", {**REGIONS_REQUEST, "hop_delay": delay})
        assert r.status_code == 422, r.text
        assert r.json()["detail"][0]["loc"] == loc
        assert "signal_speed" in r.json()["detail"][0]["msg"]


def test_regions_offer_the_papers_uncapped_hop_ball(live_server: str) -> None:
    request = copy.deepcopy(REGIONS_REQUEST)
    request["estimator"]["signal_speed"] = 10.0  # v dt = 5 > R = 3
    request["reports"]["r1"]["position"]["x"] = 2.98
    capped = post(live_server, "/v1/regions", request).json()["regions"][1]
    paper = post(live_server, "/v1/regions", {**request, "kept_links": False}).json()["regions"][1]
    assert capped["kind"] == "ball_intersection"
    assert sorted(b["radius"] for b in capped["balls"])[1] == 3.0
    assert paper["kind"] == "ball"  # B(c, 5) contains the report's ball


def test_regions_centre_the_theorem_1_ball_on_a_given_prediction(live_server: str) -> None:
    # r2 moved on its planned path since its report; r1 holds (no prediction given)
    request = copy.deepcopy(REGIONS_REQUEST)
    for point in (
        request["central_position"],
        *(r["position"] for r in request["reports"].values()),
    ):
        point["z"] = 0.0  # a 3-D team throughout
    request["reports"]["r2"]["predicted_position"] = {"x": 4.2, "y": 0.1, "z": 0.3}
    r = post(live_server, "/v1/regions", request)
    assert r.status_code == 200, r.text
    table = ReportTable(0)
    table.record(1, [2.0, 0.0, 0.0], 9.5)
    table.record(2, [4.0, 0.0, 0.0], 9.0)
    calls: list[tuple[int, float, float]] = []

    def predict(node: int, position: Any, t_from: float, t_to: float) -> Any:
        calls.append((node, t_from, t_to))
        return [4.2, 0.1, 0.3] if node == 2 else position

    params = EstimatorParameters(1.0, 0.1, 4.0, 3.0)
    ref = estimate_regions(0, [0.0, 0.0, 0.0], table, [[0, 1], [1, 2]], 10.0, params, 0.5, predict)
    assert sorted(calls) == [(1, 9.5, 10.0), (2, 9.0, 10.0)]
    assert r.json()["regions"] == [region_to_dict(x) for x in ref]
    # the prediction moved the answer (3-D, since the prediction has a z), and it still
    # contains the predicted position, where Theorem 1 puts the node's ball
    plain = post(live_server, "/v1/regions", REGIONS_REQUEST).json()["regions"]
    answer = r.json()["regions"]
    assert answer[2] != plain[2] and "z" in answer[0]["centre"]
    assert ref[2].contains([4.2, 0.1, 0.3])
    # a prediction is a point like any other: a bad one is named
    request["reports"]["r2"]["predicted_position"] = {"x": 4.2}
    bad = post(live_server, "/v1/regions", request)
    assert bad.status_code == 422
    assert bad.json()["detail"][0]["loc"] == ["body", "reports", "r2", "predicted_position", "y"]


def test_a_prediction_that_empties_a_region_is_named(live_server: str) -> None:
    # the report is fine; its prediction, 400 away, leaves no point within its path balls
    request = copy.deepcopy(REGIONS_REQUEST)
    request["reports"]["r2"]["predicted_position"] = {"x": 400.0, "y": 0.0}
    kept = post(live_server, "/v1/regions", request)
    assert kept.status_code == 200, kept.text
    assert kept.json()["inconsistent"] == ["r2"]
    request["on_inconsistent"] = "raise"
    refused = post(live_server, "/v1/regions", request)
    assert refused.status_code == 422
    error = refused.json()["detail"][0]
    assert error["loc"] == ["body", "reports", "r2"]
    assert "empty region" in error["msg"] and "predicted_position" in error["msg"]
    # without a prediction the same refusal does not blame one
    del request["reports"]["r2"]["predicted_position"]
    request["reports"]["r2"]["position"] = {"x": 400.0, "y": 0.0}
    plain = post(live_server, "/v1/regions", request).json()["detail"][0]
    assert "empty region" in plain["msg"] and "predicted_position" not in plain["msg"]
