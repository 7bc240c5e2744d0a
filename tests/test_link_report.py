"""score_links: the per-link scores decide() uses, checked against independent references."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from scipy.integrate import quad

from solvers import (
    InvalidProblemError,
    LinkScoreTable,
    Parameters,
    Problem,
    Region,
    UnknownOptionError,
    decide,
    score_links,
)
from solvers.examples import estimator_problem, random_problem
from solvers.geometry import pack_regions
from solvers.scores import link_scores


def _index_pairs(problem: Problem) -> tuple[np.ndarray, np.ndarray]:
    """Base and candidate links as index pairs, worked out here from the labels alone."""
    where = {v: i for i, v in enumerate(problem.nodes)}
    base = [(where[u], where[v]) for u, v in problem.links]
    keys = {frozenset(e) for e in base}
    cands = [(where[u], where[v]) for u, v in problem.candidate_links]
    cands = [e for e in cands if frozenset(e) not in keys]
    return np.array(base, dtype=np.int64).reshape(-1, 2), np.array(cands).reshape(-1, 2)


def _intersection_problem() -> Problem:
    # the estimator's regions are intersections of balls: the QMC path of the scores
    return estimator_problem(14, seed=3)[0]


PROBLEMS = {
    "balls": lambda: random_problem(16, seed=2)[0],
    "balls_2d": lambda: random_problem(14, seed=4, dim=2)[0],
    "intersections": _intersection_problem,
}

OPTIONS: list[dict[str, Any]] = [
    {},
    {"reading": "interval"},
    {"score_method": "montecarlo", "score_samples": 300, "seed": 5},
]


@pytest.mark.parametrize("options", OPTIONS, ids=["uniform", "interval", "montecarlo"])
@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_numbers_are_link_scores_on_the_same_regions(name: str, options: dict[str, Any]) -> None:
    problem = PROBLEMS[name]()
    table = score_links(problem, **options)
    base, cands = _index_pairs(problem)
    par = problem.parameters
    full = {"reading": "uniform", "score_method": "exact", "score_samples": 512, "seed": 0}
    full.update(options)
    ref = link_scores(
        pack_regions(list(problem.regions)),
        np.concatenate([base, cands]),
        par.communication_radius,
        par.rho_m,
        par.alpha,
        par.c_max,
        reading=full["reading"],
        method=full["score_method"],
        samples=full["score_samples"],
        seed=full["seed"],
    )
    m = len(base)
    np.testing.assert_array_equal(table.risk_score, ref.risk_score_alpha[:m])
    np.testing.assert_array_equal(table.stretch_probability, ref.risk_score[:m])
    np.testing.assert_array_equal(table.confidence_score, ref.confidence_score[:m])
    np.testing.assert_array_equal(table.estimated_cost, ref.estimated_cost[:m])
    np.testing.assert_array_equal(table.candidate_stretch_probability, ref.risk_score[m:])
    np.testing.assert_array_equal(table.candidate_confidence_score, ref.confidence_score[m:])
    np.testing.assert_array_equal(table.candidate_estimated_cost, ref.estimated_cost[m:])
    assert table.links == tuple(problem.links)
    assert len(table.candidate_links) == len(cands)
    assert (table.alpha, table.rho_m) == (par.alpha, par.rho_m)
    assert dict(table.options) == full
    # decide's own bookkeeping sums the same costs
    assert decide(problem, "greedy", **options).cost_before == pytest.approx(
        float(ref.estimated_cost[:m].sum()), rel=1e-12
    )


def test_risk_score_changes_with_alpha_and_nothing_else() -> None:
    problem = _intersection_problem()
    tables = {
        alpha: score_links(replace(problem, parameters=replace(problem.parameters, alpha=alpha)))
        for alpha in (0.3, 0.6, 0.9)
    }
    low, mid, high = tables[0.3], tables[0.6], tables[0.9]
    for field in (
        "stretch_probability",
        "confidence_score",
        "estimated_cost",
        "candidate_stretch_probability",
        "candidate_confidence_score",
        "candidate_estimated_cost",
    ):
        np.testing.assert_array_equal(getattr(low, field), getattr(high, field), err_msg=field)
    assert not np.array_equal(low.risk_score, high.risk_score)
    # P>(alpha) is the share above alpha R: it can only shrink as alpha grows
    assert np.all(low.risk_score >= mid.risk_score - 1e-12)
    assert np.all(mid.risk_score >= high.risk_score - 1e-12)
    assert [t.alpha for t in (low, mid, high)] == [0.3, 0.6, 0.9]


@pytest.mark.parametrize("reading", ["uniform", "interval"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_greedy_deletes_and_adds_by_the_reported_numbers(seed: int, reading: str) -> None:
    problem = random_problem(30, seed=seed)[0]
    first = score_links(problem, reading=reading)
    # a threshold and a p that split the links and the candidates, so both rules bite
    threshold = float(np.median(first.estimated_cost))
    conf = first.candidate_confidence_score
    p = 1.0 - float(np.median(conf[conf > 0]))  # many candidates have confidence 0
    par = replace(problem.parameters, cost_threshold=threshold, p=p)
    problem = replace(problem, parameters=par)
    table = score_links(problem, reading=reading)
    decision = decide(problem, "greedy", reading=reading)
    cost = dict(zip(table.links, table.estimated_cost.tolist(), strict=True))
    assert decision.deleted_links, "the instance should delete something"
    assert all(cost[e] >= threshold for e in decision.deleted_links)
    confidence = dict(zip(table.candidate_links, table.candidate_confidence_score, strict=True))
    confident = {e for e, c in confidence.items() if c >= 1.0 - p - 1e-12}
    assert 0 < len(confident) < len(confidence)
    assert set(decision.added_links) == confident
    kept = sum(c for e, c in cost.items() if e not in set(decision.deleted_links))
    assert decision.cost_after_deletion == pytest.approx(kept, rel=1e-12, abs=1e-15)
    added = sum(
        c
        for e, c in zip(table.candidate_links, table.candidate_estimated_cost.tolist(), strict=True)
        if e in confident
    )
    assert decision.cost_after == pytest.approx(kept + added, rel=1e-12, abs=1e-15)


# --- two balls: the closed form of the note (shared/notes/scores.md), by quadrature ---------


def _cap(radius: float, height: float) -> float:
    return math.pi * height**2 * (3 * radius - height) / 3


def _ball_cdf(delta: float, a: float, b: float, r: float) -> float:
    """P(|X - Y| <= r), X, Y uniform in 3-D balls B(c1, a), B(c2, b), |c1 - c2| = delta."""
    if a < b:
        a, b = b, a
    v_a, v_b = 4 * math.pi * a**3 / 3, 4 * math.pi * b**3 / 3

    def area(t: float) -> float:  # the sphere |x - c2| = t inside B(c1, a)
        if t <= a - delta:
            return 4 * math.pi * t**2
        if abs(a - delta) < t < a + delta:
            return math.pi * t * (a**2 - (t - delta) ** 2) / delta
        return 0.0

    def within(t: float) -> float:  # P(|x - Y| <= r) for |x - c2| = t
        if t <= abs(r - b):
            return min(1.0, (r / b) ** 3)
        if t < r + b:
            h_r = (b - r + t) * (b + r - t) / (2 * t)
            h_b = (r - b + t) * (r + b - t) / (2 * t)
            return (_cap(r, h_r) + _cap(b, h_b)) / v_b
        return 0.0

    breaks = sorted({abs(r - b), r + b, abs(a - delta), a + delta})
    value, _ = quad(lambda t: area(t) * within(t), 0.0, a + delta, points=breaks, limit=200)
    return min(max(value / v_a, 0.0), 1.0)


def _two_balls(scale: float, reading: str) -> LinkScoreTable:
    pb = Problem(
        nodes=["i", "j"],
        links=[("j", "i")],
        candidate_links=[("i", "j")],  # a base link: no candidate
        central_node="i",
        regions=[
            Region.ball([0, 0, 0], 0.25 * scale),
            Region.ball([0.8 * scale, 0, 0], 0.25 * scale),
        ],
        parameters=Parameters(communication_radius=scale, rho_m=0.5, alpha=0.8),
    )
    return score_links(pb, reading=reading)


@pytest.mark.parametrize("scale", [1.0, 3.5])
def test_two_balls_uniform_reading_is_the_closed_form(scale: float) -> None:
    table = _two_balls(scale, "uniform")
    f_alpha, f_rho, f_reach = (_ball_cdf(0.8, 0.25, 0.25, x) for x in (0.8, 0.5, 1.0))
    assert table.risk_score[0] == pytest.approx(1 - f_alpha / f_reach, abs=1e-10)
    assert table.stretch_probability[0] == pytest.approx(1 - f_rho / f_reach, abs=1e-10)
    assert table.confidence_score[0] == pytest.approx(f_rho, abs=1e-10)
    assert table.estimated_cost[0] == pytest.approx(scale * 0.5 * (1 - f_rho / f_reach), rel=1e-9)
    # the note's worked values
    assert round(float(table.risk_score[0]), 3) == 0.508
    assert round(float(table.confidence_score[0]), 3) == 0.015
    assert table.links == (("j", "i"),) and table.candidate_links == ()


def test_two_balls_interval_reading_is_the_closed_form() -> None:
    table = _two_balls(1.0, "interval")
    d_min, d_max = 0.8 - 0.5, 0.8 + 0.5  # R = 1 cuts the interval to [0.3, 1]
    assert table.risk_score[0] == pytest.approx((1.0 - 0.8) / (1.0 - d_min), abs=1e-12)
    assert table.stretch_probability[0] == pytest.approx((1.0 - 0.5) / (1.0 - d_min), abs=1e-12)
    assert table.confidence_score[0] == pytest.approx((0.5 - d_min) / (d_max - d_min), abs=1e-12)
    assert round(float(table.risk_score[0]), 3) == 0.286


# --- input checks --------------------------------------------------------------------------


def test_options_are_checked_by_name() -> None:
    problem = random_problem(6, seed=0)[0]
    with pytest.raises(UnknownOptionError, match="central_node_rule"):
        score_links(problem, central_node_rule="fixed")
    with pytest.raises(UnknownOptionError, match="score_samples"):
        score_links(problem, score_samples=0)
    with pytest.raises(UnknownOptionError, match="score_method"):
        score_links(problem, reading="interval", score_method="montecarlo")
    with pytest.raises(UnknownOptionError, match="reading"):
        score_links(problem, reading="lengths")


def test_the_problem_is_validated() -> None:
    problem = random_problem(6, seed=0)[0]
    bad = replace(problem, parameters=replace(problem.parameters, alpha=1.0))
    with pytest.raises(InvalidProblemError, match=r"parameters\.alpha"):
        score_links(bad)
    cut = replace(problem, links=[e for e in problem.links if 0 not in e])  # node 0 alone
    with pytest.raises(InvalidProblemError, match="not connected"):
        score_links(cut)
    with pytest.raises(InvalidProblemError, match="problem"):
        score_links("not a problem")  # type: ignore[arg-type]


def test_the_table_cannot_be_changed() -> None:
    table = score_links(random_problem(6, seed=0)[0])
    with pytest.raises(ValueError):
        table.estimated_cost[0] = 1.0
