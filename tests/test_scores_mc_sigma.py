"""Scores against plain Monte Carlo with a per-value tolerance of k standard errors.

A Monte Carlo estimate from N independent pairs of points has standard error
``sigma = sqrt(p (1 - p) / N)``; a fixed absolute tolerance is many sigmas for values near
0 or 1 and lets a bias through there. Here each value gets ``K * sigma`` plus the method's
own documented error:

* pairs of balls: the closed forms are exact (3-D up to rounding, 2-D quadrature <= 1e-8),
  so the tolerance is ``K * sigma`` (plus ``3 / N`` for the skewed binomial of a value with
  only a few expected counts);
* intersections of balls: the line-smoothed QMC estimate has an error of its own, stated as
  an RMSE of about 8e-4 at 512 samples per region; it is run here with 2**14 samples, and
  the stated 8e-4 is added to ``K * sigma``.

The Monte Carlo references are written here (rejection sampling, no code under test), with
fixed seeds.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray

from solvers.examples import random_problem
from solvers.geometry import Region, pack_regions
from solvers.scores import distance_cdf, link_scores
from solvers.scores.intersections import smoothed_distance_cdf
from solvers.scores.sampling import sample_regions

Arr = NDArray[np.float64]

K = 4.5  # standard errors per value: ~7e-6 two-sided for one normal value
SMOOTHED_ERROR = 8e-4  # the documented RMSE of the smoothed estimate (at 512 samples)
R, RHO, ALPHA, C_MAX = 1.0, 0.6, 0.8, 1.0


def sample_region(region: Region, n: int, rng: np.random.Generator) -> Arr:
    """Uniform points of an intersection of balls by rejection from its smallest ball."""
    k = int(np.argmin(region.radii))
    c, r = region.centres[k], float(region.radii[k])
    if r == 0.0:
        return np.repeat(c[None], n, axis=0)
    others = np.delete(np.arange(len(region.radii)), k)
    out: list[Arr] = []
    got, rate = 0, 1.0
    while got < n:
        m = int(1.1 * (n - got) / rate) + 64
        x = rng.normal(size=(m, region.dim))
        x *= r * rng.random((m, 1)) ** (1.0 / region.dim) / np.linalg.norm(x, axis=1)[:, None]
        x += c
        for o in others:
            x = x[np.sum((x - region.centres[o]) ** 2, axis=1) <= region.radii[o] ** 2]
        rate = max(len(x) / m, 1e-3)
        out.append(x)
        got += len(x)
    return np.concatenate(out)[:n]


def mc_cdf(a: Region, b: Region, radii: Arr, n: int, rng: np.random.Generator) -> Arr:
    d = np.linalg.norm(sample_region(a, n, rng) - sample_region(b, n, rng), axis=1)
    return np.mean(d[:, None] <= radii[None, :], axis=0)


def sigma(p: Arr, n: float | Arr) -> Arr:
    return np.sqrt(np.clip(p, 0.0, 1.0) * (1.0 - np.clip(p, 0.0, 1.0)) / n)


def ball_pairs(dim: int, count: int) -> tuple[list[Region], NDArray[np.int64]]:
    problem, _ = random_problem(40, seed=11, dim=dim)
    idx = problem.indexed()
    pairs = np.concatenate([idx.links, idx.candidate_links])[:count]
    return list(problem.regions), pairs


@pytest.mark.parametrize("dim", [3, 2])
def test_ball_scores_are_within_k_sigma_of_monte_carlo(dim: int) -> None:
    n = 1 << 19
    regions, pairs = ball_pairs(dim, 12)
    packed = pack_regions(regions)
    radii = np.array([RHO * R, ALPHA * R, R])
    exact_f = distance_cdf(packed, pairs, radii)
    scores = link_scores(packed, pairs, R, RHO, ALPHA, C_MAX)
    rng = np.random.default_rng(dim)
    mc_f = np.array([mc_cdf(regions[i], regions[j], radii, n, rng) for i, j in pairs])
    floor = 3.0 / n + 1e-8
    # the distribution F itself, at rho R, alpha R and R
    tol = K * sigma(exact_f, n) + floor
    assert np.all(np.abs(exact_f - mc_f) <= tol), np.max(np.abs(exact_f - mc_f) / tol)
    # confidence P<(rho_m) = F(rho R): binomial over all N pairs of points
    conf_tol = K * sigma(scores.confidence_score, n) + floor
    assert np.all(np.abs(scores.confidence_score - mc_f[:, 0]) <= conf_tol)
    # risks 1 - F(x R) / F(R): binomial over the N F(R) pairs within R; checked where those
    # are many enough for the normal approximation
    within = n * exact_f[:, 2]
    enough = within >= 1000
    assert enough.sum() >= len(pairs) // 2
    for risk, col in ((scores.risk_score, 0), (scores.risk_score_alpha, 1)):
        mc_risk = 1.0 - mc_f[enough, col] / mc_f[enough, 2]
        risk_tol = K * sigma(risk[enough], within[enough]) + 3.0 / within[enough] + 1e-8
        assert np.all(np.abs(risk[enough] - mc_risk) <= risk_tol), np.max(
            np.abs(risk[enough] - mc_risk) / risk_tol
        )


def _lens(c1: list[float], r1: float, c2: list[float], r2: float) -> Region:
    return Region(np.array([c1, c2], dtype=float), np.array([r1, r2]))


INTERSECTIONS = [
    _lens([0, 0, 0], 0.35, [0.3, 0.1, 0], 0.25),
    _lens([0.7, 0.2, 0.1], 0.3, [0.9, -0.1, 0.2], 0.3),
    Region(np.array([[0, 0, 0], [0.3, 0, 0], [0.15, 0.25, 0]], float), np.full(3, 0.3)),
    Region(
        np.array([[0.9, 0, 0], [1.1, 0.2, 0], [1.0, 0.0, 0.25]], float),
        np.array([0.28, 0.3, 0.32]),
    ),
    Region.ball([0.4, 0.9, 0.0], 0.0),
    Region.ball([0.2, -0.5, 0.3], 0.2),
]
INTERSECTION_PAIRS = [(0, 1), (0, 2), (2, 3), (1, 3), (4, 0), (4, 3), (5, 2), (5, 1)]
INTERSECTION_RADII = np.array([0.2, 0.45, 0.6, 0.8, 1.0, 1.3])


def test_smoothed_intersection_cdf_is_within_k_sigma_plus_its_error_of_monte_carlo() -> None:
    n = 400_000
    packed = pack_regions(INTERSECTIONS)
    pairs = np.array(INTERSECTION_PAIRS)
    est = smoothed_distance_cdf(
        packed, pairs, INTERSECTION_RADII, sample_regions(packed, 1 << 14, seed=3)
    )
    rng = np.random.default_rng(0)
    points = [sample_region(region, n, rng) for region in INTERSECTIONS]
    for row, (i, j) in enumerate(INTERSECTION_PAIRS):
        d = np.linalg.norm(points[i] - points[j], axis=1)
        ref = np.mean(d[:, None] <= INTERSECTION_RADII[None, :], axis=0)
        tol = K * sigma(est[row], n) + SMOOTHED_ERROR
        assert np.all(np.abs(est[row] - ref) <= tol), (i, j, np.abs(est[row] - ref) / tol)
