"""``GET /v1/health/live``, ``/v1/health/ready`` and ``/v1/version``."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Response

from ..deps import PoolDep
from ..provenance import VERSIONS
from ..schemas import Liveness, Readiness, VersionInfo
from .common import INTERNAL_ERROR

__all__ = ["router"]

router = APIRouter()


@router.get(
    "/health/live",
    response_model=Liveness,
    response_description="The process runs.",
    responses={500: INTERNAL_ERROR},
    tags=["health"],
    summary="Liveness",
)
async def health_live() -> Any:
    """200 while the process runs."""
    return {"status": "alive"}


@router.get(
    "/health/ready",
    response_model=Readiness,
    response_description="A solver slot can take a call.",
    tags=["health"],
    responses={
        500: INTERNAL_ERROR,
        503: {
            "model": Readiness,
            "description": "The solver pool is starting, or replacing every worker.",
        },
    },
    summary="Readiness",
)
async def health_ready(pool: PoolDep, response: Response) -> Any:
    """200 while a solver slot can take a call, 503 while the pool is starting, every worker
    is being replaced or a replacement keeps failing (``replacing`` counts the slots down)."""
    ready = pool.ready
    if not ready:
        response.status_code = 503
    replacing = pool.replacing
    return {
        "status": "ready" if ready else ("replacing" if replacing else "starting"),
        "pool_size": pool.size,
        "busy": pool.busy,
        "waiting": pool.waiting,
        "replacing": replacing,
    }


@router.get(
    "/version",
    response_model=VersionInfo,
    response_description="The versions this server runs.",
    responses={500: INTERNAL_ERROR},
    tags=["meta"],
    summary="Versions",
)
async def get_version() -> Any:
    """Versions of the API, topoctl, Python and the libraries."""
    return {"api": "v1", "versions": VERSIONS}
