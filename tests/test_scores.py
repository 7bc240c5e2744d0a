"""link_scores(): both readings, both methods, on the regions the estimator builds."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from solvers import Problem, decide
from solvers.examples import estimator_problem, random_problem
from solvers.geometry import Region, pack_regions
from solvers.scores import distance_interval, estimated_link_cost, link_scores


def scored_pairs(problem_regions: str, n_pairs: int = 24) -> tuple[object, np.ndarray]:
    if problem_regions == "ball":
        problem, _ = random_problem(40, seed=11)
    else:
        problem, _ = estimator_problem(40, seed=11)
    idx = problem.indexed()
    pairs = np.concatenate([idx.links, idx.candidate_links])
    # Keep the pairs with at least one multi-ball region first: they exercise the QMC path.
    multi = (idx.regions.n_balls[pairs[:, 0]] > 1) | (idx.regions.n_balls[pairs[:, 1]] > 1)
    order = np.argsort(~multi, kind="stable")
    return idx.regions, pairs[order[:n_pairs]]


@pytest.mark.parametrize("kind", ["ball", "paper"])
def test_exact_scores_agree_with_large_monte_carlo(kind: str) -> None:
    regions, pairs = scored_pairs(kind)
    args = (1.0, 0.6, 0.8, 1.0)
    exact = link_scores(regions, pairs, *args)
    mc = link_scores(regions, pairs, *args, method="montecarlo", samples=200_000, seed=1)
    np.testing.assert_allclose(exact.confidence_score, mc.confidence_score, atol=5e-3)
    np.testing.assert_allclose(exact.risk_score, mc.risk_score, atol=5e-3)
    np.testing.assert_allclose(exact.risk_score_alpha, mc.risk_score_alpha, atol=5e-3)


def test_montecarlo_is_deterministic_for_a_seed_and_varies_with_it() -> None:
    regions, pairs = scored_pairs("paper", 10)
    a = link_scores(regions, pairs, 1.0, 0.6, 0.8, 1.0, method="montecarlo", samples=500, seed=4)
    b = link_scores(regions, pairs, 1.0, 0.6, 0.8, 1.0, method="montecarlo", samples=500, seed=4)
    c = link_scores(regions, pairs, 1.0, 0.6, 0.8, 1.0, method="montecarlo", samples=500, seed=5)
    np.testing.assert_array_equal(a.risk_score, b.risk_score)
    assert not np.array_equal(a.risk_score, c.risk_score)


def test_interval_reading_matches_its_definition() -> None:
    regions, pairs = scored_pairs("paper")
    R, rho, alpha = 1.0, 0.6, 0.8
    s = link_scores(regions, pairs, R, rho, alpha, 1.0, reading="interval")
    lo, hi = distance_interval(regions, pairs)
    for k in range(len(pairs)):
        grid = np.linspace(lo[k], hi[k], 200_001)
        within = grid[grid <= R]
        if within.size < 2:
            assert s.risk_score[k] == 1.0
            continue
        risk = np.mean(within > rho * R)
        assert s.risk_score[k] == pytest.approx(risk, abs=1e-4)
        assert s.confidence_score[k] == pytest.approx(np.mean(grid < rho * R), abs=1e-4)


def test_degenerate_conventions() -> None:
    far = pack_regions([Region.ball([0, 0, 0], 0.1), Region.ball([3, 0, 0], 0.1)])
    s = link_scores(far, np.array([[0, 1]]), 1.0, 0.6, 0.8, 1.0)
    assert s.risk_score[0] == 1.0 and s.confidence_score[0] == 0.0
    s = link_scores(far, np.array([[0, 1]]), 1.0, 0.6, 0.8, 1.0, reading="interval")
    assert s.risk_score[0] == 1.0
    points = pack_regions([Region.ball([0, 0, 0], 0.0), Region.ball([0.7, 0, 0], 0.0)])
    for reading in ("uniform", "interval"):
        s = link_scores(points, np.array([[0, 1]]), 1.0, 0.6, 0.8, 1.0, reading=reading)
        assert (s.risk_score[0], s.risk_score_alpha[0], s.confidence_score[0]) == (1.0, 0.0, 0.0)


def test_estimated_cost_formula() -> None:
    risk = np.array([0.0, 0.5, 1.0])
    np.testing.assert_allclose(estimated_link_cost(risk, 2.0, 0.6, 3.0), 3.0 * 2.0 * 0.4 * risk)


def _lengths_times(problem: Problem, factor: float, shift: float = 0.0) -> Problem:
    """The same team in another length unit (and moved by ``shift``): costs scale too."""
    par = problem.parameters
    return replace(
        problem,
        regions=[Region(r.centres * factor + shift, r.radii * factor) for r in problem.regions],
        parameters=replace(
            par,
            communication_radius=par.communication_radius * factor,
            cost_threshold=par.cost_threshold * factor,
            budget=par.budget * factor,
            budget_margin=par.budget_margin * factor,
        ),
    )


@pytest.mark.parametrize("reading", ["uniform", "interval"])
@pytest.mark.parametrize(
    ("factor", "shift", "rel"),
    [(1e-9, 0.0, 1e-12), (1e-12, 0.0, 1e-12), (1e6, 0.0, 1e-12), (1.0, 1e8, 1e-6)],
)
def test_decisions_do_not_depend_on_the_length_unit_or_the_origin(
    reading: str, factor: float, shift: float, rel: float
) -> None:
    # intersection regions (the estimator's) go through tolerances set for lengths of
    # order one; scores are computed in units of R about the team's centroid
    problem, _ = estimator_problem(20, seed=3)
    a = decide(problem, "greedy", reading=reading)
    b = decide(_lengths_times(problem, factor, shift), "greedy", reading=reading)
    assert b.cost_before == pytest.approx(a.cost_before * factor, rel=rel)
    assert set(b.deleted_links) == set(a.deleted_links)
    assert set(b.added_links) == set(a.added_links)


@pytest.mark.parametrize("reading", ["uniform", "interval"])
@pytest.mark.parametrize(("x", "shorter"), [(0.49, 1.0), (0.5, 0.0), (0.51, 0.0)])
def test_two_points_at_exactly_rho_m_r_are_not_shorter_under_either_reading(
    reading: str, x: float, shorter: float
) -> None:
    # the confidence score is P(d < rho_m R): strict, which matters only for an atom
    regions = pack_regions([Region.ball([0.0, 0.0, 0.0], 0.0), Region.ball([x, 0.0, 0.0], 0.0)])
    s = link_scores(regions, np.array([[0, 1]]), 1.0, 0.5, 0.8, 1.0, reading=reading)
    assert s.confidence_score[0] == shorter
    assert s.risk_score[0] == (1.0 if x > 0.5 else 0.0)  # P(d > rho_m R | d <= R)


@pytest.mark.parametrize(
    ("reading", "method"), [("uniform", "exact"), ("uniform", "montecarlo"), ("interval", "exact")]
)
@pytest.mark.parametrize(("x", "shorter"), [(0.49, 1.0), (0.5, 0.0), (0.51, 0.0)])
def test_a_point_written_as_touching_balls_scores_as_the_point(
    reading: str, method: str, x: float, shorter: float
) -> None:
    # two balls meeting only at the origin are the origin: its confidence at exactly rho_m R
    # was 1 under the uniform reading, 0 when written as a ball of radius 0 (a reviewer)
    touching = Region(np.array([[-0.25, 0.0, 0.0], [0.25, 0.0, 0.0]]), np.array([0.25, 0.25]))
    for origin in (touching, Region.ball([0.0, 0.0, 0.0], 0.0)):
        regions = pack_regions([origin, Region.ball([x, 0.0, 0.0], 0.0)])
        s = link_scores(
            regions, np.array([[0, 1]]), 1.0, 0.5, 0.8, 1.0, reading=reading, method=method
        )
        assert s.confidence_score[0] == shorter
        assert s.risk_score[0] == (1.0 if x > 0.5 else 0.0)


@pytest.mark.parametrize("reading", ["uniform", "interval"])
@pytest.mark.parametrize("far", [1e7, 1e12, 1e17, 1e100])
@pytest.mark.parametrize("kind", ["ball", "paper"])
def test_a_far_robot_leaves_the_other_links_scores_alone(
    reading: str, far: float, kind: str
) -> None:
    # one robot far away moved the team's centroid, and subtracting it rounded away the
    # others' distances (a link of 0.8 R scored as length 0 with one robot 1e17 R away).
    # Closed-form (ball) and interval scores depend on a link's two regions only; sampled
    # ones keep their law, not their samples (which depend on the regions scored together)
    regions, pairs = scored_pairs(kind)
    n, k, dim = regions.centres.shape
    outlier = np.zeros((1, k, dim))
    outlier[0, :, 0] = far
    padded = np.full((1, k), 0.0)
    with_far = type(regions)(
        np.concatenate([regions.centres, outlier]),
        np.concatenate([regions.radii, padded]),
        np.concatenate([regions.n_balls, [1]]),
    )
    to_far = np.array([[0, n], [n, 1]])
    args = (1.0, 0.6, 0.8, 1.0)
    alone = link_scores(regions, pairs, *args, reading=reading)
    both = link_scores(with_far, np.concatenate([pairs, to_far]), *args, reading=reading)
    # exact for balls; intersections are sampled per frame (the samples differ, not the law)
    tol = 1e-12 if kind == "ball" else 1e-2
    for name in ("risk_score", "risk_score_alpha", "confidence_score", "estimated_cost"):
        np.testing.assert_allclose(
            getattr(both, name)[: len(pairs)], getattr(alone, name), atol=tol, err_msg=name
        )
    assert np.all(both.risk_score[len(pairs) :] == 1.0)  # the far links are beyond R
    assert np.all(both.confidence_score[len(pairs) :] == 0.0)
