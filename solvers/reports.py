"""Report tables of the broadcast protocol and the constants of the position estimator.

Every node keeps a table ``{i: (p_i, t_i)}`` of the latest timestamped position it knows for
each node (its message ``M^l``) and merges its neighbours' tables by keeping, node by node,
the newest report. :class:`EstimatorParameters` gathers the constants from which the central
node turns such reports into position regions (:mod:`solvers.regions`). The input checks of
this module are shared by the estimator modules.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidProblemError
from .model import error_bound

__all__ = ["EstimatorParameters", "Report", "ReportTable"]

FloatArray = NDArray[np.float64]


def _node(field: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise InvalidProblemError(field, f"must be a node index (an int >= 0), got {value!r}")
    return int(value)


def _finite(field: str, value: float) -> float:
    x = float(value)
    if not math.isfinite(x):
        raise InvalidProblemError(field, f"must be a finite number, got {value!r}")
    return x


def _position(field: str, value: ArrayLike, dim: int | None = None) -> FloatArray:
    p = np.array(value, dtype=np.float64)
    if p.ndim != 1 or p.shape[0] not in (2, 3):
        raise InvalidProblemError(field, f"must be a 2-D or 3-D point, got shape {p.shape}")
    if dim is not None and p.shape[0] != dim:
        raise InvalidProblemError(field, f"must have dimension {dim}, got {p.shape[0]}")
    if not np.all(np.isfinite(p)):
        raise InvalidProblemError(field, "must be finite numbers")
    return p


@dataclass(frozen=True)
class EstimatorParameters:
    """Constants of the estimator.

    Attributes
    ----------
    gain : float
        ``lambda > 1/2`` of Assumption 1.
    disturbance_bound : float
        ``d_M >= 0``.
    signal_speed : float
        ``v > 0``, speed of the communication medium.
    communication_radius : float
        ``R > 0``.

    Examples
    --------
    >>> EstimatorParameters(1.0, 0.1, 50.0, 10.0).validate()
    """

    gain: float
    disturbance_bound: float
    signal_speed: float
    communication_radius: float

    def validate(self) -> None:
        """Raise :class:`InvalidProblemError` naming the first bad field."""
        error_bound(0.0, self.gain, self.disturbance_bound)  # checks lambda and d_M
        for name in ("signal_speed", "communication_radius"):
            x = float(getattr(self, name))
            if not math.isfinite(x) or x <= 0.0:
                raise InvalidProblemError(name, f"must be a finite number > 0, got {x!r}")

    def eps(self, dt: ArrayLike) -> FloatArray:
        """Theorem 1 bound ``eps(dt)`` for these constants."""
        return error_bound(dt, self.gain, self.disturbance_bound)


@dataclass(frozen=True, eq=False, init=False)
class Report:
    """One entry of a node's table: where a node was (``position``) at ``timestamp``.

    Examples
    --------
    >>> Report([1.0, 2.0], 0.5).position.tolist()
    [1.0, 2.0]
    """

    position: FloatArray
    timestamp: float

    def __init__(self, position: ArrayLike, timestamp: float) -> None:
        p = _position("report.position", position)
        p.flags.writeable = False
        object.__setattr__(self, "position", p)
        object.__setattr__(self, "timestamp", _finite("report.timestamp", timestamp))


class ReportTable(Mapping[int, Report]):
    """Node ``owner``'s table ``{i: Report}`` (the message ``M^l`` it broadcasts).

    :meth:`receive` merges a neighbour's table with the protocol's rule: for each node, keep
    the report with the latest timestamp (``t_i^l = max_k t_i^k``, ``p_i^l`` the matching
    position); on a tie the report already held is kept.

    Examples
    --------
    >>> a, b = ReportTable(0), ReportTable(1)
    >>> a.record(0, [0.0, 0.0], 1.0); b.record(1, [5.0, 0.0], 1.0)
    >>> a.receive(b)
    1
    >>> a[1].timestamp, sorted(a)
    (1.0, [0, 1])
    """

    def __init__(self, owner: int, reports: Mapping[int, Report] | None = None) -> None:
        self._owner = _node("owner", owner)
        self._reports: dict[int, Report] = {}
        if reports is not None:
            self.receive(reports)

    @property
    def owner(self) -> int:
        return self._owner

    def __getitem__(self, node: int) -> Report:
        return self._reports[node]

    def __iter__(self) -> Iterator[int]:
        return iter(self._reports)

    def __len__(self) -> int:
        return len(self._reports)

    def _offer(self, node: int, report: Report) -> bool:
        key = _node("table", node)
        if not isinstance(report, Report):
            raise InvalidProblemError(f"table[{key}]", "must be a Report")
        held = self._reports.get(key)
        if held is not None and report.timestamp <= held.timestamp:
            return False
        self._reports[key] = report
        return True

    def record(self, node: int, position: ArrayLike, timestamp: float) -> None:
        """Store a direct observation (typically the owner's own state), same rule."""
        self._offer(node, Report(position, timestamp))

    def receive(self, other: Mapping[int, Report]) -> int:
        """Merge another table; return how many entries were replaced or added."""
        return sum(self._offer(node, rep) for node, rep in other.items())

    def copy(self) -> ReportTable:
        """A snapshot (reports are immutable, so a shallow copy suffices)."""
        out = ReportTable(self._owner)
        out._reports = dict(self._reports)
        return out
