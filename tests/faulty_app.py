"""The real service with one route that fails like a bug would, for the 500 tests."""

from __future__ import annotations

from service.main import create_app

__all__ = ["app"]

app = create_app()


@app.get("/v1/test/bug")
def bug() -> None:
    raise RuntimeError("a bug in a handler")
