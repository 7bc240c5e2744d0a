"""The app's OpenAPI document, with every model's examples exactly as written.

FastAPI serialises its document with ``exclude_none=True``, which also strips the null
values out of the examples (a ``Decision`` example's ``"bound": null``), so that published
examples failed their own schemas (``bound`` is required). :func:`openapi_document`
puts each model's examples back from pydantic's own JSON schema, where they are intact.
"""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi
from pydantic import BaseModel

from . import schemas

__all__ = ["install_openapi", "openapi_document"]


def _models() -> dict[str, type[BaseModel]]:
    """The service's models by class name (FastAPI's component names)."""
    found = {}
    for name in schemas.__all__:
        obj = getattr(schemas, name)
        if isinstance(obj, type) and issubclass(obj, BaseModel):
            found[obj.__name__] = obj
    return found


def openapi_document(api: FastAPI) -> dict[str, Any]:
    """FastAPI's document for ``api`` with the models' examples restored."""
    doc = get_openapi(  # what FastAPI.openapi() passes
        title=api.title,
        version=api.version,
        openapi_version=api.openapi_version,
        summary=api.summary,
        description=api.description,
        terms_of_service=api.terms_of_service,
        contact=api.contact,
        license_info=api.license_info,
        routes=api.routes,
        webhooks=api.webhooks.routes,
        tags=api.openapi_tags,
        servers=api.servers,
        separate_input_output_schemas=api.separate_input_output_schemas,
    )
    models = _models()
    for name, component in doc.get("components", {}).get("schemas", {}).items():
        model = models.get(name)
        if model is not None and "examples" in component:
            component["examples"] = model.model_json_schema()["examples"]
    return doc


def install_openapi(api: FastAPI) -> None:
    """Serve :func:`openapi_document` as ``api.openapi()`` (built once, then cached)."""

    def cached() -> dict[str, Any]:
        if api.openapi_schema is None:
            api.openapi_schema = openapi_document(api)
        return api.openapi_schema

    api.openapi = cached  # type: ignore[method-assign]
