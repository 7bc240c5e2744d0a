"""Request and response of ``/v1/regions``: position regions from timestamped reports.

The central node knows its own position exactly and holds, for every other node, the
latest report ``(position, timestamp)`` of its table. From the report ages, the hop delays
along the base links and the estimator constants, the core builds one region per node
(:func:`solvers.regions.estimate_regions`). The answer lists the regions in the order of
``nodes`` and in the shape ``problem.regions`` takes, so it can be sent on unchanged.

Examples
--------
>>> from service.schemas.examples import REGIONS_REQUEST
>>> RegionsRequest.model_validate(REGIONS_REQUEST).estimator.gain
1.0
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field

from .common import Link, NodeId, Point, Region, StrictModel
from .examples import REGIONS_REQUEST, REGIONS_RESPONSE
from .meta import Provenance, ResponseModel

__all__ = ["EstimatorConstants", "RegionsRequest", "RegionsResponse", "Report"]

_Delay = Annotated[float, Field(ge=0.0)]


class Report(StrictModel):
    """Where a node was (``position``) at ``timestamp``, as the central node's table holds it."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"position": {"x": 2.0, "y": 0.0}, "timestamp": 9.5}]}
    )

    position: Point = Field(description="Where the node was at ``timestamp``.")
    timestamp: float = Field(
        description="Time of the report; not after ``now``. Its age ``now - timestamp`` also"
        " bounds how far the report travelled: a neighbour of the central node is taken to be"
        " within ``signal_speed * age`` (at most ``communication_radius``) of it, so a"
        " neighbour's report must be at least ``distance / signal_speed`` old (a report"
        " stamped ``now`` by a synchronous simulator puts its node in ``inconsistent``)."
    )
    predicted_position: Point | None = Field(
        default=None,
        description="Where the node's nominal trajectory puts it now, propagated from this"
        " report (phat of Theorem 1, e.g. its reference path from the mission plan); its"
        " Theorem 1 ball is centred here. Omitted: the reported position (the node holds it).",
    )


class EstimatorConstants(StrictModel):
    """Constants of the estimator (Assumption 1, the medium and the radius)."""

    model_config = ConfigDict(json_schema_extra={"examples": [REGIONS_REQUEST["estimator"]]})

    gain: float = Field(gt=0.5, description="Feedback gain lambda of Assumption 1, > 1/2.")
    disturbance_bound: float = Field(ge=0.0, description="Disturbance bound d_M, >= 0.")
    signal_speed: float = Field(gt=0.0, description="Speed v of the communication medium, > 0.")
    communication_radius: float = Field(gt=0.0, description="Communication radius R, > 0.")


class RegionsRequest(StrictModel):
    """The central node's view: its position, the report table, the base links, the delays."""

    model_config = ConfigDict(json_schema_extra={"examples": [REGIONS_REQUEST]})

    nodes: list[NodeId] = Field(min_length=1, description="Node labels, each once.")
    central_node: NodeId = Field(description="The central node, which estimates the regions.")
    central_position: Point = Field(description="Exact position of the central node now.")
    now: float = Field(description="Current time, in the clock of the timestamps.")
    reports: dict[str, Report] = Field(
        description="Latest report of every node but the central node (a report of the "
        "central node is a 422: its position is central_position), keyed by the node label as "
        "a string (JSON object keys are strings)."
    )
    links: list[Link] = Field(description="Base links (the paths the reports travel).")
    hop_delay: _Delay | list[_Delay] = Field(
        description="One-hop delay (s) of every link, or one per link in the order of ``links``;"
        " > 0 on every link of the reports' paths that does not end at the central node (a"
        " message crossing a link of length d takes at least d / signal_speed). The links"
        " into the central node are not read: that hop uses the report's age instead."
    )
    estimator: EstimatorConstants = Field(description="The estimator's constants.")
    kept_links: bool = Field(
        default=True,
        description="Cap every hop's travel radius at the communication radius R (the ends of"
        " a kept base link are within R): min(v dt, R). false: the paper's literal v dt.",
    )
    shrink: bool = Field(default=False, description="Shrink regions using the kept links' radius.")
    shrink_rounds: int = Field(default=1, ge=1, le=16, description="Rounds of shrinking.")
    on_inconsistent: Literal["fallback", "raise"] = Field(
        default="fallback",
        description="When reports contradict the premises (an empty region): keep the "
        "Theorem 1 ball ('fallback') or reject the request ('raise').",
    )


class RegionsResponse(ResponseModel):
    """One region per node, in the order of ``nodes``."""

    model_config = ConfigDict(json_schema_extra={"examples": [REGIONS_RESPONSE]})

    nodes: list[NodeId] = Field(description="The request's nodes, in its order.")
    regions: list[Region] = Field(description="One region per node, in the order of ``nodes``.")
    inconsistent: list[NodeId] = Field(
        description="Nodes whose report contradicts the path constraints (an empty region),"
        " in the order of ``nodes``; with on_inconsistent 'fallback' their region is the"
        " Theorem 1 ball alone. A sign of a faulty report, clock or estimator constant (or"
        " of reports younger than their travel time, see ``Report.timestamp``)."
    )
    provenance: Provenance = Field(description="What produced this answer, to reproduce it.")
