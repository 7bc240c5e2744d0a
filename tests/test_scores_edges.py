"""Link scores and graph kernels at their edges: what a mutation run found unpinned.

A mutation run over the scores and the graph layer (66 mutants, 15 survived, 4 of them real
gaps) showed that 2-D disks sampled non-uniformly, a seed ignored for intersections, Monte
Carlo counting D < r instead of D <= r, and the empty graph's diameter all passed the suite.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from solvers.geometry import Region, pack_regions
from solvers.graph import diameter, hop_distances
from solvers.scores import distance_cdf, link_scores
from solvers.scores.balls import ball_distance_cdf
from solvers.scores.montecarlo import montecarlo_distance_cdf
from solvers.scores.sampling import sample_regions


def _lens_and_ball() -> Any:
    lens = Region([[0.0, 0.0, 0.0], [0.6, 0.0, 0.0]], [0.5, 0.5])
    return pack_regions([lens, Region.ball([1.2, 0.3, 0.0], 0.3)])


def test_exact_method_uses_its_seed_for_intersections() -> None:
    """The seed is documented as the seed of the quasi-random samples; two seeds are two
    independent randomised-QMC estimates of the same F (RMSE ~1e-3 at 512 samples), so they
    differ but stay close."""
    regs, pairs, radii = _lens_and_ball(), np.array([[0, 1]]), np.array([0.6, 0.9, 1.2])
    f0 = distance_cdf(regs, pairs, radii, seed=0)
    f0_again = distance_cdf(regs, pairs, radii, seed=0)
    f1 = distance_cdf(regs, pairs, radii, seed=1)
    np.testing.assert_array_equal(f0, f0_again)
    assert not np.array_equal(f0, f1)
    np.testing.assert_allclose(f0, f1, atol=2e-2)


def test_montecarlo_counts_a_distance_equal_to_r() -> None:
    """F(r) = P(D <= r); for two points 1 apart the
    distance is an atom at 1, so F(1) = 1 as in the exact method. Through link_scores: two
    points exactly alpha R apart are not beyond alpha R, so P>(alpha) = 0 under both
    methods (the mutant's Monte Carlo gives 1)."""
    regs = pack_regions([Region.ball([0.0, 0.0, 0.0], 0.0), Region.ball([1.0, 0.0, 0.0], 0.0)])
    pairs = np.array([[0, 1]])
    r = np.array([1.0])
    assert montecarlo_distance_cdf(regs, pairs, r, n_samples=16).tolist() == [[1.0]]
    assert distance_cdf(regs, pairs, r).tolist() == [[1.0]]
    regs = pack_regions([Region.ball([0.0, 0.0, 0.0], 0.0), Region.ball([0.8, 0.0, 0.0], 0.0)])
    for method in ("exact", "montecarlo"):
        s = link_scores(
            regs, pairs, 1.0, rho_m=0.5, alpha=0.8, c_max=1.0, method=method, samples=16
        )
        assert s.risk_score_alpha.tolist() == [0.0], method
        assert s.risk_score.tolist() == [1.0], method


def test_disk_samples_are_uniform_in_area() -> None:
    """Uniform in a disk of radius a, P(|X - c| <= a / 2) = 1/4 and E|X - c|^2 = a^2 / 2.
    With 2^14 i.i.d. points the standard errors are 3.4e-3 and 2.3e-3 (a = 1); tolerance
    5 sigma. Also Monte Carlo F of two disks against the closed form (ball_distance_cdf,
    dim=2), 2e4 pairs, 5 sigma."""
    regs = pack_regions([Region.ball([0.3, -0.2], 1.0), Region.ball([1.5, 0.0], 0.5)])
    for qmc in (False, True):
        x = sample_regions(regs, 1 << 14, seed=3, qmc=qmc)[0] - np.array([0.3, -0.2])
        r2 = (x * x).sum(axis=1)
        assert abs(np.mean(r2 <= 0.25) - 0.25) < 0.017, qmc
        assert abs(r2.mean() - 0.5) < 0.012, qmc
    radii = np.array([0.6, 1.0, 1.4, 2.0])
    mc = montecarlo_distance_cdf(regs, np.array([[0, 1]]), radii, n_samples=20_000, seed=5)
    exact = ball_distance_cdf([np.hypot(1.2, 0.2)], [1.0], [0.5], radii[None, :], dim=2)
    sigma = np.sqrt(exact * (1 - exact) / 20_000)
    assert np.all(np.abs(mc - exact) <= 5 * sigma + 1e-12), (mc, exact)


def test_diameter_of_the_empty_graph_is_zero() -> None:
    """Documented as 0 for fewer than two nodes."""
    assert diameter(hop_distances(0, np.zeros((0, 2), dtype=np.int64))) == 0
    assert diameter(hop_distances(1, np.zeros((0, 2), dtype=np.int64))) == 0


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"communication_radius": 0.0}, "communication_radius"),
        ({"communication_radius": math.nan}, "communication_radius"),
        ({"rho_m": 1.5}, "rho_m"),
        ({"rho_m": -0.5}, "rho_m"),
        ({"alpha": 2.0}, "alpha"),
        ({"c_max": -1.0}, "c_max"),
        ({"pairs": [[0, 5]]}, "pairs[0]"),
        ({"pairs": [[1, 0], [0, 0]]}, "pairs[1]"),
        ({"pairs": [[0.0, 1.0]]}, "pairs"),
        ({"method": "bogus"}, "method"),
        ({"reading": "interval", "method": "montecarlo"}, "method"),
        ({"samples": 0}, "samples"),
    ],
)
def test_link_scores_names_the_bad_argument(change: dict[str, object], field: str) -> None:
    # the public scorer used to give rho_m = 1.5 a cost of -0, c_max = -1 a negative cost,
    # [0, 0] a confidence of 1, [0, 5] an IndexError, and ignore an unknown method (a reviewer)
    from solvers.errors import InvalidProblemError

    args: dict[str, object] = {
        "regions": pack_regions([Region.ball([0.0, 0.0], 0.1), Region.ball([0.7, 0.0], 0.1)]),
        "pairs": [[0, 1]],
        "communication_radius": 1.0,
        "rho_m": 0.6,
        "alpha": 0.8,
        "c_max": 1.0,
    }
    link_scores(**args)  # type: ignore[arg-type]
    with pytest.raises(InvalidProblemError) as info:
        link_scores(**{**args, **change})  # type: ignore[arg-type]
    assert info.value.field == field, str(info.value)
