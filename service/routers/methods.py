"""``GET /v1/methods``: the registered methods and their options."""

from __future__ import annotations

from typing import Any

import annotated_types
from fastapi import APIRouter, Request

from solvers import METHODS, method_options
from solvers.methods.base import OptionSpec

from ..config import Settings
from ..schemas import MethodsResponse
from ..schemas.options import HIDDEN_OPTIONS, HTTP_TIME_LIMIT_NOTE, Options
from .common import INTERNAL_ERROR

__all__ = ["methods_listing", "router"]

router = APIRouter(tags=["methods"])

_JSON_TYPES = {str: "string", int: "integer", float: "number", bool: "boolean"}


def _edge_bounds(name: str) -> tuple[float | None, float | None]:
    """The request schema's own bounds on option ``name`` (what a request is checked against)."""
    field = Options.model_fields.get(name)
    low = high = None
    for rule in field.metadata if field is not None else ():
        if isinstance(rule, annotated_types.Ge):
            low = float(rule.ge)  # type: ignore[arg-type]
        elif isinstance(rule, annotated_types.Le):
            high = float(rule.le)  # type: ignore[arg-type]
    return low, high


def _tightest(core: float | None, edge: float | None, pick: Any) -> float | None:
    known = [b for b in (core, edge) if b is not None]
    return pick(known) if known else None


def _option(name: str, spec: OptionSpec, settings: Settings) -> dict[str, Any]:
    kinds = spec.kind if isinstance(spec.kind, tuple) else (spec.kind,)
    concrete = [k for k in kinds if k is not type(None)]
    default = spec.default
    # A request is refused beyond either the core's bounds or the schema's (the service's
    # caps, and 2**53 - 1 for integers): list the tighter, so the listing never promises more.
    edge_low, edge_high = _edge_bounds(name)
    minimum = _tightest(spec.minimum, edge_low, max)
    maximum = _tightest(spec.maximum, edge_high, min)
    description = spec.doc
    if name == "time_limit":
        # a server whose largest limit is below its default uses the largest: list that
        maximum = settings.max_time_limit
        default = min(settings.default_time_limit, maximum)
        description = f"{description} {HTTP_TIME_LIMIT_NOTE}"
    return {
        "name": name,
        "type": _JSON_TYPES[concrete[0]],
        "nullable": len(concrete) < len(kinds),
        "default": default,
        "choices": None if spec.choices is None else list(spec.choices),
        "minimum": minimum,
        "maximum": maximum,
        "description": description,
    }


def methods_listing(settings: Settings) -> dict[str, Any]:
    """The body of ``GET /v1/methods`` for these settings (built once per app).

    Examples
    --------
    >>> listing = methods_listing(Settings())
    >>> [m["name"] for m in listing["methods"]][:2]
    ['greedy', 'mst']
    """
    methods = []
    for name, spec in METHODS.items():
        options = method_options(name)
        methods.append(
            {
                "name": name,
                "summary": spec.summary,
                "time_limit": "time_limit" in options,
                "options": [
                    _option(opt, s, settings)
                    for opt, s in options.items()
                    if opt not in HIDDEN_OPTIONS
                ],
            }
        )
    return {"methods": methods}


@router.get(
    "/methods",
    response_model=MethodsResponse,
    response_description="Every method with its options.",
    responses={500: INTERNAL_ERROR},
    summary="List the available methods",
)
async def list_methods(request: Request) -> Any:
    """Every registered method with its options: type, default, choices, bounds, meaning."""
    return request.app.state.methods
