"""An unexpected exception is a JSON 500, and the connection keeps serving."""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest

from tests.live_server import running_server


@pytest.fixture(scope="module")
def faulty_server() -> Iterator[str]:
    env = {"TOPOCTL_POOL_SIZE": "1"}
    with running_server(env, app="tests.faulty_app:app") as url:
        yield url


def test_bug_is_a_json_500_and_the_keep_alive_connection_survives(faulty_server: str) -> None:
    with httpx.Client(base_url=faulty_server, timeout=30.0) as client:
        for _ in range(2):  # the same pooled connection, twice
            r = client.get("/v1/test/bug")
            assert r.status_code == 500
            assert r.json() == {"detail": "internal error: RuntimeError"}
            live = client.get("/v1/health/live")
            assert live.status_code == 200
