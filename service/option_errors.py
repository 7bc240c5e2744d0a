"""Pydantic's errors about request options, said the way the core says them.

A misspelled option (``"candidate_ordr"``) is refused by the request schema before the
edge sees the method, as pydantic's generic ``extra_forbidden`` ("Extra inputs are not
permitted"); a name the method does not take but the schema knows (``tree`` for greedy)
got ``unknown_option`` with the names it takes. Both are the same mistake, so both get the
second form. A body that is not JSON gets the line and column of the fault, which the
edge's paths into the document leave out; one that cannot even be decoded (not UTF-8, or
nested past Python's recursion limit) gets what went wrong instead of FastAPI's "There was
an error parsing the body".

Examples
--------
>>> unknown_option_message("candidate_ordr", {"method": "mst", "options": {}}, "/v1/decisions")
"method 'mst' does not take option 'candidate_ordr'; it takes: reading, score_method, \
score_samples, seed, central_node_rule"
>>> json_position_message("Expecting value", '{\\n  "a": ,\\n}', 9)  # as json.loads says it
'JSON decode error: Expecting value at line 2, column 8 (character 9)'
>>> bad = UnicodeDecodeError("utf-8", b'{"a": "\\xff"}', 7, 8, "invalid start byte")
>>> unreadable_body_message(bad)
'the body is not UTF-8 text: byte 0xff at offset 7 (invalid start byte)'
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from pydantic import BaseModel

from solvers import METHODS, method_options

__all__ = ["json_position_message", "unknown_option_message", "unreadable_body_message"]


def unknown_option_message(name: str, container: Any, url_path: str) -> str:
    """What to say about option ``name`` in the object ``container`` (which holds it under
    ``options``, and may name a ``method``), sent to ``url_path``."""
    # imported here: the request schemas use this module for their batch items
    from .schemas.options import HIDDEN_OPTIONS, Options, ScoringOptions
    from .schemas.scores import LinkScoreOptions

    method = container.get("method") if isinstance(container, Mapping) else None
    scores = url_path.rstrip("/").endswith("/scores")  # takes no method: a stray one is not read
    if isinstance(method, str) and method in METHODS and not scores:
        takes = ", ".join(n for n in method_options(method) if n not in HIDDEN_OPTIONS)
        return f"method {method!r} does not take option {name!r}; it takes: {takes}"
    path = url_path.rstrip("/")
    model: type[BaseModel] = Options
    if scores:
        model = LinkScoreOptions  # the scores alone: no central node rule
    elif path.endswith("/evaluate"):
        model = ScoringOptions  # evaluate without a method takes the scoring options
    return f"{name!r} is not an option; the options are: {', '.join(model.model_fields)}"


def json_position_message(error: str, document: str, position: int) -> str:
    """``error`` at ``position`` of ``document``, with its line and column (from 1)."""
    before = document[:position]
    line = before.count("\n") + 1
    column = position - (before.rfind("\n") + 1) + 1
    return f"JSON decode error: {error} at line {line}, column {column} (character {position})"


def unreadable_body_message(cause: BaseException | None) -> str:
    """What to say about a body that ``json.loads`` could not even decode, from its error."""
    if isinstance(cause, UnicodeDecodeError):
        byte = cause.object[cause.start : cause.start + 1]
        shown = f"byte 0x{byte[0]:02x}" if byte else "the end"
        return f"the body is not UTF-8 text: {shown} at offset {cause.start} ({cause.reason})"
    if isinstance(cause, RecursionError):
        # json.loads recurses once per level; a problem needs a handful of them
        return (
            "the JSON is nested too deeply to read (past Python's recursion limit of about"
            " 1000 levels, far more than any request needs)"
        )
    if cause is None:
        return "the body cannot be read as JSON"
    return f"the body cannot be read as JSON ({type(cause).__name__}: {cause})"
