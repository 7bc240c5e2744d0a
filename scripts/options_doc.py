"""Write docs/options.md: every option of every method and every setting of the service.

    python scripts/options_doc.py           # rewrite docs/options.md
    python scripts/options_doc.py --check   # exit 1 if it differs from the code

The tables are made from the registry (:func:`solvers.method_options`), the HTTP options
model (:class:`service.schemas.Options`, for the bounds that differ over HTTP) and the
settings model (:class:`service.config.Settings`), so they cannot fall behind the code.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from service.config import Settings
from service.schemas import Options
from service.schemas.options import HIDDEN_OPTIONS
from solvers import COMMON_OPTIONS, METHODS, method_options
from solvers.methods.base import OptionSpec

ROOT = Path(__file__).resolve().parents[1]
DOCUMENT = ROOT / "docs" / "options.md"

_HEAD = """# Options and settings

Generated from the code by `python scripts/options_doc.py` (the tests check it is current).
`decide(problem, method, **options)` takes these options; `evaluate(...)` the common ones
but `validate` (it always validates), or a decision's own with its `method`; over HTTP they
are the `options` object of a request, and `GET /v1/methods` lists them with the same
defaults. An unknown option, a value of the wrong type or outside its range is an
`UnknownOptionError` naming the option (a 422 naming `options.<name>` over HTTP).
"""


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f"`{value!r}`"
    return f"`{value!r}`"


def _number(x: float) -> str:
    """Integers as integers (powers of two from 2^17 as such), other numbers as %g."""
    if float(x).is_integer():
        n = int(x)
        return f"2^{n.bit_length() - 1}" if n >= 2**17 and n & (n - 1) == 0 else str(n)
    return f"{x:g}"


def _accepted(name: str, spec: OptionSpec, http: dict[str, Any] | None) -> str:
    if spec.choices is not None:
        return ", ".join(_value(c) for c in spec.choices)
    kinds = spec.kind if isinstance(spec.kind, tuple) else (spec.kind,)
    text = " or ".join("null" if k is type(None) else k.__name__ for k in kinds)
    bounds = []
    if spec.minimum is not None:
        bounds.append(f">= {_number(spec.minimum)}")
    if spec.maximum is not None:
        bounds.append(f"<= {_number(spec.maximum)}")
    if bounds:
        text += ", " + ", ".join(bounds)
    http_max = None if http is None else http.get("maximum")
    if http_max is not None and http_max != spec.maximum:
        text += f" (over HTTP <= {_number(http_max)})"
    if name == "time_limit":  # capped by the server, not refused
        text += " (over HTTP capped at `TOPOCTL_MAX_TIME_LIMIT`, the answer says so)"
    return text


def _http_bounds() -> dict[str, dict[str, Any]]:
    """Each option's JSON-schema bounds in the service's Options model."""
    schema = Options.model_json_schema()
    out: dict[str, dict[str, Any]] = {}
    for name, prop in schema["properties"].items():
        numeric = [a for a in prop.get("anyOf", [prop]) if "maximum" in a or "minimum" in a]
        out[name] = numeric[0] if numeric else {}
    return out


def _table(specs: dict[str, OptionSpec], http: dict[str, dict[str, Any]]) -> list[str]:
    rows = ["| option | default | accepted | meaning |", "|---|---|---|---|"]
    for name, spec in specs.items():
        doc = " ".join(spec.doc.split()).replace("|", "\\|")
        if name in HIDDEN_OPTIONS:
            doc += " Python API only: the service always validates (a 422 over HTTP)."
        accepted = _accepted(name, spec, http.get(name))
        rows.append(f"| `{name}` | {_value(spec.default)} | {accepted} | {doc} |")
    return rows


def _settings() -> list[str]:
    rows = ["| variable | default | meaning |", "|---|---|---|"]
    for name, field in Settings.model_fields.items():
        doc = " ".join((field.description or "").split())
        rows.append(f"| `TOPOCTL_{name.upper()}` | {_value(field.default)} | {doc} |")
    return rows


def document() -> str:
    """The text of docs/options.md for the code as it is."""
    http = _http_bounds()
    lines = [_HEAD, "## Options every method takes", "", *_table(COMMON_OPTIONS, http), ""]
    for method, spec in METHODS.items():
        own = {k: v for k, v in method_options(method).items() if k not in COMMON_OPTIONS}
        lines += [f"## `{method}`", "", spec.summary, ""]
        lines += [*_table(own, http), ""] if own else ["No options of its own.", ""]
    lines += [
        "## Service settings",
        "",
        "`topoctl serve` and `uvicorn service.main:app` read these environment variables",
        "(`service/config.py`); a value out of range stops the server at start with a message.",
        "",
        *_settings(),
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the file differs")
    args = parser.parse_args(argv)
    text = document()
    if args.check:
        current = DOCUMENT.read_text(encoding="utf-8") if DOCUMENT.exists() else ""
        if current != text:
            print(f"{DOCUMENT.relative_to(ROOT)} differs from the code", file=sys.stderr)
            return 1
        return 0
    DOCUMENT.write_text(text, encoding="utf-8")
    print(f"wrote {DOCUMENT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
