"""What a study or benchmark file records about its own run, so that it can be reproduced.

Examples
--------
>>> rec = run_record("compare", {"sizes": [20], "seeds": 3})
>>> sorted(rec)
['arguments', 'command', 'commit', 'machine', 'started', 'versions']
>>> rec["arguments"]["seeds"], "numpy" in rec["versions"]
(3, True)
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

from service.provenance import VERSIONS

__all__ = ["run_record", "write_strict_json"]

_ROOT = Path(__file__).resolve().parents[1]

#: What a benchmark or study depends on beyond a decision's libraries: the compiled
#: kernels (numba, llvmlite) and the HTTP client and server of the load command.
_RUN_PACKAGES = ("numba", "llvmlite", "httpx", "uvicorn")


def _version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "not installed"


def _commit() -> str | None:
    """The checked-out commit (with ``+dirty`` when the tree has changes), if in a git clone."""
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=_ROOT, capture_output=True, text=True, timeout=10
        )
        if head.returncode != 0:
            return None
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=_ROOT,
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def run_record(command: str, arguments: dict[str, Any]) -> dict[str, Any]:
    """The command, its arguments, start time (UTC), commit, library versions and machine.

    Parameters
    ----------
    command : str
        The command's name (e.g. ``"compare"``).
    arguments : dict
        Its arguments, JSON values or paths (written as strings).

    Returns
    -------
    dict
        ``command``, ``arguments``, ``started`` (ISO 8601, seconds), ``commit`` (with
        ``+dirty`` for a changed tree; None outside a git clone), ``versions`` and
        ``machine``.

    Examples
    --------
    >>> import datetime
    >>> rec = run_record("study", {"out": Path("results") / "table1", "runs": 10})
    >>> rec["command"], rec["arguments"]
    ('study', {'out': 'results/table1', 'runs': 10})
    >>> datetime.datetime.fromisoformat(rec["started"]).utcoffset()
    datetime.timedelta(0)
    >>> sorted(rec["machine"])
    ['cpus', 'platform', 'processor']
    """
    return {
        "command": command,
        "arguments": {k: str(v) if isinstance(v, Path) else v for k, v in arguments.items()},
        "started": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "commit": _commit(),
        "versions": {**VERSIONS, **{name: _version(name) for name in _RUN_PACKAGES}},
        "machine": {
            "platform": platform.platform(),
            "processor": platform.machine(),
            "cpus": os.cpu_count(),
        },
    }


def write_strict_json(path: Path, document: Any) -> None:
    """Write ``document`` as strict JSON (a NaN or infinity is an error, not ``NaN``).

    A document that is an object is indented, except that each item of one of its lists
    (a results file's rows) stays on one line: rows that carry link lists would otherwise
    take dozens of lines each, and one row per line reads and diffs as a table.

    Parameters
    ----------
    path : Path
        The file to write (its folder must exist); with a final newline.
    document : Any
        JSON data.

    Raises
    ------
    ValueError
        When ``document`` holds NaN or an infinity (nothing is written).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = Path(tmp) / "record.json"
    ...     rows = [{"cost": 0.5, "links": [[0, 1]]}]
    ...     write_strict_json(path, {"run": {"seeds": 3}, "rows": rows})
    ...     text = path.read_text()
    ...     write_strict_json(Path(tmp) / "bad.json", {"rows": [{"cost": float("inf")}]})
    ...     # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: Out of range float values are not JSON compliant...
    >>> json.loads(text)["rows"][0]["links"], text.splitlines()
    ([[0, 1]], ['{', '  "run": {', '    "seeds": 3', '  },', '  "rows": [', \
'    {"cost": 0.5, "links": [[0, 1]]}', '  ]', '}'])
    """
    path.write_text(_record_text(document) + "\n", encoding="utf-8")


def _record_text(document: Any) -> str:
    if not isinstance(document, dict):
        return json.dumps(document, indent=2, allow_nan=False)
    members = []
    for key, value in document.items():
        if isinstance(value, list) and value:
            items = ",\n".join("    " + json.dumps(item, allow_nan=False) for item in value)
            text = "[\n" + items + "\n  ]"
        else:
            text = json.dumps(value, indent=2, allow_nan=False).replace("\n", "\n  ")
        # json's own reading of a key that is no string (1 -> "1", True -> "true")
        name = key if isinstance(key, str) else json.dumps(key)
        members.append(f"  {json.dumps(name)}: {text}")
    return "{\n" + ",\n".join(members) + "\n}" if members else "{}"
