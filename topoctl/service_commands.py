"""The service's commands: ``topoctl serve`` and ``topoctl openapi``.

``serve`` runs the FastAPI app under uvicorn with the settings of
:class:`service.config.Settings` (environment variables ``TOPOCTL_*``), flags overriding them.
``openapi`` writes the app's OpenAPI document (sorted keys, so diffs stay readable); with
``--check`` it only compares, for CI and for the test that pins the committed document.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from .arguments import int_at_least, port

__all__ = ["DEFAULT_DOCUMENT", "add_parsers", "openapi_document", "run"]

DEFAULT_DOCUMENT = Path("openapi") / "openapi.json"


def add_parsers(sub: Any) -> None:
    """Add ``serve`` and ``openapi`` to an argparse subparsers object."""
    serve = sub.add_parser("serve", help="run the HTTP service (uvicorn)")
    serve.add_argument("--host", default=None, help="bind address (default: settings, 127.0.0.1)")
    serve.add_argument("--port", type=port, default=None, help="port (default: settings, 8000)")
    serve.add_argument(
        "--workers",
        type=int_at_least(1),
        default=None,
        help="uvicorn worker processes (default: settings, 1)",
    )
    doc = sub.add_parser("openapi", help="write (or --check) the OpenAPI document")
    doc.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_DOCUMENT,
        help="document path (default: openapi/openapi.json under the current folder)",
    )
    doc.add_argument(
        "--check", action="store_true", help="exit 1 if the file differs from the app's document"
    )


def openapi_document() -> str:
    """The app's OpenAPI document as the text committed in ``openapi/openapi.json``."""
    from service.main import create_app

    return json.dumps(create_app().openapi(), indent=2, sort_keys=True) + "\n"


def run(args: argparse.Namespace) -> int:
    """Run the ``serve`` or ``openapi`` command."""
    if args.command == "openapi":
        text = openapi_document()
        if args.check:
            if not args.out.exists():  # nothing to compare with: bad input, not a difference
                print(
                    f"topoctl openapi: error: {args.out} does not exist (--out is relative to"
                    " the current folder; run from the project root, or give the path)",
                    file=sys.stderr,
                )
                return 2
            if args.out.read_text(encoding="utf-8") != text:
                print(f"{args.out} differs from the app's document; run topoctl openapi")
                return 1
            print(f"{args.out} is up to date")
            return 0
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text, encoding="utf-8")
        print(f"wrote {args.out}")
        return 0
    import uvicorn
    from pydantic import ValidationError

    from service.config import get_settings

    try:
        settings = get_settings()
    except ValidationError as exc:
        for err in exc.errors():
            name = "TOPOCTL_" + "_".join(str(part) for part in err["loc"]).upper()
            print(f"topoctl serve: error: {name}: {err['msg']}", file=sys.stderr)
        return 2
    host = args.host or settings.host
    port = args.port if args.port is not None else settings.port
    workers = args.workers if args.workers is not None else settings.workers
    print(f"topoctl service on http://{host}:{port} (docs at /docs)", file=sys.stderr)
    uvicorn.run("service.main:app", host=host, port=port, workers=workers, log_level="info")
    return 0
