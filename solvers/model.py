"""The cost model and the disturbance error bound.

Two pieces of the problem formulation live here. The first is the distance-based cost of
a maintained link (eq. "cost distance"): free up to ``rho_m R``, linear in the excess
length up to ``R``, infinite once the link has broken. The second is the error bound of
Theorem 1, in the form its proof arrives at and the rest of the paper uses,

``eps(dt) = sqrt(2 (1 - exp(-(lambda - 1/2) dt)) / (2 lambda - 1)) * d_M``,

which bounds how far a disturbed closed-loop trajectory can drift from its nominal one
``dt`` seconds after both started at the same state (the statement of the theorem prints a
different expression; see ``paper/READING.md``).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidProblemError

__all__ = ["error_bound", "link_cost", "total_cost"]

FloatArray = NDArray[np.float64]


def _positive(field: str, value: float) -> float:
    x = float(value)
    if not math.isfinite(x) or x <= 0.0:
        raise InvalidProblemError(field, f"must be a finite number > 0, got {value!r}")
    return x


def _check_cost_parameters(R: float, rho_m: float, c_max: float) -> tuple[float, float, float]:
    radius = _positive("R", R)
    rho = float(rho_m)
    if not (0.0 < rho < 1.0):
        raise InvalidProblemError("rho_m", f"must lie in the open interval (0, 1), got {rho_m!r}")
    return radius, rho, _positive("c_max", c_max)


def link_cost(distance: ArrayLike, R: float, rho_m: float, c_max: float) -> FloatArray:
    """Cost of maintaining links of the given lengths (eq. "cost distance"), vectorised.

    ``0`` when ``d <= rho_m R``, ``c_max (d - rho_m R)`` when ``rho_m R <= d <= R`` and
    ``+inf`` when ``d > R`` (the link has broken). The two formulas agree at ``rho_m R``.

    Parameters
    ----------
    distance : array_like
        Link lengths, finite and non-negative.
    R : float
        Communication radius, ``> 0``.
    rho_m : float
        Free fraction of the radius, in ``(0, 1)``.
    c_max : float
        Slope of the cost beyond ``rho_m R``, ``> 0``.

    Returns
    -------
    ndarray
        Costs, same shape as ``distance`` (a 0-d array for a scalar).

    Examples
    --------
    >>> link_cost([0.2, 0.75, 1.0, 1.5], R=1.0, rho_m=0.5, c_max=2.0).tolist()
    [0.0, 0.5, 1.0, inf]
    """
    radius, rho, slope = _check_cost_parameters(R, rho_m, c_max)
    d = np.asarray(distance, dtype=np.float64)
    if not np.all(np.isfinite(d)):
        raise InvalidProblemError("distance", "must be finite numbers")
    if np.any(d < 0.0):
        raise InvalidProblemError("distance", "must be non-negative")
    cost = slope * np.maximum(d - rho * radius, 0.0)
    return np.where(d > radius, np.inf, cost)


def total_cost(
    distances_of_links: ArrayLike, connected: bool, R: float, rho_m: float, c_max: float
) -> float:
    """Total maintenance cost of a base graph: the sum of its link costs.

    Non-links cost nothing, so only the lengths of the maintained links are passed. A
    disconnected graph costs ``+inf`` whatever its links cost (the indicator term of the
    paper's total cost), and so does a graph with a broken link.

    Examples
    --------
    >>> total_cost([0.2, 0.75], connected=True, R=1.0, rho_m=0.5, c_max=2.0)
    0.5
    >>> total_cost([0.2, 0.75], connected=False, R=1.0, rho_m=0.5, c_max=2.0)
    inf
    """
    costs = link_cost(distances_of_links, R, rho_m, c_max)
    if not connected:
        return math.inf
    return float(np.sum(costs))


def error_bound(dt: ArrayLike, gain: float, disturbance_bound: float) -> FloatArray:
    """The bound ``eps(dt)`` of Theorem 1 (the proof's form), vectorised over ``dt``.

    ``eps(dt) = sqrt(2 (1 - exp(-(gain - 1/2) dt)) / (2 gain - 1)) * d_M``. It is 0 at
    ``dt = 0``, increases with ``dt`` and tends to ``d_M sqrt(2 / (2 gain - 1))``.

    Parameters
    ----------
    dt : array_like
        Elapsed times since the common initial state, finite and ``>= 0``.
    gain : float
        The contraction rate ``lambda`` of Assumption 1, ``> 1/2``.
    disturbance_bound : float
        ``d_M >= 0``, the uniform bound on the disturbance norm.

    Examples
    --------
    >>> round(float(error_bound(1.0, gain=1.0, disturbance_bound=1.0)), 6)
    0.887096
    >>> float(error_bound(0.0, gain=1.0, disturbance_bound=1.0))
    0.0
    """
    lam = float(gain)
    if not math.isfinite(lam) or lam <= 0.5:
        raise InvalidProblemError("gain", f"lambda must be a finite number > 1/2, got {gain!r}")
    d_m = float(disturbance_bound)
    if not math.isfinite(d_m) or d_m < 0.0:
        raise InvalidProblemError(
            "disturbance_bound", f"d_M must be a finite number >= 0, got {disturbance_bound!r}"
        )
    t = np.asarray(dt, dtype=np.float64)
    if not np.all(np.isfinite(t)):
        raise InvalidProblemError("dt", "must be finite numbers")
    if np.any(t < 0.0):
        raise InvalidProblemError("dt", "must be non-negative")
    rate = lam - 0.5
    # -expm1(-x) = 1 - exp(-x) without cancellation for small rate * dt. A product beyond
    # the float range is -inf, whose expm1 is the limit -1: right, so no overflow warning.
    with np.errstate(over="ignore"):
        return np.sqrt(-np.expm1(-rate * t) / rate) * d_m
