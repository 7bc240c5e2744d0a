"""``POST /v1/regions``: position regions from the central node's timestamped reports.

The request speaks in node labels; the estimator (:func:`solvers.regions.estimate_regions`)
in indices ``0..n-1`` in the order of ``nodes``. Everything that can be checked from the
request alone is checked here, before queueing, with the field named.
"""

from __future__ import annotations

import asyncio
from typing import Any

from fastapi import APIRouter, Request

from .. import tasks
from ..config import Settings
from ..deps import PoolDep, SettingsDep
from ..errors import EdgeError, Loc, field_loc
from ..prepare import check_size
from ..provenance import input_hash, provenance
from ..schemas import ErrorMessage, Point, RegionsRequest, RegionsResponse
from .common import WORKER_ERRORS, run_or_504

__all__ = ["regions_payload", "router"]

router = APIRouter(tags=["regions"])

# Estimator fields (the core's names) and where they live in the request.
_CONSTANTS = frozenset({"gain", "disturbance_bound", "signal_speed", "communication_radius"})


def _coords(point: Point, dim: int) -> list[float]:
    coords = [point.x, point.y]
    if dim == 3:
        coords.append(0.0 if point.z is None else point.z)
    return coords


def regions_payload(body: RegionsRequest, settings: Settings) -> dict[str, Any]:
    """The index-based payload of :func:`service.tasks.regions`, or a 413/422 error.

    Examples
    --------
    >>> from service.schemas.examples import REGIONS_REQUEST
    >>> p = regions_payload(RegionsRequest.model_validate(REGIONS_REQUEST), Settings())
    >>> p["central_node"], p["reports"][2], p["links"]
    (0, ([4.0, 0.0], 9.0), [[0, 1], [1, 2]])
    """
    nodes = body.nodes
    check_size(len(nodes), settings)
    index: dict[Any, int] = {}
    keys: dict[str, int] = {}
    for k, v in enumerate(nodes):
        if v in index or str(v) in keys:
            raise EdgeError.invalid(
                ["body", "nodes", k], f"node {v!r} repeats (or shares its key)", "invalid_input"
            )
        index[v], keys[str(v)] = k, k
    central = index.get(body.central_node)
    if central is None:
        raise EdgeError.invalid(
            ["body", "central_node"], f"unknown node {body.central_node!r}", "invalid_input"
        )
    points: list[tuple[Loc, Point]] = [(("body", "central_position"), body.central_position)]
    for key, r in body.reports.items():
        points.append((("body", "reports", key, "position"), r.position))
        if r.predicted_position is not None:
            points.append((("body", "reports", key, "predicted_position"), r.predicted_position))
    dim = 3 if any(p.z is not None for _, p in points) else 2
    for where, p in points:
        if dim == 3 and p.z is None:  # a forgotten z is not a robot at z = 0
            raise EdgeError.invalid(
                [*where, "z"],
                "missing coordinate: other points of this request have z (a team is planar"
                " or 3-D throughout; write z = 0 where it is 0)",
                "invalid_input",
            )
    reports: dict[int, tuple[list[float], float]] = {}
    predicted: dict[int, list[float]] = {}
    for key, report in body.reports.items():
        i = keys.get(key)
        if i is None:
            raise EdgeError.invalid(
                ["body", "reports", key], f"unknown node {key!r} (not in nodes)", "invalid_input"
            )
        if report.timestamp > body.now:
            raise EdgeError.invalid(
                ["body", "reports", key, "timestamp"], "lies after now", "invalid_input"
            )
        if i == central:  # it would be ignored: the central node knows where it is
            raise EdgeError.invalid(
                ["body", "reports", key],
                "the central node does not report: its position is central_position",
                "invalid_input",
            )
        reports[i] = (_coords(report.position, dim), report.timestamp)
        if report.predicted_position is not None:
            predicted[i] = _coords(report.predicted_position, dim)
    missing = [nodes[i] for i in range(len(nodes)) if i != central and i not in reports]
    if missing:
        raise EdgeError.invalid(
            ["body", "reports", str(missing[0])],
            f"no report for node {missing[0]!r}",
            "invalid_input",
        )
    links: list[list[int]] = []
    for k, link in enumerate(body.links):
        ends = [index.get(end) for end in link]
        if ends[0] is None or ends[1] is None:
            bad = link[0] if ends[0] is None else link[1]
            raise EdgeError.invalid(["body", "links", k], f"unknown node {bad!r}", "invalid_input")
        if ends[0] == ends[1]:
            raise EdgeError.invalid(["body", "links", k], "self-loop", "invalid_input")
        links.append([ends[0], ends[1]])
    if isinstance(body.hop_delay, list) and len(body.hop_delay) != len(links):
        raise EdgeError.invalid(
            ["body", "hop_delay"],
            f"gives {len(body.hop_delay)} delays for {len(links)} links",
            "invalid_input",
        )
    return {
        "central_node": central,
        "central_position": _coords(body.central_position, dim),
        "now": body.now,
        "reports": reports,
        "predicted": predicted,
        "links": links,
        "hop_delay": body.hop_delay,
        "estimator": body.estimator.model_dump(),
        "kept_links": body.kept_links,
        "shrink": body.shrink,
        "shrink_rounds": body.shrink_rounds,
        "on_inconsistent": body.on_inconsistent,
        "n_nodes": len(nodes),
    }


def _error_loc(field: str, nodes: list[Any]) -> list[str | int]:
    """Where a core estimator error points in the request (its fields are index-based)."""
    parts = field_loc(field)
    head = parts[0] if parts else ""
    if head == "table" and len(parts) > 1 and str(parts[1]).isdigit():
        return ["body", "reports", str(nodes[int(parts[1])]), *parts[2:]]
    if head in _CONSTANTS:
        return ["body", "estimator", *parts]
    if head in RegionsRequest.model_fields:
        return ["body", *parts]
    return ["body"]  # a derived quantity of the estimator (the message names it)


@router.post(
    "/regions",
    response_model=RegionsResponse,
    response_description="The estimated region of every robot.",
    responses={
        **WORKER_ERRORS,
        504: {"model": ErrorMessage, "description": "The estimator overran the hard deadline."},
    },
    summary="Build the position regions from the central node's reports",
)
async def build_regions(
    body: RegionsRequest, request: Request, settings: SettingsDep, pool: PoolDep
) -> Any:
    """One region per node (in the order of ``nodes``), in the shape ``problem.regions`` takes.

    Each report's age, the hop delays along the shortest path from the central node and the
    error bound of the estimator give an intersection of balls that contains the node's
    position now, under the estimator's premises (see the module `solvers.regions`).
    """
    payload = await asyncio.to_thread(regions_payload, body, settings)
    out = await run_or_504(
        request, pool, "estimator", settings.default_deadline, tasks.regions, payload
    )
    if not out["ok"]:
        error = out["error"]
        loc = _error_loc(error["field"], body.nodes)
        message = error.get("reason", error["message"])
        if loc[:2] == ["body", "reports"] and len(loc) == 3:
            report = body.reports.get(str(loc[2]))
            if report is not None and report.predicted_position is not None:
                message += " (its Theorem 1 ball is centred on its predicted_position)"
        # the core's fields are indices (table[1]): the loc says where, in labels
        raise EdgeError.invalid(loc, message, error["kind"])
    digest = input_hash(body.model_dump(mode="json"))
    return {
        "nodes": body.nodes,
        "regions": out["result"]["regions"],
        "inconsistent": [body.nodes[i] for i in out["result"]["inconsistent"]],
        "provenance": provenance(digest, None, "regions"),
    }
