"""Argument types shared by the ``topoctl`` subcommands.

Each type raises :class:`argparse.ArgumentTypeError`, which argparse reports as one line
naming the flag (``argument --sizes: ...``) with exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable, Sequence
from typing import Any

from solvers.errors import TopoctlError

__all__ = [
    "UsageError",
    "int_at_least",
    "int_list",
    "name_list",
    "name_value",
    "port",
    "seconds",
]


class UsageError(TopoctlError, ValueError):
    """Arguments a command refuses after parsing them (reported in one line, exit code 2)."""


def name_value(text: str) -> tuple[str, Any]:
    """Parse ``NAME=VALUE``; VALUE is read as JSON when it is JSON, else kept as text.

    Examples
    --------
    >>> name_value("time_limit=2.5"), name_value("candidate_order=paper")
    (('time_limit', 2.5), ('candidate_order', 'paper'))
    """
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"expected name=value, got {text!r}")
    name, raw = text.split("=", 1)
    try:
        value: Any = json.loads(raw)
    except json.JSONDecodeError:
        value = raw
    return name.strip(), value


def int_at_least(minimum: int) -> Callable[[str], int]:
    """A type for an integer ``>= minimum``.

    >>> int_at_least(1)("3")
    3
    """

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
        return value

    parse.__name__ = f"integer >= {minimum}"
    return parse


def int_list(minimum: int) -> Callable[[str], list[int]]:
    """A type for a non-empty comma-separated list of integers ``>= minimum``.

    >>> int_list(2)("20,50")
    [20, 50]
    """
    one = int_at_least(minimum)

    def parse(text: str) -> list[int]:
        items = [v.strip() for v in text.split(",") if v.strip()]
        if not items:
            raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}")
        return [one(v) for v in items]

    parse.__name__ = f"list of integers >= {minimum}"
    return parse


def name_list(choices: Sequence[str], what: str = "name") -> Callable[[str], list[str]]:
    """A type for a non-empty comma-separated list of names among ``choices``.

    >>> name_list(["A", "B", "C"])("C,A")
    ['C', 'A']
    """

    def parse(text: str) -> list[str]:
        names = [v.strip() for v in text.split(",") if v.strip()]
        if not names:
            raise argparse.ArgumentTypeError(f"expected comma-separated {what}s, got {text!r}")
        unknown = [v for v in names if v not in choices]
        if unknown:
            raise argparse.ArgumentTypeError(
                f"unknown {what}(s) {', '.join(unknown)}; known: {', '.join(choices)}"
            )
        return names

    parse.__name__ = f"list of {what}s"
    return parse


def seconds(text: str) -> float:
    """A type for a positive, finite number of seconds.

    >>> seconds("2.5")
    2.5
    """
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive finite number, got {text!r}")
    return value


def port(text: str) -> int:
    """A type for a TCP port, 1-65535.

    >>> port("8000")
    8000
    """
    value = int_at_least(1)(text)
    if value > 65535:
        raise argparse.ArgumentTypeError(f"a TCP port is at most 65535, got {value}")
    return value
