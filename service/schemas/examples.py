"""Examples shown in the OpenAPI document: a four-robot planar team and what it yields.

The decision, evaluation and link-score examples are real outputs of the core for
:data:`PROBLEM` (timings rounded); the regions example is the estimator's output for
:data:`REGIONS_REQUEST`.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "BATCH_REQUEST",
    "BATCH_RESPONSE",
    "DECISION",
    "DECISION_REQUEST",
    "EVALUATE_REQUEST",
    "EVALUATION",
    "OPTIONS",
    "PARAMETERS",
    "PROBLEM",
    "PROVENANCE",
    "REGIONS_REQUEST",
    "REGIONS_RESPONSE",
    "SCORES_REQUEST",
    "SCORES_RESPONSE",
    "VERSIONS",
]

PARAMETERS: dict[str, Any] = {
    "communication_radius": 1.0,
    "rho_m": 0.6,
    "c_max": 1.0,
    "alpha": 0.8,
    "p": 0.1,
    "diameter_bound": 3,
    "cost_threshold": 0.0,
    "budget_margin": 0.0,
    "budget": 2.0,
}


def _ball(x: float, y: float, radius: float) -> dict[str, Any]:
    return {"kind": "ball", "centre": {"x": x, "y": y}, "radius": radius}


PROBLEM: dict[str, Any] = {
    "nodes": ["a", "b", "c", "d"],
    "links": [["a", "b"], ["b", "c"], ["c", "d"], ["a", "c"], ["b", "d"]],
    "candidate_links": [["a", "d"]],
    "central_node": "b",
    "regions": [
        _ball(0.0, 0.0, 0.05),
        _ball(0.5, 0.0, 0.05),
        _ball(0.9, 0.3, 0.05),
        _ball(0.5, 0.6, 0.05),
    ],
    "parameters": PARAMETERS,
}

OPTIONS: dict[str, Any] = {"seed": 0, "candidate_order": "cost"}

DECISION_REQUEST: dict[str, Any] = {"problem": PROBLEM, "method": "greedy", "options": OPTIONS}

VERSIONS: dict[str, Any] = {
    "topoctl": "0.1.0",
    "python": "3.11.7",
    "numpy": "2.4.6",
    "scipy": "1.17.1",
    "networkx": "3.6.1",
    "cvxpy": "1.9.3",
    "highspy": "1.16.0",
    "clarabel": "0.11.1",
    "fastapi": "0.168.0",
    "pydantic": "2.13.4",
}

PROVENANCE: dict[str, Any] = {
    "input_hash": "5d0f0c9e4b6a8f1d2c3b4a5e6f708192a3b4c5d6e7f8091a2b3c4d5e6f708192",
    "seed": 0,
    "method": "greedy",
    "versions": VERSIONS,
}

DECISION: dict[str, Any] = {
    "deleted_links": [["a", "c"], ["b", "d"]],
    "added_links": [],
    "central_node": "b",
    "fallback_central_node": "b",
    "cost_before": 0.6048052835760895,
    "cost_after_deletion": 0.0,
    "cost_after": 0.0,
    "diameter_before": 2,
    "diameter_after_deletion": 3,
    "diameter_after": 3,
    "budget_met": True,
    "method": "greedy",
    "status": "FEASIBLE",
    "limit": "NONE",
    "message": "",
    "objective": 0.0,
    "bound": None,
    "gap": None,
    "timings": {"scoring": 0.0004, "build": 0.0, "solve": 0.0002, "total": 0.0007, "wall": 0.0011},
    "options": {
        "reading": "uniform",
        "score_method": "exact",
        "score_samples": 512,
        "seed": 0,
        "central_node_rule": "reelect",
        "candidate_order": "cost",
        "budget_rule": "final",
    },
    "details": {},
    "provenance": PROVENANCE,
}

# The second item names a node the problem does not have: the batch answers it alone with
# a 422 (BATCH_RESPONSE) and still decides the first.
BATCH_REQUEST: dict[str, Any] = {
    "items": [
        DECISION_REQUEST,
        {
            **DECISION_REQUEST,
            "problem": {
                **PROBLEM,
                "links": [["a", "b"], ["b", "c"], ["a", "e"], ["a", "c"], ["b", "d"]],
            },
            "method": "mst_diameter",
            "options": {},
        },
    ]
}

BATCH_RESPONSE: dict[str, Any] = {
    "items": [
        {"kind": "decision", "index": 0, "status_code": 200, "decision": DECISION, "detail": None},
        {
            "kind": "error",
            "index": 1,
            "status_code": 422,
            "decision": None,
            "detail": [
                {
                    "loc": ["body", "items", 1, "problem", "links", 2],
                    "msg": "links[2]: unknown node 'e'",
                    "type": "invalid_problem",
                }
            ],
        },
    ]
}

EVALUATE_REQUEST: dict[str, Any] = {
    "problem": PROBLEM,
    "deleted_links": [["a", "c"]],
    "added_links": [],
    "options": {"seed": 0},
}

EVALUATION: dict[str, Any] = {
    "cost_before": 0.6048052835760895,
    "cost_after_deletion": 0.20480528357608946,
    "cost_after": 0.20480528357608946,
    "connected_after_deletion": True,
    "connected_after": True,
    "diameter_before": 2,
    "diameter_after_deletion": 2,
    "diameter_after": 2,
    "central_node": "b",
    "fallback_central_node": "b",
    "budget_met": True,
    "diameter_met": True,
    "feasible": True,
    "violations": [],
    "provenance": {**PROVENANCE, "method": "evaluate"},
}

SCORES_REQUEST: dict[str, Any] = {"problem": PROBLEM, "options": {"seed": 0}}


def _link_score(
    link: list[str], risk: float, stretch: float, confidence: float, cost: float
) -> dict[str, Any]:
    return {
        "link": link,
        "risk_score": risk,
        "stretch_probability": stretch,
        "confidence_score": confidence,
        "estimated_cost": cost,
    }


# a-c spans 0.85 to 1.05: every distance within R lies beyond alpha R and rho_m R; b-d
# straddles rho_m R = 0.6, so its stretch probability, not its risk score, is fractional.
SCORES_RESPONSE: dict[str, Any] = {
    "links": [
        _link_score(["a", "b"], 0.0, 0.0, 1.0, 0.0),
        _link_score(["b", "c"], 0.0, 0.0, 1.0, 0.0),
        _link_score(["c", "d"], 0.0, 0.0, 1.0, 0.0),
        _link_score(["a", "c"], 1.0, 1.0, 0.0, 0.4),
        _link_score(["b", "d"], 0.0, 0.5120132089402236, 0.4879867910597764, 0.20480528357608946),
    ],
    "candidate_links": [
        {
            "link": ["a", "d"],
            "stretch_probability": 1.0,
            "confidence_score": 0.0,
            "estimated_cost": 0.4,
        }
    ],
    "alpha": 0.8,
    "rho_m": 0.6,
    "options": {"reading": "uniform", "score_method": "exact", "score_samples": 512, "seed": 0},
    "provenance": {**PROVENANCE, "method": "scores"},
}

REGIONS_REQUEST: dict[str, Any] = {
    "nodes": ["c", "r1", "r2"],
    "central_node": "c",
    "central_position": {"x": 0.0, "y": 0.0},
    "now": 10.0,
    "reports": {
        "r1": {"position": {"x": 2.0, "y": 0.0}, "timestamp": 9.5},
        "r2": {"position": {"x": 4.0, "y": 0.0}, "timestamp": 9.0},
    },
    "links": [["c", "r1"], ["r1", "r2"]],
    "hop_delay": 0.5,
    "estimator": {
        "gain": 1.0,
        "disturbance_bound": 0.1,
        "signal_speed": 4.0,
        "communication_radius": 3.0,
    },
    "shrink": False,
}

REGIONS_RESPONSE: dict[str, Any] = {
    "nodes": ["c", "r1", "r2"],
    "regions": [
        {"kind": "ball", "centre": {"x": 0.0, "y": 0.0}, "radius": 0.0},
        {
            "kind": "ball_intersection",
            "balls": [
                {"centre": {"x": 0.0, "y": 0.0}, "radius": 2.0},
                {"centre": {"x": 2.0, "y": 0.0}, "radius": 0.06651303886135336},
            ],
        },
        {
            "kind": "ball_intersection",
            "balls": [
                {"centre": {"x": 0.0, "y": 0.0}, "radius": 4.0},
                {"centre": {"x": 4.0, "y": 0.0}, "radius": 0.0887095643419994},
            ],
        },
    ],
    "inconsistent": [],
    "provenance": {**PROVENANCE, "seed": None, "method": "regions"},
}
