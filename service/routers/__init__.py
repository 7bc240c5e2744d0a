"""The service's routers, mounted under ``/v1`` by :func:`service.main.create_app`."""

from . import decisions, health, methods, regions, scores

__all__ = ["decisions", "health", "methods", "regions", "scores"]
