"""Response models that are not decisions: provenance, errors, methods, health, version.

Examples
--------
>>> from service.schemas.examples import VERSIONS
>>> Versions.model_validate(VERSIONS).topoctl
'0.1.0'
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from .examples import PROVENANCE, VERSIONS

__all__ = [
    "ErrorMessage",
    "FieldError",
    "Liveness",
    "MethodInfo",
    "MethodsResponse",
    "OptionInfo",
    "OptionValue",
    "Provenance",
    "Readiness",
    "ResponseModel",
    "VersionInfo",
    "Versions",
]

#: A JSON scalar an option can take.
OptionValue = str | bool | int | float | None


class ResponseModel(BaseModel):
    """Base of the response models: no unknown fields, lax types (they come from the core)."""

    model_config = ConfigDict(extra="forbid")


class Versions(ResponseModel):
    """Versions of topoctl, Python and the libraries an answer depends on."""

    model_config = ConfigDict(json_schema_extra={"examples": [VERSIONS]})

    topoctl: str = Field(description="Version of topoctl.")
    python: str = Field(description="Version of Python.")
    numpy: str = Field(description="Version of numpy.")
    scipy: str = Field(description="Version of scipy.")
    networkx: str = Field(description="Version of networkx.")
    cvxpy: str = Field(description="Version of CVXPY.")
    highspy: str = Field(description="Version of highspy (HiGHS).")
    clarabel: str = Field(description="Version of Clarabel.")
    fastapi: str = Field(description="Version of FastAPI.")
    pydantic: str = Field(description="Version of pydantic.")


class Provenance(ResponseModel):
    """What produced an answer, so that it can be reproduced."""

    model_config = ConfigDict(json_schema_extra={"examples": [PROVENANCE]})

    input_hash: str = Field(
        description="sha256 of the canonical JSON of the input (problem, method, every "
        "option with defaults filled in)."
    )
    seed: int | None = Field(description="Seed of the random choices (null when none).")
    method: str = Field(description="The method, or 'evaluate' / 'regions' / 'scores'.")
    versions: Versions = Field(description="What the answer was computed with.")


class ErrorMessage(ResponseModel):
    """A plain error: body too large, too many nodes, solver pool busy, internal error."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"detail": "all solver slots are busy; retry later"}]}
    )

    detail: str = Field(description="What went wrong, in one sentence.")


class FieldError(ResponseModel):
    """One validation error, in the shape of FastAPI's 422 answers."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"loc": ["body", "problem", "links", 3], "msg": "self-loop at node 'a'",
                 "type": "invalid_problem"}
            ]
        }
    )  # fmt: skip

    loc: list[str | int] = Field(description="Path of the offending field.")
    msg: str = Field(description="What is wrong with the field.")
    type: str = Field(
        description="A machine-readable error kind: pydantic's (e.g. 'missing') or this "
        "service's: 'invalid_problem', 'unknown_method', 'unknown_option' (a name the "
        "method does not take), 'invalid_option' (a value it does not take, or values "
        "that do not go together)."
    )
    ctx: dict[str, Any] | None = Field(
        default=None,
        exclude_if=lambda value: value is None,  # absent, as in the answers' 422s
        description="The values the check compared with (e.g. {'gt': 0}), when it has any.",
    )


class ValidationErrors(ResponseModel):
    """A 422 answer: every error names the offending field in ``loc``."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"detail": [{"loc": ["body", "problem", "links", 3],
                             "msg": "self-loop at node 'a'", "type": "invalid_problem"}]}
            ]
        }
    )  # fmt: skip

    detail: list[FieldError] = Field(
        min_length=1,
        description=(
            "Every schema error found, one per field; a request that meets the schema gets"
            " the first error of its options, else of the problem's consistency checks."
        ),
    )


_OPTION: dict[str, Any] = {
    "name": "seed",
    "type": "integer",
    "nullable": False,
    "default": 0,
    "choices": None,
    "minimum": 0,
    "maximum": 2**53 - 1,
    "description": "Seed of every random choice; same input and seed, same answer.",
}

_METHOD: dict[str, Any] = {
    "name": "mst",
    "summary": "Method B: minimum spanning tree of the estimated costs.",
    "time_limit": False,
    "options": [_OPTION],
}


class OptionInfo(ResponseModel):
    """One option of a method, from the registry."""

    model_config = ConfigDict(json_schema_extra={"examples": [_OPTION]})

    name: str = Field(description="The option's name, as a key of the request's options.")
    type: Literal["string", "integer", "number", "boolean"] = Field(
        description="The JSON type of its value."
    )
    nullable: bool = Field(description="Whether null is a meaningful value.")
    default: OptionValue = Field(description="The value taken when the option is not given.")
    choices: list[OptionValue] | None = Field(
        default=None, description="The values allowed, when only some are (null: any of its type)."
    )
    minimum: float | None = Field(default=None, description="The least value, when it has one.")
    maximum: float | None = Field(default=None, description="The service's cap, when it has one.")
    description: str = Field(description="What the option does.")


class MethodInfo(ResponseModel):
    """A registered method and its options (common ones first)."""

    model_config = ConfigDict(json_schema_extra={"examples": [_METHOD]})

    name: str = Field(description="The method's name, as the request's method.")
    summary: str = Field(description="What the method is, in one line.")
    time_limit: bool = Field(description="Whether the method takes a time limit.")
    options: list[OptionInfo] = Field(description="Every option it takes.")


class MethodsResponse(ResponseModel):
    """Every registered method."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"methods": [_METHOD]}]})

    methods: list[MethodInfo] = Field(description="The methods, in registration order.")


class Liveness(ResponseModel):
    """The process answers."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"status": "alive"}]})

    status: Literal["alive"] = Field(description="Always 'alive' when the process answers.")


class Readiness(ResponseModel):
    """Whether the solver pool is warm, and how loaded it is."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"status": "ready", "pool_size": 2, "busy": 0, "waiting": 0, "replacing": 0}
            ]
        }
    )

    status: Literal["ready", "starting", "replacing"] = Field(
        description="'ready': a slot can take a call (some may be being replaced, see"
        " replacing); 'starting': the pool is not up yet; 'replacing': every worker is being"
        " replaced after a death or an overrun deadline, or a replacement keeps failing."
    )
    pool_size: int = Field(description="Solver slots (worker processes).")
    busy: int = Field(description="Slots running a call now.")
    waiting: int = Field(description="Calls waiting for a free slot.")
    replacing: int = Field(description="Slots whose worker is being replaced.")


class VersionInfo(ResponseModel):
    """The API version and the versions of everything the service runs on."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"api": "v1", "versions": VERSIONS}]})

    api: Literal["v1"] = Field(description="The API version, the paths' prefix.")
    versions: Versions = Field(description="What the service runs on.")
