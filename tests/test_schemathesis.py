"""Property-based fuzzing of the live server from its own OpenAPI document (schemathesis).

Bounded for CI: ``TOPOCTL_FUZZ_EXAMPLES`` examples per operation (default 300) within
``TOPOCTL_FUZZ_SECONDS`` (default 120). A longer run on demand::

    TOPOCTL_FUZZ_EXAMPLES=1000 TOPOCTL_FUZZ_SECONDS=1200 python -m pytest tests/test_schemathesis.py

Checks: no 5xx, every status code, content type, header and body conforms to the document.
Not run: ``positive_data_acceptance`` (schema-valid bodies may still be semantically bad, e.g.
a self-loop, and are rightly 422) and ``negative_data_rejection`` for the batch (a bad item
is answered inside a 200 by design).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

CHECKS = ",".join(
    [
        "not_a_server_error",
        "status_code_conformance",
        "content_type_conformance",
        "response_headers_conformance",
        "response_schema_conformance",
    ]
)


def test_fuzz_the_live_server(live_server: str, tmp_path: Path) -> None:
    examples = os.environ.get("TOPOCTL_FUZZ_EXAMPLES", "300")
    seconds = os.environ.get("TOPOCTL_FUZZ_SECONDS", "120")
    exe = shutil.which("schemathesis") or shutil.which("st")
    cmd = [exe] if exe else [sys.executable, "-m", "schemathesis.cli"]
    cmd += [
        "run", f"{live_server}/openapi.json",
        "--checks", CHECKS,
        "--max-examples", examples,
        "--max-time", seconds,
        "--seed", "20261214",
        "--workers", "2",
        "--request-timeout", "30",
        "--suppress-health-check", "all",
        "--report-dir", str(tmp_path),
    ]  # fmt: skip
    run = subprocess.run(
        cmd, capture_output=True, text=True, cwd=tmp_path, timeout=float(seconds) + 120
    )
    tail = "\n".join((run.stdout + run.stderr).splitlines()[-60:])
    assert run.returncode == 0, tail
    assert "passed" in run.stdout, tail
