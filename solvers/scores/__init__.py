"""Risk and confidence scores of links, and the estimated link cost.

For a pair of regions (P_i, P_j) the distance set is ``D_ij = {|a - b| : a in P_i, b in P_j}``.
Two readings of the paper's "measure" are offered:

``"uniform"`` (default)
    a and b uniform and independent in their regions; the measure is probability. This is
    what the paper's Monte Carlo evaluation computes, so it reproduces the paper. With
    ``F(r) = P(|a - b| <= r)``: ``P<(rho) = F(rho R)`` and ``P>(x) = 1 - F(x R) / F(R)``.
``"interval"``
    the measure is length on ``[d_min, d_max]``.

Conventions for degenerate sets: when no distance ``<= R`` is possible (``F(R) = 0``, or
``d_min >= R``) the link is certainly stretched beyond range and gets the maximal risk 1;
a zero-length distance interval (two point regions) uses the indicator of the distance.

Methods: ``"exact"`` uses the closed forms for pairs of balls and, for pairs involving an
intersection of balls, a line-smoothed quasi-Monte Carlo estimator over exact uniform samples
(512 samples per region by default: measured RMSE 8e-4 on the estimator's regions; on an
intersection of three balls a reviewer measured a standard deviation of 2.3e-3 over 20 seeds,
worst error 4.8e-3, and about 1e-3 with 4096 samples: raise ``score_samples`` where a
confidence near the addition threshold ``1 - p`` matters).
``"montecarlo"`` is the paper's plain Monte Carlo (``samples`` i.i.d. pairs per link), kept
as a reference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidProblemError
from ..geometry import TOUCH_TOL, PackedRegions
from .balls import ball_distance_cdf, ball_distance_interval
from .bounds import distance_bounds
from .intersections import smoothed_distance_cdf
from .montecarlo import montecarlo_distance_cdf
from .planning import KIND_POINT, plan_regions
from .sampling import sample_regions

__all__ = [
    "READINGS",
    "SCORE_METHODS",
    "LinkScores",
    "distance_cdf",
    "distance_interval",
    "estimated_link_cost",
    "link_scores",
]

READINGS = ("uniform", "interval")
SCORE_METHODS = ("exact", "montecarlo")

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class LinkScores:
    """Scores of a set of pairs, all arrays of shape (m,).

    Attributes
    ----------
    risk_score : P>(rho_m), the probability-like share of distances in (rho_m R, R].
    risk_score_alpha : P>(alpha), the paper's risk score at its own threshold.
    confidence_score : P<(rho_m), the share of distances below rho_m R.
    estimated_cost : c_max R (1 - rho_m) P>(rho_m).
    """

    risk_score: FloatArray
    risk_score_alpha: FloatArray
    confidence_score: FloatArray
    estimated_cost: FloatArray


def estimated_link_cost(
    risk_score: FloatArray, communication_radius: float, rho_m: float, c_max: float
) -> FloatArray:
    """Estimated upper bound on a link's cost, ``c_max R (1 - rho_m) P>(rho_m)``.

    A link costs ``c_max (d - rho_m R)`` when its length ``d`` exceeds ``rho_m R``, at most
    ``c_max R (1 - rho_m)`` while it lasts (``d <= R``); the risk score weighs that largest
    cost by how likely the link is to be stretched.

    Parameters
    ----------
    risk_score : array_like of float
        ``P>(rho_m)`` of every link, in [0, 1].
    communication_radius : float
        R.
    rho_m : float
        Fraction of R above which a link costs.
    c_max : float
        Cost slope of a stretched link.

    Returns
    -------
    ndarray of float
        The estimated costs, in ``[0, c_max R (1 - rho_m)]``.

    Examples
    --------
    Two balls of radius 0.25 whose centres are 0.8 apart, R = 1, rho_m = 0.5: under the
    interval reading the distances fill ``[0.3, 1.3]``, of which ``[0.5, 1]`` is the
    stretched share of those within R, ``P>(rho_m) = 0.5 / 0.7``:

    >>> from solvers.geometry import Region, pack_regions
    >>> regs = pack_regions([Region.ball([0, 0, 0], 0.25), Region.ball([0.8, 0, 0], 0.25)])
    >>> round(float(estimated_link_cost(0.5 / 0.7, 1.0, rho_m=0.5, c_max=1.0)), 4)
    0.3571
    >>> s = link_scores(regs, np.array([[0, 1]]), 1.0, rho_m=0.5, alpha=0.8, c_max=1.0,
    ...                 reading="interval")
    >>> round(float(s.risk_score[0]), 4), round(float(s.estimated_cost[0]), 4)
    (0.7143, 0.3571)

    A link certain to be stretched costs the most, ``c_max R (1 - rho_m)``:

    >>> estimated_link_cost(np.array([0.0, 1.0]), 10.0, rho_m=0.6, c_max=0.01).round(6).tolist()
    [0.0, 0.04]
    """
    return c_max * communication_radius * (1.0 - rho_m) * np.asarray(risk_score, dtype=float)


def _pair_geometry(regions: PackedRegions, pairs: IntArray) -> tuple[FloatArray, ...]:
    ci = regions.centres[pairs[:, 0], 0]
    cj = regions.centres[pairs[:, 1], 0]
    delta = np.linalg.norm(ci - cj, axis=-1)
    return delta, regions.radii[pairs[:, 0], 0], regions.radii[pairs[:, 1], 0]


def _subset(regions: PackedRegions, nodes: IntArray) -> PackedRegions:
    k = int(regions.n_balls[nodes].max())
    return PackedRegions(
        regions.centres[nodes, :k], regions.radii[nodes, :k], regions.n_balls[nodes]
    )


def distance_cdf(
    regions: PackedRegions,
    pairs: IntArray,
    radii: FloatArray,
    method: str = "exact",
    samples: int = 512,
    seed: int = 0,
) -> FloatArray:
    """``F_ij(r) = P(|a - b| <= r)`` for every pair and every radius, shape (m, q).

    Parameters
    ----------
    regions : PackedRegions
    pairs : int array (m, 2)
        Region indices of each pair.
    radii : float array (q,)
    method : {"exact", "montecarlo"}
    samples : int
        Samples per region (exact method, intersections only) or per pair (Monte Carlo).
    seed : int
        Seed of the (quasi-)random samples; same seed, same answer.

    Examples
    --------
    >>> from solvers.geometry import Region, pack_regions
    >>> regs = pack_regions([Region.ball([0, 0, 0], 0.0), Region.ball([1, 0, 0], 0.0)])
    >>> distance_cdf(regs, np.array([[0, 1]]), np.array([0.5, 1.5])).tolist()
    [[0.0, 1.0]]
    """
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    radii = np.asarray(radii, dtype=np.float64).reshape(-1)
    out = np.empty((len(pairs), len(radii)))
    if len(pairs) == 0:
        return out
    if method == "montecarlo":
        return montecarlo_distance_cdf(regions, pairs, radii, n_samples=samples, seed=seed)
    if method != "exact":
        raise InvalidProblemError("score_method", f"must be one of {SCORE_METHODS}, got {method!r}")
    both_balls = (regions.n_balls[pairs[:, 0]] == 1) & (regions.n_balls[pairs[:, 1]] == 1)
    if both_balls.any():
        delta, a, b = _pair_geometry(regions, pairs[both_balls])
        r = np.broadcast_to(radii, (len(delta), len(radii)))
        out[both_balls] = ball_distance_cdf(delta, a, b, r, dim=regions.dim)
    rest = ~both_balls
    if rest.any():
        # Sample only the regions that take part in a non-ball pair.
        used, local = np.unique(pairs[rest], return_inverse=True)
        sub = _subset(regions, used)
        pts = sample_regions(sub, samples, seed=seed, qmc=True)
        out[rest] = smoothed_distance_cdf(sub, local.reshape(-1, 2), radii, pts)
    return out


def distance_interval(regions: PackedRegions, pairs: IntArray) -> tuple[FloatArray, FloatArray]:
    """``(d_min, d_max)`` of the distance set of every pair.

    Exact for two balls; for pairs involving an intersection of balls, ``d_min`` is
    certified within a small gap and ``d_max`` is the best of a multi-start search (a lower
    bound of the true maximum), see :func:`~solvers.scores.bounds.distance_bounds`.

    Parameters
    ----------
    regions : PackedRegions
    pairs : int array (m, 2)
        Region indices of each pair.

    Returns
    -------
    d_min, d_max : float arrays (m,)
        Smallest and largest distance between a point of one region and a point of the
        other.

    Examples
    --------
    For balls ``B(c_i, a)`` and ``B(c_j, b)`` with ``delta = |c_i - c_j|``:
    ``d_min = max(0, delta - a - b)`` and ``d_max = delta + a + b``, also when they overlap.

    >>> from solvers.geometry import Region, pack_regions
    >>> regs = pack_regions([Region.ball([0, 0, 0], 0.25), Region.ball([0.8, 0, 0], 0.25),
    ...                      Region.ball([0.1, 0, 0], 0.5)])
    >>> d_min, d_max = distance_interval(regs, np.array([[0, 1], [0, 2]]))
    >>> d_min.round(6).tolist(), d_max.round(6).tolist()
    ([0.3, 0.0], [1.3, 0.85])
    """
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    d_min = np.empty(len(pairs))
    d_max = np.empty(len(pairs))
    both_balls = (regions.n_balls[pairs[:, 0]] == 1) & (regions.n_balls[pairs[:, 1]] == 1)
    if both_balls.any():
        d_min[both_balls], d_max[both_balls] = ball_distance_interval(
            *_pair_geometry(regions, pairs[both_balls])
        )
    rest = ~both_balls
    if rest.any():
        lo, hi, _ = distance_bounds(regions, pairs[rest])
        d_min[rest], d_max[rest] = lo, hi
    return d_min, d_max


def _interval_scores(
    d_min: FloatArray, d_max: FloatArray, R: float, thresholds: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Interval reading: (P>(x) for each threshold x (m, t), P<(x) (m, t))."""
    lo, hi = d_min[:, None], d_max[:, None]
    x = thresholds[None, :] * R
    top = np.minimum(R, hi)
    span = top - lo
    point = hi - lo <= 1e-15
    with np.errstate(divide="ignore", invalid="ignore"):
        greater = np.clip(top - np.maximum(x, lo), 0.0, None) / span
        length = hi - lo
        less = np.clip(x - lo, 0.0, length) / length
    greater = np.where(point, (lo > x).astype(float), greater)
    less = np.where(point, (lo < x).astype(float), less)
    beyond = lo >= R
    greater = np.where(beyond, 1.0, greater)
    return np.clip(greater, 0.0, 1.0), np.clip(less, 0.0, 1.0)


def link_scores(
    regions: PackedRegions,
    pairs: IntArray,
    communication_radius: float,
    rho_m: float,
    alpha: float,
    c_max: float,
    reading: str = "uniform",
    method: str = "exact",
    samples: int = 512,
    seed: int = 0,
) -> LinkScores:
    """Risk score, confidence score and estimated cost of every pair, vectorised.

    Examples
    --------
    >>> from solvers.geometry import Region, pack_regions
    >>> regs = pack_regions([Region.ball([0, 0, 0], 0.25), Region.ball([0.8, 0, 0], 0.25)])
    >>> s = link_scores(regs, np.array([[0, 1]]), 1.0, rho_m=0.5, alpha=0.8, c_max=1.0)
    >>> round(float(s.risk_score_alpha[0]), 3), round(float(s.confidence_score[0]), 3)
    (0.508, 0.015)
    """
    pairs = _checked_pairs(pairs, len(regions.n_balls))
    reach = _in_range("communication_radius", communication_radius, 0.0, math.inf)
    _in_range("rho_m", rho_m, 0.0, 1.0)
    _in_range("alpha", alpha, 0.0, 1.0)
    _in_range("c_max", c_max, 0.0, math.inf)
    if reading not in READINGS:
        raise InvalidProblemError("reading", f"must be one of {READINGS}, got {reading!r}")
    if method not in SCORE_METHODS:
        raise InvalidProblemError("method", f"must be one of {SCORE_METHODS}, got {method!r}")
    if reading == "interval" and method != "exact":
        raise InvalidProblemError(
            "method", "the interval reading is computed from d_min and d_max, without samples"
        )
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer) or samples < 1:
        raise InvalidProblemError("samples", f"must be an integer >= 1, got {samples!r}")
    # Scores depend on distances relative to R only: compute them in units of R about a
    # local origin, so that the kernels' tolerances (set for lengths of order one) hold in
    # any length unit and far from the origin. Costs are in the caller's units below.
    risk, risk_alpha, confidence = (np.empty(len(pairs)) for _ in range(3))
    for members, local, unit_regions in _frames(regions, pairs, reach):
        got = _unit_scores(unit_regions, local, rho_m, alpha, reading, method, samples, seed)
        risk[members], risk_alpha[members], confidence[members] = got
    risk = np.clip(risk, 0.0, 1.0)
    return LinkScores(
        risk_score=risk,
        risk_score_alpha=np.clip(risk_alpha, 0.0, 1.0),
        confidence_score=np.clip(confidence, 0.0, 1.0),
        estimated_cost=estimated_link_cost(risk, reach, rho_m, c_max),
    )


def _in_range(field: str, value: float, low: float, high: float) -> float:
    """``value`` as a float strictly between ``low`` and ``high`` (finite), else an error."""
    x = float(value)
    if not (math.isfinite(x) and low < x < high):
        where = f"> {low:g}" if math.isinf(high) else f"in the open interval ({low:g}, {high:g})"
        raise InvalidProblemError(field, f"must be a finite number {where}, got {value!r}")
    return x


def _checked_pairs(pairs: ArrayLike, n: int) -> IntArray:
    """``pairs`` as an (m, 2) array of indices of two different regions out of ``n``."""
    raw = np.asarray(pairs)
    if raw.size and (raw.dtype.kind not in "iu" or raw.ndim != 2 or raw.shape[1] != 2):
        raise InvalidProblemError(
            "pairs", f"must be an (m, 2) array of integers, got {raw.dtype} {raw.shape}"
        )
    out = raw.astype(np.int64).reshape(-1, 2)
    bad = np.flatnonzero((out < 0).any(axis=1) | (out >= n).any(axis=1) | (out[:, 0] == out[:, 1]))
    if len(bad):
        k = int(bad[0])
        raise InvalidProblemError(
            f"pairs[{k}]",
            f"must join two different regions (indices 0 to {n - 1}), got {out[k].tolist()}",
        )
    return out


def _unit_scores(
    regions: PackedRegions,
    pairs: IntArray,
    rho_m: float,
    alpha: float,
    reading: str,
    method: str,
    samples: int,
    seed: int,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(risk, risk at alpha, confidence) of ``pairs`` of regions given in units of R."""
    if reading == "uniform":
        F = distance_cdf(regions, pairs, np.array([rho_m, alpha, 1.0]), method, samples, seed)
        f_rho, f_alpha, f_R = F[:, 0], F[:, 1], F[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            risk = np.where(f_R > 0, 1.0 - f_rho / f_R, 1.0)
            risk_alpha = np.where(f_R > 0, 1.0 - f_alpha / f_R, 1.0)
        return risk, risk_alpha, _strict_for_points(f_rho, regions, pairs, rho_m)
    d_min, d_max = distance_interval(regions, pairs)
    greater, less = _interval_scores(d_min, d_max, 1.0, np.array([rho_m, alpha]))
    return greater[:, 0], greater[:, 1], less[:, 0]


def _strict_for_points(
    f_rho: FloatArray, regions: PackedRegions, pairs: IntArray, limit: float
) -> FloatArray:
    """P(D < limit) from F(limit) = P(D <= limit): they differ only for two point regions.

    The confidence score is strict (the link is shorter than rho_m R); for two points the
    distance is an atom, and at exactly rho_m R the link is not shorter. A point region is
    a ball of radius 0 or balls that meet in a single point (which the sampler reads as
    that point): written either way, the same point scores the same.
    """
    point = regions.radii.max(axis=1) == 0.0
    where = regions.centres[:, 0].copy()
    # Only balls that touch from outside make a point: plan just those regions (planning
    # every region cost 1-7% of a scoring on the estimator's regions)
    touching = np.flatnonzero(_two_balls_touch(regions) & ~point)
    if len(touching):
        sub = PackedRegions(
            regions.centres[touching], regions.radii[touching], regions.n_balls[touching]
        )
        plan = plan_regions(sub)
        is_point = plan.kind == KIND_POINT
        point[touching[is_point]] = True
        where[touching[is_point]] = plan.point[is_point]
    both = point[pairs[:, 0]] & point[pairs[:, 1]]
    if not both.any():
        return f_rho
    gap = where[pairs[both, 0]] - where[pairs[both, 1]]
    out = f_rho.copy()
    out[both] = (np.linalg.norm(gap, axis=1) < limit).astype(np.float64)
    return out


def _two_balls_touch(regions: PackedRegions) -> NDArray[np.bool_]:
    """Which regions have two balls that meet only at their surfaces (to ``TOUCH_TOL``)."""
    c, r = regions.centres, regions.radii
    k = np.arange(c.shape[1])
    real = k[None, :] < regions.n_balls[:, None]
    pair = real[:, :, None] & real[:, None, :] & (k[:, None] < k[None, :])
    d = np.linalg.norm(c[:, :, None, :] - c[:, None, :, :], axis=-1)
    sums = r[:, :, None] + r[:, None, :]
    return np.any(pair & (sums - d <= TOUCH_TOL * (1.0 + sums)), axis=(1, 2))


#: Largest distance from its frame's origin, in units of R, at which a region is scored:
#: coordinates stay within about 1e-10 R of the input's (double precision: 1e6 x 1e-16).
_FRAME_REACH = 1e6


def _frames(
    regions: PackedRegions, pairs: IntArray, reach: float
) -> list[tuple[IntArray, IntArray, PackedRegions]]:
    """The pairs split into frames: (rows of ``pairs``, their local pairs, their regions).

    Each frame's regions are moved to an origin near them and scaled by ``1 / reach``. One
    frame about the team's centroid when every region lies within :data:`_FRAME_REACH`
    of it (a connected team of any usual size). Otherwise a far robot would put the
    centroid far from the others, and subtracting it rounded away their distances (a
    reviewer's team: one robot 1e17 R away scored a link of 0.8 R as of length 0, with
    confidence 1): the pairs are then grouped by the cell of size ``_FRAME_REACH`` that
    holds their first region's first centre, each group about its own origin.
    """
    if regions.centres.size == 0 or len(pairs) == 0:
        return [(np.arange(len(pairs)), pairs, regions)]
    origin = regions.centres.reshape(-1, regions.dim).mean(axis=0)
    first = regions.centres[:, 0] / reach  # (n, dim): a point of (or near) each region
    if np.abs(first - origin / reach).max() <= _FRAME_REACH:
        moved = (regions.centres - origin) / reach
        return [(np.arange(len(pairs)), pairs, _scaled(regions, moved, reach))]
    cells = np.floor(first[pairs[:, 0]] / _FRAME_REACH)
    _, group = np.unique(cells, axis=0, return_inverse=True)
    frames = []
    for g in range(int(group.max()) + 1):
        members = np.flatnonzero(group.reshape(-1) == g)
        used, local = np.unique(pairs[members], return_inverse=True)
        sub = PackedRegions(regions.centres[used], regions.radii[used], regions.n_balls[used])
        here = regions.centres[pairs[members, 0], 0].mean(axis=0)
        moved = (sub.centres - here) / reach
        frames.append((members, local.reshape(-1, 2), _scaled(sub, moved, reach)))
    return frames


def _scaled(regions: PackedRegions, centres: FloatArray, reach: float) -> PackedRegions:
    return PackedRegions(centres, regions.radii / reach, regions.n_balls)
