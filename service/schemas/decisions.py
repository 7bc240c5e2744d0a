"""Requests and responses of ``/v1/decisions``, its batch form and ``/v1/decisions/evaluate``.

Examples
--------
>>> from service.schemas.examples import DECISION, DECISION_REQUEST
>>> DecisionRequest.model_validate(DECISION_REQUEST).method
'greedy'
>>> Decision.model_validate(DECISION).status.value
'FEASIBLE'
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    ConfigDict,
    Field,
    GetCoreSchemaHandler,
    GetJsonSchemaHandler,
    ValidationError,
    ValidatorFunctionWrapHandler,
    WrapValidator,
)
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import PydanticCustomError, core_schema

from solvers import METHODS, Limit, Status

from ..json_path import json_path
from ..option_errors import unknown_option_message
from .common import LABEL_INT, LABEL_STR, Link, NodeId, StrictModel
from .examples import (
    BATCH_REQUEST,
    BATCH_RESPONSE,
    DECISION,
    DECISION_REQUEST,
    EVALUATE_REQUEST,
    EVALUATION,
)
from .meta import FieldError, OptionValue, Provenance, ResponseModel
from .options import Options
from .problem import Problem

__all__ = [
    "BatchItemDecision",
    "BatchItemError",
    "BatchItemResult",
    "Decision",
    "DecisionBatchRequest",
    "DecisionBatchResponse",
    "DecisionRequest",
    "EvaluateRequest",
    "Evaluation",
    "InvalidItem",
    "MethodName",
    "Timings",
]


def _known_method(name: str) -> str:
    if name not in METHODS:
        raise PydanticCustomError(
            "unknown_method",
            "unknown method '{method}'; available: {available}",
            {"method": name, "available": ", ".join(METHODS)},
        )
    return name


class _MethodNameSchema:
    """A method name's validation and its one named ``Method`` schema.

    The ``ref`` makes every field that takes a method point at one ``Method`` component, so
    generated clients get one enum class for it instead of one per field.
    """

    @classmethod
    def __get_pydantic_core_schema__(
        cls, source: Any, handler: GetCoreSchemaHandler
    ) -> core_schema.CoreSchema:
        return core_schema.no_info_after_validator_function(
            _known_method, core_schema.str_schema(), ref="Method"
        )

    @classmethod
    def __get_pydantic_json_schema__(
        cls, schema: core_schema.CoreSchema, handler: GetJsonSchemaHandler
    ) -> JsonSchemaValue:
        reference = handler(schema)
        handler.resolve_ref_schema(reference).update(
            enum=list(METHODS), title="Method", description="A registered method."
        )
        return reference


#: A registered method's name (the enum is the registry at start-up).
MethodName = Annotated[str, _MethodNameSchema]


def _count(what: str) -> dict[str, Any]:
    return {"type": "integer", "minimum": 0, "description": what}


def _nullable(kind: str, what: str) -> dict[str, Any]:
    return {"anyOf": [{"type": kind}, {"type": "null"}], "description": what}


#: The keys the built-in methods put in ``details`` (each method's own subset, always the
#: same one on every path), typed for generated clients; a registered method adds its own.
_DETAIL_PROPERTIES: dict[str, Any] = {
    "formulation": {"type": "string", "description": "milp: the formulation that ran."},
    "rounds": _count("milp, relaxation: solver rounds (LP and MIP)."),
    "cuts": _count("milp: rows generated (diameter and directed cuts)."),
    "presolve": {"type": "string", "description": "milp: 'mst' when no model was built."},
    "lp_rounds": _count("milp covering: LP rounds."),
    "mip_rounds": _count("milp covering: MIP rounds."),
    "diameter_cuts": _count("milp covering: diameter (covering) rows."),
    "directed_cuts": _count("milp covering: directed-cut rows."),
    "aggregated": {"type": "boolean", "description": "milp layered: aggregated linking rows."},
    "strict": {"type": "boolean", "description": "milp layered: exact-layer rows."},
    "sources": {
        "type": "array",
        # NodeId's own bounds: a $ref from here would not be resolved by pydantic
        "items": {
            "anyOf": [
                {"type": "integer", "minimum": -LABEL_INT, "maximum": LABEL_INT},
                {"type": "string", "maxLength": LABEL_STR},
            ]
        },
        "description": "milp layered, relaxation: the BFS sources of the model (labels).",
    },
    "variables": _count("milp center: the model's variables."),
    "depth": _count("milp center: the tree's depth from its centre."),
    "centre": {"enum": ["node", "link"], "description": "milp center: a central node or link."},
    "groups": _count("milp center_split: candidate-centre groups (one per node)."),
    "lp_solved": _count("milp center_split: LP bounds computed (groups, then links)."),
    "mip_solved": _count("milp center_split: MIPs solved (groups or links)."),
    "pruned": _count("milp center_split: groups and links closed by their LP bound."),
    "lp_bound": _nullable("number", "relaxation: the LP's (Lagrangian) bound."),
    "mst_bound": _nullable("number", "relaxation: the spanning-tree bound."),
    "source_mode": _nullable("string", "relaxation: 'all' or 'generate'."),
    "rounding_threshold": _nullable(
        "number", "relaxation: the threshold of the rounding that made the answer."
    ),
    "deletion_order": _nullable(
        "string",
        "relaxation: the pruning order of that rounding ('cost', 'lp_weighted_cost',"
        " 'lp_value'); null when the answer came from the spanning tree or the base graph.",
    ),
    "swaps": _count("mst_diameter: swaps made."),
}


class DecisionRequest(StrictModel):
    """A problem, a method and its options."""

    model_config = ConfigDict(json_schema_extra={"examples": [DECISION_REQUEST]})

    problem: Problem = Field(description="The decision period's graph, regions and parameters.")
    method: MethodName = Field(default="greedy", description="The method that decides.")
    options: Options = Field(
        default_factory=Options,
        description="The common options and the method's own (GET /v1/methods lists them);"
        " an option the method does not take is a 422.",
    )


_COST = (
    "Estimated cost of {}: its links' costs summed; null if not finite (a disconnected"
    " graph's cost is infinite) or unknown."
)
_HOPS = "Hop diameter of {}; null for a disconnected graph or when unknown."
_CENTRAL = (
    "Central node of {}: a node of least eccentricity there; on a tie the current central"
    " node if it is one of them, else the first in the order of `problem.nodes`"
    " (with central_node_rule `fixed`: always the current one)."
)
# Algorithm 1 tests the budget on E - E_d: additions may not form, and the bound must hold
# without them; an added link's own estimated cost is in cost_after.
_BUDGET_MET = (
    "cost_after_deletion <= budget - budget_margin [C - delta]: the budget is tested on"
    " E - E_d, as in Algorithm 1; the links added (E_f) are not counted (compare cost_after)."
)


class Timings(ResponseModel):
    """Seconds spent scoring, building, solving and in total (the core's clock), and the
    server's wall clock for the request (queueing and transfer to the worker included)."""

    model_config = ConfigDict(json_schema_extra={"examples": [DECISION["timings"]]})

    scoring: float = Field(description="Scoring every base and candidate link.")
    build: float = Field(
        description="Building the model (CVXPY compile time for milp, relaxation)."
    )
    solve: float = Field(description="The method itself (the solver, for milp and relaxation).")
    total: float = Field(description="The core's decide() call, validation included.")
    wall: float = Field(description="The request on the server: queueing and transfer included.")


class Decision(ResponseModel):
    """What to delete (E_d) and add (E_f), the next central node and the evidence.

    Costs and diameters are null when unknown and diameters are null for a disconnected
    graph. When no solver result comes back the answer is still 200, with nothing deleted
    or added, the central node unchanged and costs, diameters and bounds null: status
    NO_SOLUTION_FOUND with limit TIME when the server's hard deadline passed (the solver
    was stopped; more time may help), and status NUMERICAL_ERROR with limit NONE when the
    solver's worker process died (the solver failed rather than ran out of a limit, which
    is what NUMERICAL_ERROR reports; the worker was replaced). ``message`` says which.
    """

    model_config = ConfigDict(json_schema_extra={"examples": [DECISION]})

    deleted_links: list[Link] = Field(description="E_d, a subset of the base links.")
    added_links: list[Link] = Field(description="E_f, candidate links to add.")
    central_node: NodeId = Field(description=_CENTRAL.format("(E - E_d) + E_f"))
    fallback_central_node: NodeId = Field(
        description=_CENTRAL.format("E - E_d") + " The one to hand over to if no addition forms."
    )
    cost_before: float | None = Field(description=_COST.format("E"))
    cost_after_deletion: float | None = Field(description=_COST.format("E - E_d"))
    cost_after: float | None = Field(description=_COST.format("(E - E_d) + E_f"))
    diameter_before: int | None = Field(description=_HOPS.format("E"))
    diameter_after_deletion: int | None = Field(description=_HOPS.format("E - E_d"))
    diameter_after: int | None = Field(description=_HOPS.format("(E - E_d) + E_f"))
    budget_met: bool | None = Field(description=_BUDGET_MET)
    method: MethodName = Field(
        description="The method that decided (see GET /v1/methods); pass it to"
        " /v1/decisions/evaluate as is."
    )
    status: Status = Field(
        description="How the method ended: OPTIMAL (proven optimal within the method's"
        " mip_rel_gap, default 1e-6; `gap` gives the proven distance), FEASIBLE (meets every"
        " constraint), INFEASIBLE (no decision can meet them), NO_SOLUTION_FOUND (none found:"
        " exact methods delete nothing, heuristics return their best effort; see message),"
        " NUMERICAL_ERROR."
    )
    limit: Limit = Field(
        description="The limit that stopped the method (NONE if none did). OPTIMAL and"
        " INFEASIBLE are proofs: their limit is NONE even when a limit stopped a step on the"
        " way (e.g. an LP round whose bound already proved infeasibility)."
    )
    message: str = Field(description="What happened, in words (empty when nothing to say).")
    objective: float | None = Field(
        description="The method's objective value (the kept graph's cost, or the number of"
        " deletions for milp's keep_most); null when unknown, and for every status but"
        " OPTIMAL and FEASIBLE (no solution, no objective value)."
    )
    bound: float | None = Field(
        description="Best known lower bound of the objective; null when unknown or INFEASIBLE."
    )
    gap: float | None = Field(
        description="Relative gap (objective - bound) / |objective|; null without both."
    )
    timings: Timings = Field(description="Seconds spent, by phase.")
    options: dict[str, OptionValue] = Field(
        description="Every option in effect, defaults filled in (they depend on the method)."
    )
    details: dict[str, Any] = Field(
        json_schema_extra={"properties": _DETAIL_PROPERTIES, "additionalProperties": True},
        description="What the method reports of its own work (nodes as labels): milp its"
        " formulation, rounds and cuts, presolve ('mst' when no model was built), and per"
        " formulation lp_rounds, mip_rounds, diameter_cuts, directed_cuts (covering),"
        " aggregated, strict, sources (layered), variables, depth, centre (center);"
        " relaxation its lp_bound, mst_bound, sources, source_mode, rounds, rounding_threshold"
        " and deletion_order; mst_diameter"
        " its swaps; empty for the others and when no solver result came back.",
    )
    provenance: Provenance = Field(description="What produced this answer, to reproduce it.")


class InvalidItem:
    """A batch item that failed validation, with pydantic's errors (relative to the item)."""

    __slots__ = ("errors",)

    def __init__(self, errors: list[Any]) -> None:
        self.errors = errors


def _keep_errors(value: Any, handler: ValidatorFunctionWrapHandler) -> Any:
    try:
        return handler(value)
    except ValidationError as exc:
        errors = exc.errors(include_url=False)
        for e in errors:  # paths into the item as sent (see service.json_path)
            e["loc"] = tuple(json_path(e["loc"], value, e["type"]))
            if e["type"] == "extra_forbidden" and e["loc"][-2:-1] == ("options",):
                # a misspelled option, said as for a whole request
                e["msg"] = unknown_option_message(str(e["loc"][-1]), value, "/v1/decisions")
                e["type"] = "unknown_option"
                e.pop("ctx", None)
        return InvalidItem(errors)


class DecisionBatchRequest(StrictModel):
    """Many decision requests; each item is validated and answered on its own."""

    model_config = ConfigDict(json_schema_extra={"examples": [BATCH_REQUEST]})

    # A bad item becomes an InvalidItem instead of failing the whole request; the
    # document still shows the plain DecisionRequest schema for the items.
    items: list[Annotated[DecisionRequest, WrapValidator(_keep_errors)]] = Field(
        min_length=1,
        description="At most the server's max_batch items (default 64); more is a 413.",
    )


class BatchItemDecision(ResponseModel):
    """A batch item that was decided (``kind`` "decision"): status code 200 and its decision."""

    model_config = ConfigDict(json_schema_extra={"examples": [BATCH_RESPONSE["items"][0]]})

    kind: Literal["decision"] = Field(description="Tells this result from an error.")
    index: int = Field(description="Position of the item in the request.")
    status_code: Literal[200] = Field(description="Always 200.")
    decision: Decision = Field(description="The item's decision.")
    # kept (always null) so that both kinds carry the same fields
    detail: None = Field(description="Always null for a decided item.")


class BatchItemError(ResponseModel):
    """A batch item that was not decided (``kind`` "error"): its status code and detail."""

    model_config = ConfigDict(json_schema_extra={"examples": [BATCH_RESPONSE["items"][1]]})

    kind: Literal["error"] = Field(description="Tells this result from a decision.")
    index: int = Field(description="Position of the item in the request.")
    # a range, not the four codes: a code added later must not fail the whole batch's answer
    status_code: int = Field(
        ge=400, le=599, description="The status the item would get alone: 413, 422, 503 or 500."
    )
    decision: None = Field(description="Always null for an error.")
    detail: list[FieldError] | str = Field(
        description="Validation errors (422) or an error message (other codes)."
    )


# ``kind`` discriminates, so a typed client gets a non-optional decision (or detail)
BatchItemResult = Annotated[BatchItemDecision | BatchItemError, Field(discriminator="kind")]


class DecisionBatchResponse(ResponseModel):
    """One result per item, in order."""

    model_config = ConfigDict(json_schema_extra={"examples": [BATCH_RESPONSE]})

    items: list[BatchItemResult] = Field(
        description="One result per request item, in the request's order."
    )


class EvaluateRequest(StrictModel):
    """A problem and a proposed decision (E_d, E_f) to score."""

    model_config = ConfigDict(json_schema_extra={"examples": [EVALUATE_REQUEST]})

    problem: Problem = Field(description="The decision period the proposal is for.")
    deleted_links: list[Link] = Field(default_factory=list, description="E_d (base links).")
    added_links: list[Link] = Field(default_factory=list, description="E_f (candidate links).")
    method: MethodName | None = Field(
        default=None,
        description="The method whose options `options` may carry: a decision's `method`, to"
        " score its proposal with the decision's own `options` (checked as for that method)."
        " Without it only the scoring options (reading, score_method, score_samples, seed) and"
        " central_node_rule are accepted.",
    )
    options: Options = Field(
        default_factory=Options,
        description="The scoring options (reading, score_method, score_samples, seed,"
        " central_node_rule) and, with `method`, any other option of that method (not used).",
    )


class Evaluation(ResponseModel):
    """What the proposed decision does: costs, connectivity, diameters, central node."""

    model_config = ConfigDict(json_schema_extra={"examples": [EVALUATION]})

    cost_before: float | None = Field(description=_COST.format("E"))
    cost_after_deletion: float | None = Field(description=_COST.format("E - E_d"))
    cost_after: float | None = Field(description=_COST.format("(E - E_d) + E_f"))
    connected_after_deletion: bool = Field(description="Whether E - E_d is connected.")
    connected_after: bool = Field(description="Whether (E - E_d) + E_f is connected.")
    diameter_before: int | None = Field(description=_HOPS.format("E"))
    diameter_after_deletion: int | None = Field(description=_HOPS.format("E - E_d"))
    diameter_after: int | None = Field(description=_HOPS.format("(E - E_d) + E_f"))
    central_node: NodeId = Field(description=_CENTRAL.format("(E - E_d) + E_f"))
    fallback_central_node: NodeId = Field(
        description=_CENTRAL.format("E - E_d") + " The one to hand over to if no addition forms."
    )
    budget_met: bool = Field(description=_BUDGET_MET + " Never for a disconnected graph.")
    diameter_met: bool = Field(description="diameter_after_deletion <= diameter_bound.")
    feasible: bool = Field(description="Connected, within the bound and the budget.")
    violations: list[str] = Field(description="Why it is not feasible (empty when it is).")
    provenance: Provenance = Field(description="What produced this answer, to reproduce it.")
