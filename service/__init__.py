"""topoctl's HTTP service (FastAPI); filled by the HTTP-service issue."""

__all__: list[str] = []
