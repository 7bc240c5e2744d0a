"""Dependencies of the endpoints: the app's settings and its solver pool.

They are coroutines on purpose: FastAPI runs plain functions in a thread pool, which
costs a thread hand-off per dependency and request.

Examples
--------
>>> from fastapi import FastAPI
>>> from service.config import Settings
>>> app = FastAPI()
>>> app.state.settings = Settings(pool_size=1)
>>> class _Req:
...     pass
>>> req = _Req(); req.app = app
>>> import asyncio
>>> asyncio.run(settings_of(req)).pool_size
1
"""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from .config import Settings
from .pool import SolverPool

__all__ = ["PoolDep", "SettingsDep", "pool_of", "settings_of"]


async def settings_of(request: Request) -> Settings:
    """The settings the app was created with."""
    settings: Settings = request.app.state.settings
    return settings


async def pool_of(request: Request) -> SolverPool:
    """The app's solver pool."""
    pool: SolverPool = request.app.state.pool
    return pool


SettingsDep = Annotated[Settings, Depends(settings_of)]
PoolDep = Annotated[SolverPool, Depends(pool_of)]
