"""What a method receives and returns, and how its options are declared.

A method is a function ``(DecisionContext) -> MethodResult`` registered with a
:class:`MethodSpec`. The context carries the indexed problem with every score already
computed, so methods only decide; :func:`solvers.decide` turns their raw result into the
common :class:`~solvers.decision.Decision` and checks it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..decision import Limit, Status
from ..graph import UNREACHABLE
from ..problem import IndexedProblem
from ..scores import LinkScores

__all__ = [
    "DecisionContext",
    "MethodFn",
    "MethodResult",
    "MethodSpec",
    "OptionSpec",
    "base_graph_too_wide",
]


@dataclass(frozen=True)
class OptionSpec:
    """One option of a method: its default, accepted type and (optionally) allowed values."""

    default: Any
    kind: type | tuple[type, ...]
    doc: str
    choices: tuple[Any, ...] | None = None
    minimum: float | None = None
    maximum: float | None = None

    def check(self, value: Any) -> str | None:
        """An error message when ``value`` is not acceptable, else None."""
        kinds = self.kind if isinstance(self.kind, tuple) else (self.kind,)
        if isinstance(value, bool) and bool not in kinds:
            return f"expected {self._kind_name()}, got a boolean"
        if not (isinstance(value, kinds) or (float in kinds and isinstance(value, int))):
            try:
                shown = repr(value)
            except ValueError:  # an int past Python's 4300-digit limit
                shown = "(too long to show)"
            shown = shown if len(shown) <= 40 else shown[:37] + "..."
            # the value too: "--option time_limit=nan" is the text 'nan' (not JSON)
            return f"expected {self._kind_name()}, got {type(value).__name__} {shown}"
        if isinstance(value, float) and not math.isfinite(value):
            # an infinite time_limit solved, then broke the decision's strict JSON record
            return f"must be a finite number, got {value!r}"
        if self.choices is not None and value not in self.choices:
            return f"must be one of {list(self.choices)}, got {value!r}"
        if self.minimum is not None and isinstance(value, int | float) and value < self.minimum:
            return f"must be >= {self.minimum}, got {value!r}"
        if self.maximum is not None and isinstance(value, int | float) and value > self.maximum:
            return f"must be <= {self.maximum}, got {value!r}"
        return None

    def _kind_name(self) -> str:
        kinds = self.kind if isinstance(self.kind, tuple) else (self.kind,)
        return " or ".join("null" if k is type(None) else k.__name__ for k in kinds)


@dataclass(frozen=True)
class DecisionContext:
    """The indexed problem with scores of its base links and of its candidate links."""

    problem: IndexedProblem
    link_scores: LinkScores
    candidate_scores: LinkScores
    options: Mapping[str, Any]

    @property
    def link_cost(self) -> NDArray[np.float64]:
        """Estimated cost of every base link."""
        return self.link_scores.estimated_cost


@dataclass
class MethodResult:
    """A method's raw answer: which base links it deletes and which candidates it adds."""

    deleted: NDArray[np.bool_]
    added: NDArray[np.int64]
    status: Status = Status.FEASIBLE
    limit: Limit = Limit.NONE
    message: str = ""
    objective: float | None = None
    bound: float | None = None
    build_seconds: float = 0.0
    solve_seconds: float = 0.0
    # What the method already knows exactly, so that decide() need not recompute it.
    diameter_before: int | None = None
    kept_eccentricities: NDArray[np.int32] | None = None
    extra: dict[str, Any] = field(default_factory=dict)


MethodFn = Callable[[DecisionContext], MethodResult]


@dataclass(frozen=True)
class MethodSpec:
    """A registered method: its function, a one-line summary and its own options."""

    name: str
    fn: MethodFn
    summary: str
    options: Mapping[str, OptionSpec] = field(default_factory=dict)
    # checks how the resolved options go together (raises UnknownOptionError), so that a
    # bad combination is refused with the options, before any link is scored
    check: Callable[[Mapping[str, Any]], None] | None = None


def base_graph_too_wide(diameter: int, bound: int) -> str:
    """The INFEASIBLE message of every method when the base graph itself misses the bound.

    >>> base_graph_too_wide(9, 8)
    'the base graph has diameter 9, above diameter_bound 8; no deletion can meet the bound'
    """
    if diameter >= UNREACHABLE:
        return "the base graph is disconnected; no deletion can connect it"
    return (
        f"the base graph has diameter {diameter}, above diameter_bound {bound};"
        " no deletion can meet the bound"
    )
