"""Settings of the service, read from ``TOPOCTL_*`` environment variables.

Examples
--------
>>> Settings(pool_size=1).pool_size
1
"""

from __future__ import annotations

import difflib
import os
from collections.abc import Mapping
from functools import lru_cache

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

__all__ = ["Settings", "get_settings", "unknown_variables"]


class Settings(BaseSettings):
    """Everything an operator may tune; each field is ``TOPOCTL_<NAME>`` in the environment."""

    model_config = SettingsConfigDict(env_prefix="TOPOCTL_", extra="ignore", frozen=True)

    host: str = Field(default="127.0.0.1", description="Interface uvicorn binds to.")
    port: int = Field(default=8000, ge=0, le=65535, description="TCP port uvicorn listens on.")
    workers: int = Field(default=1, ge=1, description="uvicorn worker processes.")
    pool_size: int = Field(
        default=2,
        ge=1,
        description="Solver processes per server process (each about 250 MiB warm and 290-300"
        " MiB after a few hundred milp and relaxation solves, where it levels off; measured"
        " at N = 20-40).",
    )
    max_queue: int = Field(
        default=64, ge=0, description="Requests that may wait for a solver slot before 503."
    )
    max_body_bytes: int = Field(default=4 * 1024 * 1024, ge=1, description="Largest request body.")
    max_nodes: int = Field(default=1000, ge=1, description="Most nodes of one problem.")
    max_batch: int = Field(default=64, ge=1, description="Most items of one batch request.")
    default_time_limit: float = Field(
        default=10.0, gt=0, description="Time limit (s) of methods that take one, when not given."
    )
    max_time_limit: float = Field(
        default=120.0, gt=0, description="Largest time limit (s) honoured."
    )
    deadline_margin: float = Field(
        default=1.0,
        ge=0,
        description="Seconds added to the time limit to form the hard deadline. It must cover"
        " the work outside the method's clock (validation, the answer's return), or"
        " time-limited calls overrun and have their workers replaced: with 0, every milp"
        " call on 80 nodes with a 1 s limit did. Scoring shortens the method's time instead,"
        " but cannot be interrupted: scoring longer than time limit + margin (Monte Carlo"
        " with many samples on a large team) still misses the deadline.",
    )
    default_deadline: float = Field(
        default=30.0, gt=0, description="Hard deadline (s) of work without a time limit."
    )
    retry_after: int = Field(default=1, ge=0, description="Retry-After (s) of a 503 answer.")


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """The process's settings, read from the environment once."""
    return Settings()


#: Variables of the project's own tools that share the prefix (the fuzz test's knobs).
_OTHERS = ("TOPOCTL_FUZZ_",)


def unknown_variables(environ: Mapping[str, str] | None = None) -> list[str]:
    """A warning for every ``TOPOCTL_*`` variable that is no setting (a misspelt one is
    otherwise ignored without a word), with the setting it most resembles.

    Examples
    --------
    >>> unknown_variables({"TOPOCTL_POOLSIZE": "5", "TOPOCTL_PORT": "8080", "HOME": "/",
    ...                    "TOPOCTL_FUZZ_SECONDS": "60", "TOPOCTL_COLOUR": "red"})
    ['TOPOCTL_COLOUR is not a setting and is ignored', \
'TOPOCTL_POOLSIZE is not a setting and is ignored (did you mean TOPOCTL_POOL_SIZE?)']
    """
    known = {f"TOPOCTL_{name.upper()}" for name in Settings.model_fields}
    out = []
    for name in sorted(environ if environ is not None else os.environ):
        upper = name.upper()
        if upper.startswith("TOPOCTL_") and upper not in known and not upper.startswith(_OTHERS):
            near = difflib.get_close_matches(upper, sorted(known), n=1, cutoff=0.8)
            hint = f" (did you mean {near[0]}?)" if near else ""
            out.append(f"{name} is not a setting and is ignored{hint}")
    return out
