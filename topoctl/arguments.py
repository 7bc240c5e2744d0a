"""Argument types shared by the ``topoctl`` subcommands."""

from __future__ import annotations

import argparse
import json
from typing import Any

__all__ = ["name_value"]


def name_value(text: str) -> tuple[str, Any]:
    """Parse ``NAME=VALUE``; VALUE is read as JSON when it is JSON, else kept as text.

    Examples
    --------
    >>> name_value("time_limit=2.5"), name_value("candidate_order=paper")
    (('time_limit', 2.5), ('candidate_order', 'paper'))
    """
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"expected name=value, got {text!r}")
    name, raw = text.split("=", 1)
    try:
        value: Any = json.loads(raw)
    except json.JSONDecodeError:
        value = raw
    return name.strip(), value
