"""Typed errors of the decision core.

Every error raised for bad input is an :class:`InvalidProblemError`, which names the
offending field (a dotted path such as ``regions[3].radii``) so that the HTTP layer can
map it onto a 422 answer without parsing messages.

They pickle with their fields (``__reduce__``), so an error raised in a worker process
reaches the caller intact instead of breaking the process pool.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "InvalidProblemError",
    "TopoctlError",
    "UnknownMethodError",
    "UnknownOptionError",
]


class TopoctlError(Exception):
    """Base class of every error raised by :mod:`solvers`."""


class InvalidProblemError(TopoctlError, ValueError):
    """The input does not describe a valid problem.

    Parameters
    ----------
    field : str
        Dotted path of the offending input field, e.g. ``"links[4]"``.
    message : str
        What is wrong with it.
    """

    def __init__(self, field: str, message: str) -> None:
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message

    def __reduce__(self) -> tuple[Any, ...]:
        return type(self), (self.field, self.message)


class UnknownMethodError(TopoctlError, ValueError):
    """``decide`` was asked for a method that is not registered."""

    def __init__(self, method: str, available: list[str]) -> None:
        super().__init__(f"unknown method {method!r}; available: {', '.join(available)}")
        self.method = method
        self.available = available

    def __reduce__(self) -> tuple[Any, ...]:
        return type(self), (self.method, self.available)


class UnknownOptionError(TopoctlError, ValueError):
    """A method was given an option it does not accept, or a value out of range."""

    def __init__(self, method: str, option: str, message: str) -> None:
        super().__init__(f"method {method!r}, option {option!r}: {message}")
        self.method = method
        self.option = option
        self.message = message

    def __reduce__(self) -> tuple[Any, ...]:
        return type(self), (self.method, self.option, self.message)
