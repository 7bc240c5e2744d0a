"""Tests of the link cost model and of the Theorem 1 error bound."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from solvers.errors import InvalidProblemError
from solvers.model import error_bound, link_cost, total_cost

finite = st.floats(allow_nan=False, allow_infinity=False)


def scalar_cost(d: float, R: float, rho_m: float, c_max: float) -> float:
    """The piecewise definition of eq. "cost distance", one case at a time."""
    if d > R:
        return math.inf
    if d <= rho_m * R:
        return 0.0
    return c_max * (d - rho_m * R)


# --- link cost -----------------------------------------------------------------------------


@given(
    st.lists(st.floats(0.0, 50.0), min_size=1, max_size=20),
    st.floats(0.01, 20.0),
    st.floats(0.001, 0.999),
    st.floats(0.01, 100.0),
)
def test_link_cost_matches_piecewise_definition(
    distances: list[float], R: float, rho_m: float, c_max: float
) -> None:
    got = link_cost(distances, R, rho_m, c_max)
    want = [scalar_cost(d, R, rho_m, c_max) for d in distances]
    assert got.shape == (len(distances),)
    for g, w in zip(got.tolist(), want, strict=True):
        if math.isinf(w):
            assert math.isinf(g) and g > 0
        else:
            assert g == pytest.approx(w, rel=1e-12, abs=1e-12)


def test_link_cost_boundaries() -> None:
    R, rho, c = 2.0, 0.25, 3.0
    assert float(link_cost(rho * R, R, rho, c)) == 0.0
    assert float(link_cost(R, R, rho, c)) == pytest.approx(c * (1 - rho) * R)  # still finite
    assert math.isinf(float(link_cost(np.nextafter(R, 3.0), R, rho, c)))
    assert np.all(np.isinf(link_cost([2.5, 10.0, 1e9], R, rho, c)))
    # continuous and non-decreasing on [0, R]
    d = np.linspace(0.0, R, 2001)
    cost = link_cost(d, R, rho, c)
    assert np.all(np.diff(cost) >= 0)
    assert np.max(np.abs(np.diff(cost))) <= c * (d[1] - d[0]) * (1 + 1e-12)
    assert link_cost(np.ones((2, 3)), R, rho, c).shape == (2, 3)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"R": 0.0}, "R"),
        ({"R": -1.0}, "R"),
        ({"R": math.nan}, "R"),
        ({"R": math.inf}, "R"),
        ({"rho_m": 0.0}, "rho_m"),
        ({"rho_m": 1.0}, "rho_m"),
        ({"rho_m": math.nan}, "rho_m"),
        ({"c_max": 0.0}, "c_max"),
        ({"c_max": math.inf}, "c_max"),
        ({"distance": [-0.1]}, "distance"),
        ({"distance": [math.nan]}, "distance"),
        ({"distance": [math.inf]}, "distance"),
    ],
)
def test_link_cost_validation(kwargs: dict[str, object], field: str) -> None:
    args: dict[str, object] = {"distance": [0.5], "R": 1.0, "rho_m": 0.5, "c_max": 1.0}
    args.update(kwargs)
    with pytest.raises(InvalidProblemError) as info:
        link_cost(**args)  # type: ignore[arg-type]
    assert info.value.field == field


def test_total_cost() -> None:
    d = [0.1, 0.6, 0.9]
    assert total_cost(d, True, 1.0, 0.5, 2.0) == pytest.approx(0.2 + 0.8)
    assert total_cost(d, False, 1.0, 0.5, 2.0) == math.inf
    assert total_cost([0.1, 1.2], True, 1.0, 0.5, 2.0) == math.inf
    assert total_cost([], True, 1.0, 0.5, 2.0) == 0.0
    with pytest.raises(InvalidProblemError):
        total_cost([0.1], False, -1.0, 0.5, 2.0)  # parameters are checked even if disconnected


# --- error bound ---------------------------------------------------------------------------


@given(st.floats(0.5001, 50.0), st.floats(0.0, 10.0), st.floats(0.0, 100.0))
def test_error_bound_matches_formula(gain: float, d_m: float, dt: float) -> None:
    x = (gain - 0.5) * dt
    # the direct formula cancels for tiny x; there 1 - exp(-x) = x (1 - x/2) to O(x^3)
    one_minus = 1.0 - math.exp(-x) if x > 1e-5 else x * (1.0 - x / 2.0)
    want = math.sqrt(2.0 * one_minus / (2.0 * gain - 1.0)) * d_m
    assert float(error_bound(dt, gain, d_m)) == pytest.approx(want, rel=1e-9, abs=1e-300)


def test_error_bound_shape_and_limits() -> None:
    t = np.linspace(0.0, 40.0, 401)
    eps = error_bound(t, 1.5, 0.3)
    assert eps[0] == 0.0
    assert np.all(np.diff(eps) >= 0)
    assert np.all(np.diff(eps[:100]) > 0)
    assert eps[-1] == pytest.approx(0.3 * math.sqrt(2.0 / 2.0), rel=1e-8)
    assert np.all(error_bound(t, 1.5, 0.0) == 0.0)
    # near lambda = 1/2 the bound tends to d_M sqrt(dt) (no cancellation trouble)
    assert float(error_bound(4.0, 0.5 + 1e-12, 1.0)) == pytest.approx(2.0, rel=1e-6)


@pytest.mark.parametrize(
    ("gain", "d_m", "dt", "field"),
    [
        (0.5, 1.0, 1.0, "gain"),
        (0.2, 1.0, 1.0, "gain"),
        (math.nan, 1.0, 1.0, "gain"),
        (1.0, -0.1, 1.0, "disturbance_bound"),
        (1.0, math.inf, 1.0, "disturbance_bound"),
        (1.0, 1.0, -1.0, "dt"),
        (1.0, 1.0, math.nan, "dt"),
        (1.0, 1.0, math.inf, "dt"),
    ],
)
def test_error_bound_validation(gain: float, d_m: float, dt: float, field: str) -> None:
    with pytest.raises(InvalidProblemError) as info:
        error_bound(dt, gain, d_m)
    assert info.value.field == field


# --- Theorem 1, checked on simulated closed loops ---------------------------------------------
#
# Closed loop x' = F(t, x) + d(t, x) with F(t, x) = A e - kappa |e|^2 e + x_r'(t), e = x - x_r(t),
# A = -lambda I + S (S skew-symmetric). Then (x - x_r).(F(x) - F(x_r)) = -lambda|e|^2 -
# kappa|e|^4 <= -lambda|e|^2 (Assumption 1), and x_r' = F(t, x_r). Nominal and disturbed
# solutions both start at x_r(0) and are integrated with the same RK4 scheme.


def reference(t: float, dim: int) -> tuple[np.ndarray, np.ndarray]:
    w = np.array([0.7, 1.3, 0.4])[:dim]
    pos = np.array([1.0, -2.0, 0.5])[:dim] + 0.3 * t + np.sin(w * t)
    vel = 0.3 + w * np.cos(w * t)
    return pos, vel


def simulate(
    gains: np.ndarray,
    kappas: np.ndarray,
    spins: np.ndarray,
    d_m: np.ndarray,
    kinds: list[str],
    dim: int,
    t_end: float,
    h: float,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Errors |phi_0(t) - phi_d(t)| on the grid for a batch of closed loops."""
    rng = np.random.default_rng(seed)
    b = len(gains)
    skew = np.zeros((b, dim, dim))
    skew[:, 0, 1], skew[:, 1, 0] = spins, -spins
    a_mat = skew - gains[:, None, None] * np.eye(dim)
    switch = 0.1
    table = rng.normal(size=(int(t_end / switch) + 2, b, dim))
    table *= rng.uniform(0.0, 1.0, size=(*table.shape[:2], 1)) / np.linalg.norm(
        table, axis=-1, keepdims=True
    )
    fixed = rng.normal(size=(b, dim))
    fixed /= np.linalg.norm(fixed, axis=1, keepdims=True)
    code = np.array([["push", "smooth", "random", "none"].index(k) for k in kinds])

    def disturbance(t: float, x: np.ndarray) -> np.ndarray:
        e = x - reference(t, dim)[0]
        ne = np.linalg.norm(e, axis=1, keepdims=True)
        push = np.where(ne > 1e-300, e / np.where(ne > 0, ne, 1.0), fixed)
        s = np.array([np.sin(2.1 * t), np.cos(1.3 * t), np.sin(0.5 * t + 1.0)])[:dim]
        smooth = np.broadcast_to(s / max(np.linalg.norm(s), 1.0), (b, dim))
        rand = table[int(t / switch)]
        out = np.select(
            [code[:, None] == 0, code[:, None] == 1, code[:, None] == 2],
            [push, smooth, rand],
            0.0,
        )
        return out * d_m[:, None]

    def field(t: float, x: np.ndarray, disturbed: bool) -> np.ndarray:
        xr, vr = reference(t, dim)
        e = x - xr
        f = np.einsum("bij,bj->bi", a_mat, e) - kappas[:, None] * np.sum(e * e, 1)[:, None] * e
        f = f + vr
        return f + disturbance(t, x) if disturbed else f

    n_steps = round(t_end / h)
    x0 = np.broadcast_to(reference(0.0, dim)[0], (b, dim)).copy()
    states = {False: x0.copy(), True: x0.copy()}
    errors = np.zeros((n_steps + 1, b))
    for k in range(n_steps):
        t = k * h
        for disturbed, x in states.items():
            k1 = field(t, x, disturbed)
            k2 = field(t + h / 2, x + h / 2 * k1, disturbed)
            k3 = field(t + h / 2, x + h / 2 * k2, disturbed)
            k4 = field(t + h, x + h * k3, disturbed)
            states[disturbed] = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        errors[k + 1] = np.linalg.norm(states[True] - states[False], axis=1)
    return np.arange(n_steps + 1) * h, errors


@pytest.mark.parametrize("dim", [2, 3])
def test_theorem1_bound_holds_and_is_not_vacuous(dim: int) -> None:
    gains, kappas, spins, d_ms, kinds = [], [], [], [], []
    for lam in (0.55, 0.8, 1.0, 2.0, 5.0):
        for kind in ("push", "smooth", "random", "none"):
            for kappa, spin in ((0.0, 0.0), (0.5, 2.0)):
                gains.append(lam)
                kappas.append(kappa)
                spins.append(spin)
                d_ms.append(0.3 if kind == "random" else 1.0)
                kinds.append(kind)
    g, kap, sp, dm = (np.array(v) for v in (gains, kappas, spins, d_ms))
    t, err = simulate(g, kap, sp, dm, kinds, dim, t_end=10.0, h=2e-3, seed=dim)
    bound = np.stack([error_bound(t, lam, d) for lam, d in zip(g, dm, strict=True)], axis=1)
    assert np.all(err <= bound + 1e-9), float(np.max(err - bound))
    push = np.array([k == "push" for k in kinds])
    linear = (kap == 0.0) & push
    # Integrator check: pushing along e gives |e|' = -lambda |e| + d_M exactly, whatever S.
    exact = (1.0 - np.exp(-np.outer(t, g))) / g * dm
    assert np.max(np.abs(err[:, linear] - exact[:, linear])) < 1e-8
    # Not vacuous: pushing along e gets close to the bound. The analytic ratio
    # |e|/eps tends to sqrt(lambda - 1/2)/lambda (0.707 at lambda = 1) and peaks higher,
    # near 0.89, for lambda close to 1/2 where eps converges slowly.
    ratio = np.max(err[1:] / bound[1:], axis=0)
    exact_ratio = np.max(exact[1:] / bound[1:], axis=0)
    assert np.allclose(ratio[linear], exact_ratio[linear], atol=1e-6)
    assert np.all(ratio[linear & (g == 1.0)] > 0.70)
    assert np.max(ratio) > 0.85
    assert np.all(err[:, np.array([k == "none" for k in kinds])] == 0.0)


@settings(max_examples=15)
@given(
    st.floats(0.51, 4.0),
    st.floats(0.05, 2.0),
    st.floats(-3.0, 3.0),
    st.sampled_from(["push", "smooth", "random"]),
    st.integers(0, 2**16),
)
def test_theorem1_random_systems(
    gain: float, d_m: float, spin: float, kind: str, seed: int
) -> None:
    one = np.array
    t, err = simulate(
        one([gain]),
        one([0.2]),
        one([spin]),
        one([d_m]),
        [kind],
        3,
        t_end=3.0,
        h=1e-2,
        seed=seed,
    )
    assert np.all(err[:, 0] <= error_bound(t, gain, d_m) + 1e-9)


def test_statement_form_of_theorem1_is_violated() -> None:
    """Why the proof's eps(dt) is used: the printed statement fails for small d_M."""
    g, d_m = 1.0, 0.1
    t, err = simulate(
        np.array([g]), np.array([0.0]), np.array([0.0]), np.array([d_m]), ["push"], 2, 6.0, 5e-3
    )
    statement = math.sqrt(2.0) / (2 * g - 1) * d_m**2 * (1 - np.exp(-(g - 0.5) * t))
    assert np.any(err[:, 0] > statement + 1e-3)
    assert np.all(err[:, 0] <= error_bound(t, g, d_m) + 1e-12)
