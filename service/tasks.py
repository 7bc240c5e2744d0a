"""The functions the solver workers run: plain dicts in, plain dicts out.

Nothing here sees a pydantic object: the server validates a request, turns it into the
core's dict form and sends that across the process boundary; the worker rebuilds the
problem without validating it again. Every function returns ``{"ok": True, "result": ...}``
or, for input the core rejects, ``{"ok": False, "error": {"kind", "field", "message"}}``,
so that no exception has to cross the pipe.

Examples
--------
>>> from service.schemas.examples import PROBLEM
>>> out = solve(PROBLEM, "greedy", {"seed": 0})
>>> out["ok"], out["result"]["status"], out["result"]["deleted_links"]
(True, 'FEASIBLE', [['a', 'c'], ['b', 'd']])
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from solvers import (
    InvalidProblemError,
    Region,
    TopoctlError,
    UnknownMethodError,
    UnknownOptionError,
)
from solvers import decide as _decide
from solvers import evaluate as _evaluate
from solvers.interchange import region_to_dict
from solvers.regions import estimate_regions
from solvers.reports import EstimatorParameters, Report

from .core_io import decision_of, problem_of
from .schemas.common import MAX_LENGTH

__all__ = ["error_of", "evaluate", "regions", "solve"]

_COSTS = ("cost_before", "cost_after_deletion", "cost_after")


def error_of(exc: TopoctlError) -> dict[str, Any]:
    """The JSON-able description of a core error: its kind, the field path, the message."""
    if isinstance(exc, InvalidProblemError):
        return {
            "kind": "invalid_problem",
            "field": exc.field,
            "message": str(exc),
            "reason": exc.message,  # without the core's field, for index-based inputs
        }
    if isinstance(exc, UnknownOptionError):
        # options reach the worker by name already checked: a value, or a combination
        return {"kind": "invalid_option", "field": f"options.{exc.option}", "message": str(exc)}
    if isinstance(exc, UnknownMethodError):
        return {"kind": "unknown_method", "field": "method", "message": str(exc)}
    return {"kind": "invalid_input", "field": "", "message": str(exc)}


def _finite_or_none(value: Any) -> Any:
    return None if isinstance(value, float) and not math.isfinite(value) else value


def solve(
    problem: Mapping[str, Any],
    method: str,
    options: Mapping[str, Any],
    finish_by: float | None = None,
    sent_at: float | None = None,
) -> dict[str, Any]:
    """Decide a problem (already validated by the server) with ``method`` and ``options``.

    ``finish_by`` (a :func:`time.monotonic` instant, the same clock in every process of
    the machine) cuts the method's ``time_limit`` to the time left once the links are
    scored (:func:`solvers.decide`): a request that waited in the line, or whose reading and
    scoring were slow, still answers before its hard deadline. ``sent_at`` is when the
    server handed the call to its pool with no slot free (None when one was): the time
    since is the call's wait for a slot.
    """
    given = options
    waited = 0.0 if sent_at is None else max(time.monotonic() - sent_at, 0.0)
    try:
        decision = _decide(
            problem_of(problem),
            method,
            **options,
            validate=False,
            finish_by=finish_by,
            waited=waited,
        )
    except TopoctlError as exc:
        return {"ok": False, "error": error_of(exc)}
    result = decision_of(decision)
    if "time_limit" in given:  # the answer echoes the limit asked for, not the time left
        result["options"]["time_limit"] = given["time_limit"]
    return {"ok": True, "result": result}


def evaluate(
    problem: Mapping[str, Any],
    deleted_links: Sequence[Sequence[Any]],
    added_links: Sequence[Sequence[Any]],
    options: Mapping[str, Any],
) -> dict[str, Any]:
    """Score the proposed decision (E_d, E_f); proposed links are checked here."""
    try:
        ev = _evaluate(
            problem_of(problem),
            [(e[0], e[1]) for e in deleted_links],
            [(e[0], e[1]) for e in added_links],
            **options,
        )
    except TopoctlError as exc:
        return {"ok": False, "error": error_of(exc)}
    out = dataclasses.asdict(ev)
    out["violations"] = list(ev.violations)
    for key in _COSTS:
        out[key] = _finite_or_none(out[key])
    return {"ok": True, "result": out}


def _within_lengths(found: Sequence[Region]) -> None:
    """Refuse regions whose radii the answer cannot carry (lengths are at most MAX_LENGTH)."""
    for i, region in enumerate(found):
        widest = float(region.radii.max())
        if widest > MAX_LENGTH:
            raise InvalidProblemError(
                f"table[{i}]",  # the node's report: the central node's region is a point
                f"its region has a radius of {widest:.3g}, beyond the {MAX_LENGTH:.0e} a length"
                " may be: the estimator constants (disturbance_bound, a gain near 1/2,"
                " signal_speed, communication_radius) or this report's age are too large",
            )


def regions(payload: Mapping[str, Any]) -> dict[str, Any]:
    """Build every node's region from the central node's report table.

    ``payload`` uses node indices: ``central_node``, ``central_position`` (a coordinate
    list), ``now``, ``reports`` ``{index: [coordinates, timestamp]}``, ``links`` (index
    pairs), ``predicted`` ``{index: coordinates}`` (the nominal predictions given; the others
    hold their reported position), ``hop_delay`` (a number or one per link), ``estimator``
    (the four constants),
    ``kept_links``, ``shrink``, ``shrink_rounds``, ``on_inconsistent`` and ``n_nodes``.
    """
    try:
        table = {int(i): Report(pos, ts) for i, (pos, ts) in payload["reports"].items()}
        inconsistent: list[int] = []
        predicted = {int(i): np.asarray(p, dtype=float) for i, p in payload["predicted"].items()}

        def predict(
            node: int, position: NDArray[np.float64], t_from: float, t_to: float
        ) -> NDArray[np.float64]:
            return predicted.get(node, position)

        found = estimate_regions(
            payload["central_node"],
            payload["central_position"],
            table,
            np.asarray(payload["links"], dtype=np.int64).reshape(-1, 2),
            payload["now"],
            EstimatorParameters(**payload["estimator"]),
            payload["hop_delay"],
            predict if predicted else None,
            shrink=payload["shrink"],
            n_nodes=payload["n_nodes"],
            shrink_rounds=payload["shrink_rounds"],
            on_inconsistent=payload["on_inconsistent"],
            inconsistent=inconsistent,
            kept_links=payload["kept_links"],
        )
        _within_lengths(found)
    except TopoctlError as exc:
        return {"ok": False, "error": error_of(exc)}
    regions = [region_to_dict(r) for r in found]
    return {"ok": True, "result": {"regions": regions, "inconsistent": inconsistent}}
