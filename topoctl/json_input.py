"""Reading a JSON document from a file or standard input, with errors that name the source."""

from __future__ import annotations

import json
import sys
from typing import Any

from solvers.errors import TopoctlError

__all__ = ["InvalidFileError", "read_json"]


class InvalidFileError(TopoctlError):
    """An input file that cannot be read as a JSON document."""


def read_json(path: str) -> tuple[Any, bytes]:
    """The JSON document in ``path`` ('-': standard input) and the bytes it was read from.

    Raises
    ------
    InvalidFileError
        When the bytes are not UTF-8 text or not JSON; the message names the file.
    OSError
        When the file cannot be read (its message names the file).
    """
    name = "standard input" if path == "-" else path
    if path == "-":
        raw = sys.stdin.buffer.read()
    else:
        with open(path, "rb") as fh:
            raw = fh.read()
    try:
        return json.loads(raw.decode("utf-8")), raw
    except UnicodeDecodeError as exc:
        raise InvalidFileError(
            f"{name}: not UTF-8 text ({exc.reason} at byte {exc.start})"
        ) from None
    except json.JSONDecodeError as exc:
        raise InvalidFileError(f"{name}: not valid JSON: {exc}") from None
