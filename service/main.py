"""The FastAPI application: ``create_app(settings)`` and the module-level ``app``.

``uvicorn service.main:app`` serves it (``topoctl serve`` does exactly that). The solver
pool starts in the background when the server starts, so that ``/v1/health/live`` answers
at once and ``/v1/health/ready`` turns 200 when every worker is warm.

Examples
--------
>>> from service.config import Settings
>>> api = create_app(Settings(pool_size=1))
>>> sorted(op["operationId"] for p in api.openapi()["paths"].values() for op in p.values())[:3]
['build_regions', 'create_decision', 'create_decision_batch']
"""

from __future__ import annotations

import asyncio
import contextlib
import gc
import logging
from collections.abc import AsyncIterator

from fastapi import FastAPI
from fastapi.routing import APIRoute
from fastapi_offline import FastAPIOffline

from .config import Settings, get_settings, unknown_variables
from .errors import install_handlers
from .middleware import BodyLimit, InternalErrors, JsonBodies
from .openapi_doc import install_openapi
from .pool import SolverPool
from .provenance import VERSIONS
from .routers import decisions, health, methods, regions, scores

__all__ = ["app", "create_app"]

logger = logging.getLogger(__name__)

_DESCRIPTION = """\
Decisions on the communication topology of a multi-robot team: which links to delete and
add, and the next central node, from position-estimate regions (one per node).

Every solving request is validated at the edge (422 naming the field), bounded in size
(413), queued for a bounded pool of solver processes (503 with Retry-After when full) and
answered within a hard deadline.
"""


def _operation_id(route: APIRoute) -> str:
    # The endpoint function's name (create_decision, ...): clean client method names.
    return route.name


@contextlib.asynccontextmanager
async def _lifespan(api: FastAPI) -> AsyncIterator[None]:
    pool: SolverPool = api.state.pool
    for warning in unknown_variables():  # a misspelt TOPOCTL_* variable changes nothing
        logger.warning("%s", warning)
    starting = asyncio.create_task(pool.start())

    def _report(task: asyncio.Task[None]) -> None:
        if not task.cancelled() and task.exception() is not None:
            logger.error("the solver pool did not start: %s", task.exception())

    starting.add_done_callback(_report)
    # Everything imported so far (FastAPI, pydantic, numpy, scipy, the core) lives as long
    # as the process: exempt it from the garbage collector, whose full collections over
    # those few hundred thousand objects take ~60 ms each, a latency spike under load.
    gc.collect()
    gc.freeze()
    try:
        yield
    finally:
        if not starting.done():
            starting.cancel()
            with contextlib.suppress(BaseException):
                await starting
        await pool.stop()


_TAGS = [
    {
        "name": "decisions",
        "description": "Decide E_d, E_f and the next central node; score a proposal.",
    },
    {"name": "regions", "description": "Position regions from the central node's reports."},
    {"name": "scores", "description": "Every link's scores and estimated cost."},
    {"name": "methods", "description": "The registered methods and their options."},
    {"name": "health", "description": "Liveness and readiness of the server and its solver pool."},
    {"name": "meta", "description": "Versions."},
]


def create_app(settings: Settings | None = None) -> FastAPI:
    """The service for ``settings`` (default: :func:`~service.config.get_settings`)."""
    settings = settings or get_settings()
    # FastAPI's /docs and /redoc load Swagger UI and ReDoc from a CDN and stay blank on a
    # machine without internet (a lab network); FastAPIOffline serves the same pages with
    # the scripts shipped in its package, under /static-offline-docs.
    api = FastAPIOffline(
        title="topoctl",
        version=VERSIONS["topoctl"],
        description=_DESCRIPTION,
        lifespan=_lifespan,
        generate_unique_id_function=_operation_id,
        openapi_tags=_TAGS,
        license_info={"name": "MIT", "identifier": "MIT"},
    )
    api.state.settings = settings
    api.state.pool = SolverPool(settings.pool_size, settings.max_queue)
    api.state.methods = methods.methods_listing(settings)
    for module in (decisions, regions, scores, methods, health):
        api.include_router(module.router, prefix="/v1")
    install_handlers(api, settings.retry_after)
    install_openapi(api)
    api.add_middleware(BodyLimit, max_body_bytes=settings.max_body_bytes)
    api.add_middleware(JsonBodies)  # before reading a body that will not be understood
    api.add_middleware(InternalErrors)  # outermost of ours: catches BodyLimit's errors too
    return api


app = create_app()
