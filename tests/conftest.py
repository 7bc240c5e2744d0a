"""Shared test settings."""

from hypothesis import settings

settings.register_profile("ci", deadline=None, print_blob=True)
settings.load_profile("ci")


from collections.abc import Iterator  # noqa: E402

import pytest  # noqa: E402

from tests.live_server import running_server  # noqa: E402


@pytest.fixture(scope="session")
def live_server() -> Iterator[str]:
    """Base URL of one real uvicorn server on 127.0.0.1, shared by the whole session."""
    with running_server() as url:
        yield url
