"""Argument types shared by the ``topoctl`` subcommands.

Each type raises :class:`argparse.ArgumentTypeError`, which argparse reports as one line
naming the flag (``argument --sizes: ...``) with exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from solvers.errors import TopoctlError

__all__ = [
    "Accumulate",
    "UsageError",
    "int_at_least",
    "int_list",
    "name_list",
    "name_value",
    "output_stem",
    "port",
    "results_file",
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


def int_at_least(minimum: int, maximum: int | None = None) -> Callable[[str], int]:
    """A type for an integer ``>= minimum`` (and ``<= maximum`` when given).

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
        if maximum is not None and value > maximum:
            raise argparse.ArgumentTypeError(f"must be <= {maximum}, got {value}")
        return value

    parse.__name__ = f"integer >= {minimum}"
    return parse


def int_list(minimum: int, maximum: int | None = None) -> Callable[[str], list[int]]:
    """A type for a non-empty comma-separated list of integers ``>= minimum`` (and
    ``<= maximum`` when given).

    >>> int_list(2)("20,50")
    [20, 50]
    """
    one = int_at_least(minimum, maximum)

    def parse(text: str) -> list[int]:
        values = [one(v) for v in _items(text, "integers")]
        _refuse_repeats(values)
        return values

    parse.__name__ = f"list of integers >= {minimum}"
    return parse


def name_list(choices: Sequence[str], what: str = "name") -> Callable[[str], list[str]]:
    """A type for a non-empty comma-separated list of names among ``choices``.

    >>> name_list(["A", "B", "C"])("C,A")
    ['C', 'A']
    """

    def parse(text: str) -> list[str]:
        names = _items(text, f"{what}s")
        _refuse_repeats(names)
        unknown = [v for v in names if v not in choices]
        if unknown:
            raise argparse.ArgumentTypeError(
                f"unknown {what}(s) {', '.join(unknown)}; known: {', '.join(choices)}"
            )
        return names

    parse.__name__ = f"list of {what}s"
    return parse


def _items(text: str, what: str) -> list[str]:
    """The comma-separated items of ``text``; an empty one (``"12,"``, ``"a,,b"``) is refused."""
    items = [v.strip() for v in text.split(",")]
    if not any(items):
        raise argparse.ArgumentTypeError(f"expected comma-separated {what}, got {text!r}")
    if not all(items):
        raise argparse.ArgumentTypeError(f"an empty item in {text!r}")
    return items


def _refuse_repeats(values: Sequence[object]) -> None:
    # a value given twice would count twice (in a study's cells, a comparison's medians)
    seen: set[object] = set()
    for value in values:
        if value in seen:
            raise argparse.ArgumentTypeError(f"{value!r} given more than once")
        seen.add(value)


class Accumulate(argparse.Action):
    """Join the lists of a repeated flag: ``--sizes 12 --sizes 15`` is ``--sizes 12,15``.

    argparse's plain ``store`` keeps the last one only, so the earlier ones were dropped
    without a word; a value given twice is refused, as within one list.

    >>> parser = argparse.ArgumentParser(exit_on_error=False)
    >>> _ = parser.add_argument("--sizes", type=int_list(2), action=Accumulate, default=[20])
    >>> parser.parse_args([]).sizes, parser.parse_args(["--sizes", "12", "--sizes", "15"]).sizes
    ([20], [12, 15])
    """

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        current = getattr(namespace, self.dest, None)
        # the first time the flag is seen the value there is the default, which it replaces
        earlier = current if isinstance(current, list) and current is not self.default else []
        joined = [*earlier, *(values if isinstance(values, list) else [values])]
        try:
            _refuse_repeats(joined)
        except argparse.ArgumentTypeError as exc:
            raise argparse.ArgumentError(self, str(exc)) from None
        setattr(namespace, self.dest, joined)


def output_stem(text: str) -> Path:
    """A type for an output stem ``OUT`` (the files are ``OUT.csv`` and ``OUT.json``).

    A name that ends in a separator, or is empty, ``.`` or ``..``, names a folder, not
    files, and is refused (``.`` used to fail with a traceback, ``..`` to write files named
    ``...csv``).

    >>> output_stem("results/compare")
    PosixPath('results/compare')
    """
    path = Path(text)
    last = text.rsplit("/", 1)[-1]  # pathlib would read "x/." as "x"
    if not text.strip() or last in ("", ".", "..") or path.name in ("", ".", ".."):
        raise argparse.ArgumentTypeError(
            f"{text!r} names a folder; give the files' stem, e.g. {str(path / 'compare')!r}"
        )
    return path


def results_file(text: str) -> Path:
    """A type for a results file to write at the end of a run, checked before the run.

    A benchmark that found out only at its end that ``--out`` names a folder, or a path
    under a file, lost its minutes of measurements with a traceback.

    >>> results_file("benchmarks/results/milp.json").name
    'milp.json'
    """
    from topoctl.output_files import unwritable_file

    path = Path(text)
    if not text.strip():
        problem: str | None = "an empty file name"
    elif text.endswith(("/", os.sep)):  # Path() drops the slash: "results/" became a file
        problem = f"{text} names a folder; give the file's name"
    else:
        problem = unwritable_file(path)
    if problem is not None:
        raise argparse.ArgumentTypeError(problem)
    return path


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
