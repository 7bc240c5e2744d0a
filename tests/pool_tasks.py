"""Module-level functions the pool tests send to worker processes (they must unpickle there)."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

__all__ = [
    "BadError",
    "add",
    "crash",
    "greedy_decision",
    "noop",
    "pid",
    "raise_bad",
    "raise_value_error",
    "sleep_then_pid",
    "slow_warm_up",
    "write_pid_then_sleep",
]


def noop() -> None:
    """Do nothing (dispatch overhead)."""


def add(a: Any, b: Any) -> Any:
    """``a + b``."""
    return a + b


def pid() -> int:
    """The worker's process id."""
    return os.getpid()


def sleep_then_pid(seconds: float) -> int:
    """Sleep, then return the worker's process id."""
    time.sleep(seconds)
    return os.getpid()


def slow_warm_up() -> None:
    """A warm-up that takes 2 s (the real one loads CVXPY and numba's kernels)."""
    time.sleep(2.0)


def write_pid_then_sleep(path: str, seconds: float) -> None:
    """Record the worker's pid in ``path``, then sleep (to overrun a deadline)."""
    Path(path).write_text(str(os.getpid()))
    time.sleep(seconds)


def crash(code: int) -> None:
    """End the worker process at once, as a segfaulting solver would."""
    os._exit(code)


def raise_value_error(message: str) -> None:
    """Raise ``ValueError(message)``."""
    raise ValueError(message)


class BadError(Exception):
    """An exception whose constructor does not match its args: it does not unpickle."""

    def __init__(self, a: int, b: int) -> None:
        super().__init__(f"{a}/{b}")


def raise_bad() -> None:
    """Raise an exception that cannot travel back by pickle."""
    raise BadError(1, 2)


def greedy_decision(seed: int, n: int = 12) -> dict[str, Any]:
    """The greedy decision on ``random_problem(n, seed)``, as a plain dict."""
    from solvers import decide
    from solvers.examples import random_problem
    from solvers.interchange import decision_to_dict

    return decision_to_dict(decide(random_problem(n, seed=seed)[0], "greedy"))
