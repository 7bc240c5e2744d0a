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
from pathlib import Path
from typing import Any

from service.provenance import VERSIONS

__all__ = ["run_record", "write_strict_json"]

_ROOT = Path(__file__).resolve().parents[1]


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
    """The command, its arguments, start time (UTC), commit, library versions and machine."""
    return {
        "command": command,
        "arguments": {k: str(v) if isinstance(v, Path) else v for k, v in arguments.items()},
        "started": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "commit": _commit(),
        "versions": dict(VERSIONS),
        "machine": {
            "platform": platform.platform(),
            "processor": platform.machine(),
            "cpus": os.cpu_count(),
        },
    }


def write_strict_json(path: Path, document: Any) -> None:
    """Write ``document`` as strict JSON (a NaN or infinity is an error, not ``NaN``)."""
    path.write_text(json.dumps(document, indent=2, allow_nan=False) + "\n", encoding="utf-8")
