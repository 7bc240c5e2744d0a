"""Validation at the edge: a parsed request becomes the core's input, or a 413/422 error.

Runs in the server process before anything is queued (pydantic has checked the types):
the node count against ``max_nodes``, the method's options against the registry, the time
limit capped and the hard deadline chosen, then the core's problem built from the dict
form (:func:`service.core_io.problem_of`, which skips the per-point checks pydantic has
done) and validated by the core's ``validate`` once: node and region counts, unknown nodes,
self-loops and duplicate links, non-empty intersections, the central node, connectivity.
The workers rebuild it from the same dict without validating again. When no solver result
comes back the answer is built here (:func:`deadline_decision`, :func:`crashed_decision`).

Examples
--------
>>> from service.config import Settings
>>> from service.schemas import DecisionRequest
>>> from service.schemas.examples import DECISION_REQUEST
>>> p = prepare_decision(DecisionRequest.model_validate(DECISION_REQUEST), Settings())
>>> p.method, p.deadline, len(p.digest)
('greedy', 30.0, 64)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from solvers import COMMON_OPTIONS, InvalidProblemError, method_options
from solvers.decide import resolve_options
from solvers.errors import UnknownOptionError

from .config import Settings
from .core_io import problem_of
from .errors import EdgeError, Loc, field_loc
from .provenance import input_hash, provenance
from .schemas import DecisionRequest, EvaluateRequest, Problem, ScoringOptions, to_core
from .schemas.options import HIDDEN_OPTIONS

__all__ = [
    "PreparedDecision",
    "PreparedEvaluation",
    "check_size",
    "core_problem",
    "crashed_decision",
    "deadline_decision",
    "finish_decision",
    "prepare_decision",
    "prepare_evaluation",
    "unchanged_decision",
]


@dataclass(frozen=True, slots=True)
class PreparedDecision:
    """A decision request ready for a worker."""

    problem: dict[str, Any]
    method: str
    options: dict[str, Any]
    deadline: float
    digest: str
    central_node: Any
    note: str = ""  # what the server changed in the request, said in the answer's message


@dataclass(frozen=True, slots=True)
class PreparedEvaluation:
    """An evaluation request ready for a worker."""

    problem: dict[str, Any]
    deleted_links: list[list[Any]]
    added_links: list[list[Any]]
    options: dict[str, Any]
    digest: str


def check_size(n_nodes: int, settings: Settings) -> None:
    """413 when a problem has more nodes than ``max_nodes``."""
    if n_nodes > settings.max_nodes:
        raise EdgeError(
            413, f"the problem has {n_nodes} nodes; this server takes at most {settings.max_nodes}"
        )


def core_problem(problem: Problem, loc: Loc) -> dict[str, Any]:
    """The core's dict form of ``problem``, validated by the core (errors under ``loc``)."""
    try:
        data = to_core(problem)
        problem_of(data).validate()
    except InvalidProblemError as exc:
        raise EdgeError.invalid(
            [*loc, *field_loc(exc.field)], str(exc), "invalid_problem"
        ) from None
    return data


def _options(method: str, given: dict[str, Any], loc: Loc) -> dict[str, Any]:
    specs = method_options(method)
    for name in given:
        if name not in specs:
            takes = ", ".join(n for n in specs if n not in HIDDEN_OPTIONS)
            raise EdgeError.invalid(
                [*loc, name],
                f"method {method!r} does not take option {name!r}; it takes: {takes}",
                "unknown_option",
            )
    try:
        options = resolve_options(method, given)
    except UnknownOptionError as exc:
        # the names were checked above: what is left is a value, or how values combine
        raise EdgeError.invalid([*loc, exc.option], str(exc), "invalid_option") from None
    for name in HIDDEN_OPTIONS:
        options.pop(name, None)
    return options


def prepare_decision(
    request: DecisionRequest, settings: Settings, loc: Loc = ("body",)
) -> PreparedDecision:
    """Check a decision request and choose its time limit and hard deadline."""
    check_size(len(request.problem.nodes), settings)
    method = request.method
    given = request.options.model_dump(exclude_none=True)
    options = _options(method, given, (*loc, "options"))
    note = ""
    if "time_limit" in options:
        asked = given.get("time_limit", settings.default_time_limit)
        limit = min(asked, settings.max_time_limit)
        if asked > limit:
            note = f"time_limit {asked:.15g} s capped to {limit:.15g} s, this server's largest"
        options["time_limit"] = float(limit)
        deadline = limit + settings.deadline_margin
    else:
        deadline = settings.default_deadline
    problem = core_problem(request.problem, (*loc, "problem"))
    digest = input_hash({"problem": problem, "method": method, "options": options})
    return PreparedDecision(
        problem, method, options, deadline, digest, request.problem.central_node, note
    )


def prepare_evaluation(request: EvaluateRequest, settings: Settings) -> PreparedEvaluation:
    """Check an evaluation request (the proposed links are checked by the worker)."""
    check_size(len(request.problem.nodes), settings)
    given = request.options.model_dump(exclude_none=True)
    loc: Loc = ("body", "options")
    if request.method is not None:  # a decision's own options: checked as for its method
        chosen = _options(request.method, given, loc)
        given = {name: chosen[name] for name in ScoringOptions.model_fields}
    for name in given:
        if name not in ScoringOptions.model_fields:
            raise EdgeError.invalid(
                [*loc, name],
                f"{name!r} is not a scoring option (they are: "
                f"{', '.join(ScoringOptions.model_fields)}); give `method` to pass a"
                " decision's own options",
                "unknown_option",
            )
    options = {
        name: given.get(name, COMMON_OPTIONS[name].default) for name in ScoringOptions.model_fields
    }
    problem = core_problem(request.problem, ("body", "problem"))
    deleted, added = request.deleted_links, request.added_links
    digest = input_hash(
        {"problem": problem, "deleted_links": deleted, "added_links": added, "options": options}
    )
    return PreparedEvaluation(problem, deleted, added, options, digest)


def finish_decision(prepared: PreparedDecision, result: dict[str, Any], wall: float) -> dict:
    """A worker's decision with the server's wall time and the provenance block."""
    result["timings"]["wall"] = wall
    result["message"] = _with_note(result["message"], prepared.note)
    result["provenance"] = provenance(
        prepared.digest, result["options"].get("seed"), result["method"]
    )
    return result


def _with_note(message: str, note: str) -> str:
    if not note:
        return message
    return f"{message}; {note}" if message else note


def unchanged_decision(
    prepared: PreparedDecision, wall: float, status: str, limit: str, message: str
) -> dict[str, Any]:
    """The answer when no solver result came back: nothing deleted or added, the central
    node kept, costs and diameters unknown (null)."""
    central = prepared.central_node
    return {
        "deleted_links": [],
        "added_links": [],
        "central_node": central,
        "fallback_central_node": central,
        "cost_before": None,
        "cost_after_deletion": None,
        "cost_after": None,
        "diameter_before": None,
        "diameter_after_deletion": None,
        "diameter_after": None,
        "budget_met": None,
        "method": prepared.method,
        "status": status,
        "limit": limit,
        "message": _with_note(message, prepared.note),
        "objective": None,
        "bound": None,
        "gap": None,
        "timings": {"scoring": 0.0, "build": 0.0, "solve": 0.0, "total": wall, "wall": wall},
        "options": prepared.options,
        "details": {},
        "provenance": provenance(prepared.digest, prepared.options.get("seed"), prepared.method),
    }


def deadline_decision(
    prepared: PreparedDecision, wall: float, where: str = "running"
) -> dict[str, Any]:
    """The answer when the hard deadline passed: NO_SOLUTION_FOUND with limit TIME.

    ``where`` the time went: "running" (a solver had the call; it was stopped and its
    worker replaced), "waiting" (the call waited in line for a solver slot) or "arriving"
    (reading and checking the request took it all before it could wait for a slot).
    """
    how = {
        "running": "before the solver answered (it was stopped and its worker replaced)",
        "waiting": "while the request waited for a solver slot (nothing was solved)",
        "arriving": "while the request was read and checked, before it reached a solver",
    }[where]
    message = (
        f"the hard deadline of {prepared.deadline:g} s passed {how}; the topology is left unchanged"
    )
    return unchanged_decision(prepared, wall, "NO_SOLUTION_FOUND", "TIME", message)


def crashed_decision(prepared: PreparedDecision, wall: float, why: str) -> dict[str, Any]:
    """The answer when the solver worker died with the call: NUMERICAL_ERROR, limit NONE.

    ``why`` is the pool's account of the crash (the worker's pid and exit code).
    """
    message = (
        f"the solver failed: its worker process died before it answered ({why}) and was "
        "replaced; the topology is left unchanged"
    )
    return unchanged_decision(prepared, wall, "NUMERICAL_ERROR", "NONE", message)
