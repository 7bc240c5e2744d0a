"""Distance distributions of pairs of balls against Monte Carlo, quadrature and invariants."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy import integrate

from solvers.errors import InvalidProblemError
from solvers.scores.balls import ball_distance_cdf, ball_distance_interval

FloatArray = NDArray[np.float64]

# No floating-point warning may escape, whatever the (valid) input.
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

# (delta, a, b): random balls plus every degenerate case with a defined answer.
DEGENERATE = [
    (0.7, 0.3, 0.0),  # ball and point
    (0.7, 0.0, 0.3),  # point and ball (swapped order)
    (0.5, 0.0, 0.0),  # two points
    (0.0, 0.0, 0.0),  # two coincident points
    (0.0, 0.4, 0.2),  # equal centres
    (0.0, 0.3, 0.3),  # identical balls
    (0.1, 0.6, 0.2),  # ball 2 nested in ball 1
    (0.2, 0.15, 0.5),  # ball 1 nested in ball 2
    (2.0, 0.3, 0.2),  # distance set [1.5, 2.5], beyond r = 1
    (0.8, 0.25, 0.25),  # the example of the notes
]


def _random_pairs(seed: int, m: int) -> list[tuple[float, float, float]]:
    rng = np.random.default_rng(seed)
    cols = np.column_stack([rng.uniform(0, 1.5, m), rng.uniform(0, 0.6, (m, 2))])
    return [(float(x), float(y), float(z)) for x, y, z in cols]


def _radii(delta: float, a: float, b: float) -> FloatArray:
    """Radii spread over the distance set, plus the score radii of R = 1."""
    lo, hi = max(0.0, delta - a - b), delta + a + b
    return np.concatenate([lo + (hi - lo) * np.array([0.15, 0.4, 0.6, 0.85]), [0.5, 0.8, 1.0]])


def _uniform_in_ball(
    rng: np.random.Generator, n: int, centre: FloatArray, radius: float
) -> FloatArray:
    """n points uniform in the ball (volume in 3-D, area in 2-D)."""
    dim = centre.shape[0]
    u = rng.standard_normal((n, dim))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return centre + u * (radius * rng.random((n, 1)) ** (1.0 / dim))


def _mc_cdf(
    delta: float, a: float, b: float, r: FloatArray, dim: int, n: int, seed: int
) -> FloatArray:
    """Monte Carlo F(r): n independent uniform pairs, centres in a random direction."""
    rng = np.random.default_rng(seed)
    direction = rng.standard_normal(dim)
    direction /= np.linalg.norm(direction)
    c1 = rng.uniform(-1, 1, dim)
    x = _uniform_in_ball(rng, n, c1, a)
    y = _uniform_in_ball(rng, n, c1 + delta * direction, b)
    dist = np.sort(np.linalg.norm(x - y, axis=1))
    return np.searchsorted(dist, r, side="right") / n


@pytest.mark.parametrize("dim", [3, 2])
def test_agrees_with_monte_carlo(dim: int) -> None:
    pairs = _random_pairs(10 + dim, 8) + DEGENERATE
    delta, a, b = (np.array(c) for c in zip(*pairs, strict=True))
    r = np.array([_radii(*p) for p in pairs])
    exact = ball_distance_cdf(delta, a, b, r, dim=dim)
    for k, p in enumerate(pairs):
        mc = _mc_cdf(*p, r[k], dim=dim, n=200_000, seed=k)
        np.testing.assert_allclose(exact[k], mc, atol=5e-3, err_msg=f"pair {p}")
    # Defined answers of the degenerate cases (beyond the Monte Carlo tolerance).
    by_pair = dict(zip(pairs, exact, strict=True))
    np.testing.assert_array_equal(by_pair[(2.0, 0.3, 0.2)][-3:], 0.0)  # r <= 1 < d_min
    np.testing.assert_array_equal(by_pair[(0.5, 0.0, 0.0)][-3:], [1.0, 1.0, 1.0])
    np.testing.assert_array_equal(by_pair[(0.0, 0.4, 0.2)][-2:], 1.0)  # r >= d_max = 0.6


def test_notes_example_uniform_scores() -> None:
    # Centre distance 0.8, radii 0.25, R = 1, alpha = 0.8, rho = 0.5.
    r = np.array([[0.5, 0.8, 1.0]])
    f = ball_distance_cdf([0.8], [0.25], [0.25], r)[0]
    mc = _mc_cdf(0.8, 0.25, 0.25, r[0], dim=3, n=400_000, seed=7)
    risk, risk_mc = 1.0 - f[1] / f[2], 1.0 - mc[1] / mc[2]
    assert abs(risk - risk_mc) < 5e-3
    assert abs(f[0] - mc[0]) < 2e-3
    # The values quoted in the notes, to their rounding.
    assert abs(risk - 0.508) < 5e-4
    assert abs(f[0] - 0.015) < 5e-4


def _lens_volume(a: float, b: float, t: float) -> float:
    """Intersection volume of balls of radii a, b at distance t (textbook form)."""
    if t >= a + b:
        return 0.0
    if t <= abs(a - b):
        return 4.0 / 3.0 * np.pi * min(a, b) ** 3
    return (
        np.pi
        * (a + b - t) ** 2
        * (t * t + 2 * t * b - 3 * b * b + 2 * t * a + 6 * a * b - 3 * a * a)
        / (12 * t)
    )


def _lens_area(a: float, b: float, t: float) -> float:
    """Intersection area of disks of radii a, b at distance t (textbook arccos form)."""
    if t >= a + b:
        return 0.0
    if t <= abs(a - b):
        return np.pi * min(a, b) ** 2
    c1 = np.clip((t * t + a * a - b * b) / (2 * t * a), -1, 1)
    c2 = np.clip((t * t + b * b - a * a) / (2 * t * b), -1, 1)
    k = (-t + a + b) * (t + a - b) * (t - a + b) * (t + a + b)
    return float(a * a * np.arccos(c1) + b * b * np.arccos(c2) - 0.5 * np.sqrt(max(k, 0.0)))


def _quad(f: Callable[[float], float], lo: float, hi: float, points: list[float]) -> float:
    """Adaptive quadrature on [lo, hi], told about the kinks of f inside it."""
    inner = [p for p in points if lo < p < hi]
    val, _ = integrate.quad(f, lo, hi, points=inner or None, epsabs=1e-14, epsrel=1e-12, limit=400)
    return float(val)


def _reference_cdf(delta: float, a: float, b: float, r: float, dim: int) -> float:
    """F(r) = (1 / (|B1| |B2|)) * integral over |u| <= r of |B(c1, a) ∩ B(c2 + u, b)| du.

    A different decomposition from the one under test (it integrates over the difference
    vector, with the textbook overlap formulas), done with adaptive quadrature.
    """
    kinks = [abs(a - b), a + b]
    outer = [abs(delta - k) for k in kinks] + [delta + k for k in kinks]
    if dim == 3:
        norm = (4.0 / 3.0 * np.pi) ** 2 * a**3 * b**3
        if delta == 0.0:
            return _quad(lambda s: 4 * np.pi * s * s * _lens_volume(a, b, s), 0, r, kinks) / norm

        def shell(s: float) -> float:
            # Average over the sphere |u| = s, as an integral over rho = |c1 - c2 - u|.
            lo, hi = abs(delta - s), delta + s
            v = _quad(lambda p: _lens_volume(a, b, p) * p, lo, hi, kinks)
            return 2 * np.pi * s / delta * v

        return _quad(shell, 0, r, outer) / norm
    norm = np.pi**2 * a * a * b * b

    def ring(s: float) -> float:
        def g(th: float) -> float:
            return _lens_area(a, b, np.sqrt(max(delta**2 + s * s - 2 * delta * s * np.cos(th), 0)))

        cuts = []
        for k in kinks:
            c = (delta**2 + s * s - k * k) / (2 * delta * s) if delta * s > 0 else 2.0
            if -1 < c < 1:
                cuts.append(float(np.arccos(c)))
        return 2 * s * _quad(g, 0, np.pi, cuts)

    return _quad(ring, 0, r, outer) / norm


def _conditional_reference_cdf(delta: float, a: float, b: float, r: float, dim: int) -> float:
    """F(r) as the defining integral over t = |X - c2| of P(t in dt) * P(|x - Y| <= r).

    The law of t is the textbook sphere-area (arc-length) share of ball 1, the inner
    probability the textbook overlap of B(x, r) with ball 2; adaptive quadrature.
    """
    if dim == 3:
        size_a, size_b = 4.0 / 3.0 * np.pi * a**3, 4.0 / 3.0 * np.pi * b**3

        def surface(t: float) -> float:
            if t <= a - delta:
                return 4 * np.pi * t * t
            if abs(a - delta) < t < a + delta:
                return np.pi * t * (a * a - (t - delta) ** 2) / delta
            return 0.0

        overlap = _lens_volume
    else:
        size_a, size_b = np.pi * a * a, np.pi * b * b

        def surface(t: float) -> float:
            if t <= a - delta:
                return 2 * np.pi * t
            if abs(a - delta) < t < a + delta:
                c = np.clip((t * t + delta * delta - a * a) / (2 * t * delta), -1, 1)
                return float(2 * t * np.arccos(c))
            return 0.0

        overlap = _lens_area

    def integrand(t: float) -> float:
        return surface(t) * overlap(r, b, t) / (size_a * size_b)

    return _quad(integrand, 0.0, a + delta, [abs(r - b), r + b, abs(a - delta)])


def _quadrature_cases(dim: int) -> list[tuple[float, float, float, float]]:
    rng = np.random.default_rng(100 + dim)
    cases = [(*p, float(rng.uniform(0, p[0] + p[1] + p[2]))) for p in _random_pairs(dim, 6)]
    cases += [(0.0, 0.5, 0.3, 0.6), (0.1, 0.6, 0.2, 0.55), (0.2, 0.15, 0.5, 0.4)]
    cases += [(0.8, 0.25, 0.25, 0.5), (0.8, 0.25, 0.25, 1.0), (0.5, 0.4, 0.4, 0.05)]
    # Hardest case for the 2-D rule: |r - b| just above |a - delta| (a breakpoint of the law
    # of t just outside a piece).
    cases += [(0.5, 1.0, 0.4, 0.9 + 2e-4)]
    return cases


@pytest.mark.parametrize("dim", [3, 2])
def test_agrees_with_conditional_quadrature(dim: int) -> None:
    cases = _quadrature_cases(dim)
    delta, a, b, r = (np.array(c) for c in zip(*cases, strict=True))
    got = ball_distance_cdf(delta, a, b, r, dim=dim)
    want = np.array([_conditional_reference_cdf(*c, dim=dim) for c in cases])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-11 if dim == 3 else 2e-8)


@pytest.mark.parametrize("dim", [3, 2])
def test_agrees_with_difference_vector_quadrature(dim: int) -> None:
    # The 2-D reference is a slow nested quadrature: a few cases only.
    cases = _quadrature_cases(dim)
    cases = cases if dim == 3 else [cases[0], cases[7], cases[9], cases[-1]]
    delta, a, b, r = (np.array(c) for c in zip(*cases, strict=True))
    got = ball_distance_cdf(delta, a, b, r, dim=dim)
    want = np.array([_reference_cdf(*c, dim=dim) for c in cases])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 if dim == 3 else 2e-8)


@pytest.mark.parametrize("dim", [3, 2])
def test_point_and_ball_is_a_lens(dim: int) -> None:
    # b = 0: F(r) is the share of ball 1 within r of the point, a closed-form lens.
    rng = np.random.default_rng(5)
    delta, a = rng.uniform(0, 1.5, 40), rng.uniform(0.05, 1.0, 40)
    r = rng.uniform(0, 2.5, 40)
    lens, size = (_lens_volume, 4 / 3 * np.pi * a**3) if dim == 3 else (_lens_area, np.pi * a**2)
    want = np.array([lens(ai, ri, di) for ai, ri, di in zip(a, r, delta, strict=True)]) / size
    np.testing.assert_allclose(ball_distance_cdf(delta, a, 0 * a, r, dim=dim), want, atol=1e-13)
    np.testing.assert_allclose(ball_distance_cdf(delta, 0 * a, a, r, dim=dim), want, atol=1e-13)


@pytest.mark.parametrize("dim", [3, 2])
def test_concentric_and_nested(dim: int) -> None:
    # Equal centres, r <= a - b: every point of ball 2 sees B(y, r) inside ball 1, so
    # F = (r / a)^dim exactly; likewise for a nested pair with delta + b + r <= a.
    r = np.array([[0.1, 0.3, 0.5]])
    np.testing.assert_allclose(
        ball_distance_cdf([0.0], [1.0], [0.5], r, dim=dim), (r / 1.0) ** dim, atol=1e-14
    )
    np.testing.assert_allclose(
        ball_distance_cdf([0.2], [0.3], [1.0], r[:, :2], dim=dim),
        (r[:, :2] / 1.0) ** dim,
        atol=1e-14,
    )
    # Continuity in the degenerate limits: delta -> 0 and b -> 0.
    r = np.array([[0.2, 0.45, 0.7, 1.1]])
    f0 = ball_distance_cdf([0.0], [0.6], [0.4], r, dim=dim)
    np.testing.assert_allclose(ball_distance_cdf([1e-9], [0.6], [0.4], r, dim=dim), f0, atol=1e-7)
    f0 = ball_distance_cdf([0.3], [0.6], [0.0], r, dim=dim)
    np.testing.assert_allclose(ball_distance_cdf([0.3], [0.6], [1e-9], r, dim=dim), f0, atol=1e-7)


def _projected_density(u: float, a: float, dim: int) -> float:
    """Density of the coordinate, on an axis, of a uniform point of a ball of radius a."""
    x2 = min((u / a) ** 2, 1.0)
    if dim == 3:
        return 0.75 / a * (1.0 - x2)
    return 2.0 / (np.pi * a) * float(np.sqrt(1.0 - x2))  # semicircle law


def _projected_tail(v: float, b: float, dim: int) -> float:
    """P(V >= v) for V the coordinate of a uniform point of a ball of radius b on an axis."""
    x = float(np.clip(v / b, -1.0, 1.0))
    if dim == 3:
        return 0.25 * (2.0 - 3.0 * x + x**3)
    return float(0.5 - (np.arcsin(x) + x * np.sqrt(1.0 - x * x)) / np.pi)


def _projection_cdf(s: float, a: float, b: float, dim: int) -> float:
    """P(U - V <= s) for independent projections U, V of balls of radii a, b."""

    def integrand(u: float) -> float:
        return _projected_density(u, a, dim) * _projected_tail(u - s, b, dim)

    return _quad(integrand, -a, a, [s - b, s + b])


@pytest.mark.parametrize("dim", [3, 2])
def test_small_balls_far_apart_match_their_projections(dim: int) -> None:
    # For radii << delta, |X - Y| = delta + (X - Y).e + O(a^2 / delta): F(delta + s) tends to
    # P(U - V <= s) for the projections U, V of the two balls on the axis (error ~ a / delta).
    delta, a, b = 1.0, 1e-9, 4e-10
    r = delta + a * np.array([-1.2, -0.5, 0.0, 0.3, 0.9])
    got = ball_distance_cdf(np.full(5, delta), np.full(5, a), np.full(5, b), r, dim=dim)
    want = [_projection_cdf(s, a, b, dim) for s in r - delta]  # r - delta is exact here
    np.testing.assert_allclose(got, want, rtol=0, atol=2e-9)


def test_zero_radius() -> None:
    f = ball_distance_cdf(
        [0.0, 0.0, 0.3, 0.0], [0.5, 0.0, 0.2, 0.0], [0.5, 0.4, 0.0, 0.0], np.zeros(4)
    )
    np.testing.assert_array_equal(f, [0.0, 0.0, 0.0, 1.0])  # coincident points: F(0) = 1


def test_distance_interval_is_attained_and_bounds_samples() -> None:
    pairs = _random_pairs(3, 6) + DEGENERATE
    delta, a, b = (np.array(c) for c in zip(*pairs, strict=True))
    d_min, d_max = ball_distance_interval(delta, a, b)
    e = np.array([1.0, 0.0, 0.0])
    for k, (dk, ak, bk) in enumerate(pairs):
        c1, c2 = np.zeros(3), dk * e
        # Witnesses on the line of centres: x in ball 1, y in ball 2 at distance d_max, and
        # (when the balls are apart) at distance d_min; overlapping balls share a point.
        far = np.linalg.norm((c1 - ak * e) - (c2 + bk * e))
        assert far == pytest.approx(d_max[k], abs=1e-14)
        if dk > ak + bk:
            assert np.linalg.norm((c1 + ak * e) - (c2 - bk * e)) == pytest.approx(d_min[k])
        else:
            assert d_min[k] == 0.0
        rng = np.random.default_rng(k)
        dist = np.linalg.norm(
            _uniform_in_ball(rng, 20_000, c1, ak) - _uniform_in_ball(rng, 20_000, c2, bk), axis=1
        )
        assert d_min[k] - 1e-12 <= dist.min() and dist.max() <= d_max[k] + 1e-12
        assert ball_distance_cdf([dk], [ak], [bk], [d_max[k]])[0] == 1.0


lengths = st.floats(0.0, 2.0, allow_subnormal=False)


@settings(max_examples=150, deadline=None)
@given(delta=lengths, a=lengths, b=lengths, dim=st.sampled_from([2, 3]), seed=st.integers(0, 99))
def test_cdf_is_a_distribution_function(
    delta: float, a: float, b: float, dim: int, seed: int
) -> None:
    lo, hi = (float(x[0]) for x in ball_distance_interval([delta], [a], [b]))
    rng = np.random.default_rng(seed)
    r = np.sort(np.concatenate([np.linspace(lo - 0.1, hi + 0.1, 60), rng.uniform(lo, hi, 20)]))
    r = np.concatenate([r, [hi, np.inf]])
    f = ball_distance_cdf(np.full(1, delta), np.full(1, a), np.full(1, b), r[None, :], dim=dim)[0]
    assert np.all((f >= 0.0) & (f <= 1.0))
    # Exact up to rounding in 3-D; the 2-D quadrature carries errors up to ~1e-8.
    assert np.all(np.diff(f[:-2]) >= (-1e-12 if dim == 3 else -2e-8))
    assert f[-1] == 1.0 and f[-2] == 1.0  # F(d_max) = F(inf) = 1
    assert np.all(f[r < lo] == 0.0) and np.all(f[r < 0.0] == 0.0)
    swapped = ball_distance_cdf([delta], [b], [a], r[None, :], dim=dim)[0]
    np.testing.assert_array_equal(f, swapped)


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), dim=st.sampled_from([2, 3]))
def test_pairs_are_independent_in_a_batch(seed: int, dim: int) -> None:
    rng = np.random.default_rng(seed)
    m = 12
    delta, a, b = rng.uniform(0, 1.5, m), rng.uniform(0, 0.6, m), rng.uniform(0, 0.6, m)
    a[rng.random(m) < 0.2] = 0.0
    b[rng.random(m) < 0.4] = 0.0  # with a = 0 too: two points, which skip the quadrature
    delta[rng.random(m) < 0.2] = 0.0
    r = rng.uniform(0, 2.5, (m, 3))
    batch = ball_distance_cdf(delta, a, b, r, dim=dim)
    single = np.array(
        [
            ball_distance_cdf(delta[k : k + 1], a[k : k + 1], b[k : k + 1], r[k : k + 1], dim)[0]
            for k in range(m)
        ]
    )
    np.testing.assert_allclose(batch, single, rtol=0, atol=1e-15)
    # r of shape (m,) gives the first column of the (m, q) answer.
    np.testing.assert_allclose(
        ball_distance_cdf(delta, a, b, r[:, 0], dim), batch[:, 0], atol=1e-15
    )


def test_shapes_and_empty_input() -> None:
    r = np.broadcast_to(np.array([0.5, 0.8, 1.0]), (2, 3))  # read-only view, as callers pass
    assert ball_distance_cdf([0.8, 0.1], [0.25, 0.2], [0.25, 0.0], r).shape == (2, 3)
    assert ball_distance_cdf([], [], [], np.empty((0, 3))).shape == (0, 3)
    assert ball_distance_cdf([], [], [], np.empty(0)).shape == (0,)
    np.testing.assert_array_equal(
        ball_distance_cdf([1.0, 1.0], [0.3, 0.3], [0.2, 0.2], [-1.0, np.inf]), [0.0, 1.0]
    )


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (([1.0], [-0.1], [0.2], [0.5]), "a"),
        (([1.0], [0.1], [np.nan], [0.5]), "b"),
        (([np.inf], [0.1], [0.2], [0.5]), "delta"),
        (([-1.0], [0.1], [0.2], [0.5]), "delta"),
        (([1.0, 2.0], [0.1], [0.2], [0.5]), "delta"),
        (([[1.0]], [0.1], [0.2], [0.5]), "delta"),
        (([1.0], [0.1], [0.2], [0.5, 0.6]), "r"),
        (([1.0], [0.1], [0.2], [[[0.5]]]), "r"),
        (([1.0], [0.1], [0.2], [np.nan]), "r"),
    ],
)
def test_invalid_input_is_rejected(args: tuple[object, ...], field: str) -> None:
    with pytest.raises(InvalidProblemError) as err:
        ball_distance_cdf(*args)  # type: ignore[arg-type]
    assert err.value.field == field


def test_invalid_dimension_is_rejected() -> None:
    with pytest.raises(InvalidProblemError) as err:
        ball_distance_cdf([1.0], [0.1], [0.2], [0.5], dim=4)
    assert err.value.field == "dim"
    with pytest.raises(InvalidProblemError):
        ball_distance_interval([1.0], [0.1, 0.2], [0.2])
