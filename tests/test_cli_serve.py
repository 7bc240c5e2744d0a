"""The real ``topoctl serve`` and ``topoctl openapi --check`` commands, as subprocesses."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import httpx
import pytest

from solvers import decide
from solvers.examples import example_problem
from solvers.interchange import problem_to_dict
from tests.live_server import free_port

ROOT = Path(__file__).resolve().parents[1]
STARTUP = 20.0  # seconds the server may take to answer /v1/health/live
ENV = {**os.environ, "TOPOCTL_POOL_SIZE": "1"}  # one solver process: the machine is shared


def _topoctl(*args: str) -> list[str]:
    return [sys.executable, "-m", "topoctl", *args]


def _serve(env: dict[str, str], **popen: Any) -> tuple[int, subprocess.Popen[str]]:
    """``topoctl serve`` on a free loopback port, its output captured."""
    port = free_port()
    command = _topoctl("serve", "--host", "127.0.0.1", "--port", str(port))
    out, err = subprocess.PIPE, subprocess.PIPE
    proc = subprocess.Popen(command, cwd=ROOT, env=env, stdout=out, stderr=err, text=True, **popen)
    return port, proc


def _wait_live(proc: subprocess.Popen[str], url: str, probe: str = "live") -> None:
    deadline = time.monotonic() + STARTUP
    while True:
        if proc.poll() is not None:
            raise AssertionError(f"topoctl serve exited with {proc.returncode}")
        try:
            if httpx.get(f"{url}/v1/health/{probe}", timeout=1.0).status_code == 200:
                return
        except httpx.TransportError:
            pass
        if time.monotonic() > deadline:
            raise AssertionError(f"topoctl serve did not answer within {STARTUP} s")
        time.sleep(0.1)


def test_serve_answers_a_decision_and_stops_cleanly() -> None:
    # a misspelt setting is named at start-up (it used to be ignored without a word)
    port, proc = _serve({**ENV, "TOPOCTL_POOLSIZE": "5"})
    url = f"http://127.0.0.1:{port}"
    try:
        _wait_live(proc, url)
        # live at once, ready once the solver pool is warm: a decision before that is a 503
        _wait_live(proc, url, "ready")
        problem = example_problem()
        payload = {"problem": problem_to_dict(problem), "method": "greedy"}
        r = httpx.post(
            f"{url}/v1/decisions",
            content=json.dumps(payload),
            headers={"Content-Type": "application/json"},
            timeout=60.0,
        )
        assert r.status_code == 200, r.text
        body = r.json()
        ref = decide(problem, "greedy")
        assert body["method"] == "greedy" and body["status"] == ref.status.value
        assert [tuple(e) for e in body["deleted_links"]] == list(ref.deleted_links)
        assert [tuple(e) for e in body["added_links"]] == list(ref.added_links)
        assert body["central_node"] == ref.central_node
        assert body["diameter_after_deletion"] == ref.diameter_after_deletion
        assert body["cost_after_deletion"] == pytest.approx(ref.cost_after_deletion, rel=1e-12)
    finally:
        proc.terminate()  # SIGTERM: uvicorn's graceful shutdown
        try:
            _, stderr = proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            raise
    # uvicorn finishes its shutdown, then re-raises the SIGTERM it caught (exit -15)
    assert proc.returncode in (0, -signal.SIGTERM), stderr
    assert f"topoctl service on http://127.0.0.1:{port}" in stderr
    assert "Application shutdown complete" in stderr and "Finished server process" in stderr
    assert "TOPOCTL_POOLSIZE is not a setting and is ignored (did you mean TOPOCTL_POOL_SIZE?)" in (
        stderr
    )


def test_a_stop_sent_to_the_process_group_is_a_clean_shutdown() -> None:
    # a shell's `kill -- -PGID` (or a service manager's stop) reached the workers first: the
    # pool logged each as died and tried to replace it while the server shut down
    # its own process group, as under a shell's job control
    port, proc = _serve({**os.environ, "TOPOCTL_POOL_SIZE": "2"}, start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    try:
        _wait_live(proc, url)
        end = time.monotonic() + STARTUP
        while httpx.get(f"{url}/v1/health/ready", timeout=5.0).status_code != 200:
            assert time.monotonic() < end, "the pool did not warm up"
            time.sleep(0.1)
        os.killpg(proc.pid, signal.SIGTERM)
        _, stderr = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert "Application shutdown complete" in stderr, stderr
    assert "died" not in stderr and "replacing" not in stderr, stderr


def test_serve_on_a_taken_port_exits_3() -> None:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        port = sock.getsockname()[1]
        res = subprocess.run(
            _topoctl("serve", "--host", "127.0.0.1", "--port", str(port)),
            cwd=ROOT,
            env=ENV,
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )
    assert res.returncode == 3, res.stderr
    assert "address already in use" in res.stderr


def _check(*extra: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        _topoctl("openapi", "--check", *extra),
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def test_openapi_check_passes_on_the_repository_and_fails_on_a_changed_copy(
    tmp_path: Path,
) -> None:
    committed = ROOT / "openapi" / "openapi.json"
    res = _check()
    assert res.returncode == 0, res.stdout + res.stderr
    assert "up to date" in res.stdout
    # the same document elsewhere passes too: the check compares contents
    same = tmp_path / "same.json"
    same.write_text(committed.read_text(encoding="utf-8"), encoding="utf-8")
    assert _check("--out", str(same)).returncode == 0
    # one changed value: exit 1, naming the file
    doc = json.loads(committed.read_text(encoding="utf-8"))
    doc["info"]["title"] = doc["info"]["title"] + " (edited)"
    changed = tmp_path / "changed.json"
    changed.write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    res = _check("--out", str(changed))
    assert res.returncode == 1 and "differs" in res.stdout
    # a missing document is bad input (exit 2, on standard error), not a difference
    res = _check("--out", str(tmp_path / "missing.json"))
    assert res.returncode == 2 and "does not exist" in res.stderr and res.stdout == ""
