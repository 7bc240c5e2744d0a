"""The thresholds of a decision (:class:`Parameters`) and the limits every value must keep.

Separate from :mod:`solvers.problem` because the limits are shared: the problem's region
checks use :data:`MAX_LENGTH`, and every method that tests a budget uses
:func:`budget_slack`.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import InvalidProblemError

__all__ = ["MAX_LENGTH", "MAX_LINK_COST", "Parameters", "budget_slack"]

#: Largest coordinate, radius or communication radius: squared distances stay finite.
MAX_LENGTH = 1e150

#: Largest link cost ``c_max R (1 - rho_m)``: a sum over any graph's links stays finite.
MAX_LINK_COST = 1e150


def budget_slack(link_cost: NDArray[np.float64]) -> float:
    """How far a total may exceed ``budget - budget_margin`` and still fit: rounding only.

    ``1e-9`` of the largest link cost: relative to the costs' scale (an absolute ``1e-9``
    let a graph costing 8e-10 fit a budget of 0 when ``c_max`` was 1e-9, and refused a
    budget met exactly up to the last bit of a float sum).

    >>> budget_slack(np.array([0.0, 0.5, 0.25]))
    5e-10
    """
    return 1e-9 * float(np.max(link_cost, initial=0.0))


@dataclass(frozen=True)
class Parameters:
    """Thresholds of the decision (the paper's symbols in brackets).

    Parameters
    ----------
    communication_radius : float, default 1.0
        Communication radius [R], > 0.
    rho_m : float, default 0.6
        Fraction of R above which a link costs [rho_m], in (0, 1).
    c_max : float, default 1.0
        Cost slope of a stretched link [c_max], > 0.
    alpha : float, default 0.8
        Threshold of the risk score P>(alpha) [alpha], in (0, 1); reported per base link by
        :func:`solvers.score_links` (and ``POST /v1/scores``), used by no method.
    p : float, default 0.1
        A candidate link is added when its confidence score is at least ``1 - p`` [p], in [0, 1].
    diameter_bound : int, default 8
        Largest admissible hop diameter of the graph after deletion [tau_D], >= 1.
    cost_threshold : float, default 0.0
        Only links whose estimated cost is at least this are deletion candidates [c_bar], >= 0.
    budget_margin : float, default 0.0
        Safety margin subtracted from the budget [delta], >= 0.
    budget : float, default inf
        Total cost budget [C], >= 0 (``inf`` for none).
    """

    communication_radius: float = 1.0
    rho_m: float = 0.6
    c_max: float = 1.0
    alpha: float = 0.8
    p: float = 0.1
    diameter_bound: int = 8
    cost_threshold: float = 0.0
    budget_margin: float = 0.0
    budget: float = math.inf

    def __post_init__(self) -> None:
        for f in fields(self):  # numpy scalars (np.int64(3), np.float64(0.5)) as Python numbers
            value = getattr(self, f.name)
            if isinstance(value, np.generic) and isinstance(value.item(), int | float):
                object.__setattr__(self, f.name, value.item())
        bound: Any = self.diameter_bound
        if isinstance(bound, float) and bound.is_integer():  # 3.0 is the hop count 3
            object.__setattr__(self, "diameter_bound", int(bound))

    def validate(self) -> None:
        """Raise :class:`InvalidProblemError` for a parameter out of its range."""
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InvalidProblemError(f"parameters.{f.name}", "must be a number")
            if isinstance(value, int):  # exact (math.isnan overflows past 1e308)
                if f.name != "diameter_bound" and abs(value) > sys.float_info.max:
                    raise InvalidProblemError(f"parameters.{f.name}", "must be a finite number")
                continue
            if math.isnan(value) or (math.isinf(value) and f.name != "budget"):
                raise InvalidProblemError(f"parameters.{f.name}", "must be a finite number")
        _check_range(
            "communication_radius",
            self.communication_radius,
            low=0.0,
            high=MAX_LENGTH,
            open_low=True,
        )
        _check_range("rho_m", self.rho_m, low=0.0, high=1.0, open_low=True, open_high=True)
        _check_range("c_max", self.c_max, low=0.0, open_low=True)
        _check_range("alpha", self.alpha, low=0.0, high=1.0, open_low=True, open_high=True)
        _check_range("p", self.p, low=0.0, high=1.0)
        if int(self.diameter_bound) != self.diameter_bound or self.diameter_bound < 1:
            raise InvalidProblemError("parameters.diameter_bound", "must be an integer >= 1")
        _check_range("cost_threshold", self.cost_threshold, low=0.0)
        _check_range("budget_margin", self.budget_margin, low=0.0)
        _check_range("budget", self.budget, low=0.0)
        largest = self.max_link_cost
        if not (sys.float_info.min <= largest <= MAX_LINK_COST):
            raise InvalidProblemError(
                "parameters.c_max",
                f"c_max * communication_radius * (1 - rho_m), the largest link cost, must be a"
                f" positive number at most {MAX_LINK_COST:g}; it is {largest!r} (c_max"
                f" {self.c_max!r},"
                f" communication_radius {self.communication_radius!r}, rho_m {self.rho_m!r})",
            )

    @property
    def max_link_cost(self) -> float:
        """``c_max R (1 - rho_m)``: the estimated cost of a link certain to be stretched.

        Every estimated cost lies in ``[0, max_link_cost]``; the exact methods solve on costs
        in this unit (their solvers' tolerances are absolute).

        >>> Parameters(communication_radius=2.0, rho_m=0.5, c_max=3.0).max_link_cost
        3.0
        """
        return self.c_max * self.communication_radius * (1.0 - self.rho_m)


def _check_range(
    name: str,
    value: float,
    low: float | None = None,
    high: float | None = None,
    open_low: bool = False,
    open_high: bool = False,
) -> None:
    bad_low = low is not None and (value <= low if open_low else value < low)
    bad_high = high is not None and (value >= high if open_high else value > high)
    if bad_low or bad_high:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        interval = (
            f"{'(' if open_low else '['}{lo}, {hi}{')' if open_high or high is None else ']'}"
        )
        raise InvalidProblemError(f"parameters.{name}", f"must lie in {interval}, got {value!r}")
