"""Provenance of an answer: a hash of the canonical input and the versions it ran on.

Examples
--------
>>> input_hash({"b": 1, "a": [1.0, "x"]}) == input_hash({"a": [1.0, "x"], "b": 1})
True
>>> sorted(VERSIONS)[:3]
['clarabel', 'cvxpy', 'fastapi']
"""

from __future__ import annotations

import hashlib
import json
import platform
from importlib import metadata
from typing import Any

__all__ = ["VERSIONS", "input_hash", "provenance"]

_PACKAGES = (
    "topoctl",
    "numpy",
    "scipy",
    "networkx",
    "cvxpy",
    "highspy",
    "clarabel",
    "fastapi",
    "pydantic",
)


def _version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "not installed"


#: Versions of topoctl, Python and the libraries (read from the installed metadata once,
#: without importing the libraries).
VERSIONS: dict[str, str] = {
    "topoctl": _version("topoctl"),
    "python": platform.python_version(),
    **{name: _version(name) for name in _PACKAGES[1:]},
}


def input_hash(payload: Any) -> str:
    """sha256 (hex) of the canonical JSON of ``payload``: sorted keys, no spaces, UTF-8."""
    # check_circular=False: the payloads are trees built from validated requests, and the
    # check costs ~15 % of the encoding on the request path.
    text = json.dumps(
        payload,
        sort_keys=True,
        separators=(",", ":"),
        ensure_ascii=False,
        allow_nan=False,
        check_circular=False,
    )
    return hashlib.sha256(text.encode()).hexdigest()


def provenance(digest: str, seed: int | None, method: str) -> dict[str, Any]:
    """The ``provenance`` block of a response."""
    return {"input_hash": digest, "seed": seed, "method": method, "versions": VERSIONS}
