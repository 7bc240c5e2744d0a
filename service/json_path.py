"""Pydantic's error locations as paths into the JSON the client sent.

Pydantic puts the names of union members and validators into ``loc`` (a ball region's
radius is at ``["regions", 0, "ball", "radius"]``, a label that is neither integer nor
string at ``["nodes", 0, "int"]``). Clients want the path of the offending value in their
own document, which is what the core's errors give, so :func:`json_path` keeps only the
steps that exist in the document (and the name of a missing field).

Examples
--------
>>> doc = {"regions": [{"kind": "ball", "radius": -1}]}
>>> json_path(["regions", 0, "ball", "radius"], doc, "greater_than_equal")
['regions', 0, 'radius']
>>> json_path(["regions", 0, "ball", "centre"], doc, "missing")
['regions', 0, 'centre']
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["json_path"]


def json_path(loc: Sequence[str | int], document: Any, kind: str) -> list[str | int]:
    """The steps of ``loc`` that lead through ``document``; ``kind`` is the error type."""
    path: list[str | int] = []
    node = document
    for k, step in enumerate(loc):
        if isinstance(node, Mapping) and isinstance(step, str) and step in node:
            path.append(step)
            node = node[step]
        elif (
            isinstance(node, list)
            and isinstance(step, int)
            and not isinstance(step, bool)
            and 0 <= step < len(node)
        ):
            path.append(step)
            node = node[step]
        elif kind == "missing" and k == len(loc) - 1 and isinstance(node, Mapping):
            path.append(step)  # the absent field itself
        # else: a union member or validator name, not a step in the document
    return path
