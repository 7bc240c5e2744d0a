"""The numba kernels and the pure-numpy twins of the distance CDF and distance bounds agree.

The twins follow the kernels operation by operation (same candidates in the same order,
same starts, iteration rules and stopping tests), so the backends are compared to tight
tolerances (1e-12 for the CDF, 1e-9 for the bounds); the bounds of the twin are also checked
for soundness against ball-pair bounds and sampled point pairs, which need no kernel.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from solvers._graph_kernels import NUMBA_AVAILABLE
from solvers.errors import InvalidProblemError
from solvers.geometry import PackedRegions, Region, pack_regions
from solvers.scores._bounds_numpy import faces_numpy
from solvers.scores.bounds import distance_bounds
from solvers.scores.bounds_kernels import FEAS_TOL, _faces
from solvers.scores.intersections import smoothed_distance_cdf

Arr = NDArray[np.float64]

needs_numba = pytest.mark.skipif(not NUMBA_AVAILABLE, reason="compares against numba")

KINDS = ("balls", "thin", "tiny", "nested", "point")


def _vector(draw: st.DrawFn, dim: int, size: float) -> Arr:
    return np.array([draw(st.floats(-size, size)) for _ in range(dim)])


def _unit(draw: st.DrawFn, dim: int) -> Arr:
    e = _vector(draw, dim, 1.0)
    n = np.linalg.norm(e)
    return e / n if n > 1e-3 else np.eye(dim)[0]


@st.composite
def region(draw: st.DrawFn, dim: int, anchor: Arr) -> Region:
    """A non-empty intersection of 1-5 balls: every ball contains the point ``p``."""
    kind = draw(st.sampled_from(KINDS))
    p = anchor + _vector(draw, dim, 0.3)
    if kind == "point":
        return Region.ball(p, 0.0)
    if kind == "thin":  # a lens whose spheres nearly only touch
        r1, r2 = draw(st.floats(0.05, 0.6)), draw(st.floats(0.05, 0.6))
        depth = draw(st.sampled_from([1e-2, 1e-5, 1e-8]))
        c2 = p + (r1 + r2) * (1.0 - depth) * _unit(draw, dim)
        return Region(np.stack([p, c2]), np.array([r1, r2]))
    if kind == "nested":  # a ball inside another, possibly a duplicate ball too
        r1 = draw(st.floats(0.05, 0.5))
        shift = draw(st.floats(0.0, 0.2))
        c2 = p + shift * _unit(draw, dim)
        balls = [p, c2] + ([p] if draw(st.booleans()) else [])
        rad = [r1, r1 + shift + draw(st.floats(0.0, 0.3))] + ([r1] if len(balls) == 3 else [])
        return Region(np.stack(balls), np.array(rad))
    size = 1e-6 if kind == "tiny" else 0.4
    k = draw(st.integers(1, 5))
    cen = np.stack([p + _vector(draw, dim, size) for _ in range(k)])
    slack = np.array([draw(st.floats(0.02, 1.0)) * size for _ in range(k)])
    return Region(cen, np.linalg.norm(cen - p, axis=1) + slack)


@st.composite
def team(draw: st.DrawFn) -> tuple[PackedRegions, NDArray[np.int64]]:
    """3-5 regions near each other (overlapping, nested) or far apart, and all their pairs."""
    dim = draw(st.sampled_from([2, 3]))
    regs = []
    for _ in range(draw(st.integers(3, 5))):
        spot = draw(st.sampled_from([0.0, 0.6, 4.0]))
        regs.append(draw(region(dim, spot * _unit(draw, dim))))
    n = len(regs)
    pairs = np.array([(a, b) for a in range(n) for b in range(n) if a != b])
    return pack_regions(regs), pairs


def _samples(packed: PackedRegions, m: int, seed: int) -> Arr:
    """Points around each region's first ball centre (the kernels need no feasibility)."""
    rng = np.random.default_rng(seed)
    spread = packed.radii.min(axis=1)[:, None, None]
    noise = rng.normal(size=(len(packed.radii), m, packed.dim))
    return packed.centres[:, :1, :] + 0.5 * spread * noise


SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@needs_numba
@SETTINGS
@given(data=team(), seed=st.integers(0, 2**16), radii=st.lists(st.floats(0, 6), max_size=5))
def test_cdf_backends_agree(
    data: tuple[PackedRegions, NDArray[np.int64]], seed: int, radii: list[float]
) -> None:
    packed, pairs = data
    pts = _samples(packed, 48, seed)
    lo, hi, _ = distance_bounds(packed, pairs)
    # radii at, just around and between the ends of every pair's distance range
    r = np.concatenate([np.array(radii), lo, hi, lo + 1e-9, hi - 1e-9, 0.5 * (lo + hi)])
    r = np.broadcast_to(r, (len(pairs), len(r)))
    fast = smoothed_distance_cdf(packed, pairs, r, pts, backend="numba")
    twin = smoothed_distance_cdf(packed, pairs, r, pts, backend="numpy")
    np.testing.assert_allclose(twin, fast, rtol=0, atol=1e-12)


def _ball_pair_bounds(packed: PackedRegions, pairs: NDArray[np.int64]) -> tuple[Arr, Arr]:
    """Bounds of the true min / max distance: any ball of A against any ball of B."""
    lo, hi = [], []
    for a, b in pairs:
        ka, kb = packed.n_balls[a], packed.n_balls[b]
        gap = np.linalg.norm(packed.centres[a, :ka, None] - packed.centres[b, None, :kb], axis=2)
        reach = packed.radii[a, :ka, None] + packed.radii[b, None, :kb]
        lo.append(max((gap - reach).max(), 0.0))
        hi.append((gap + reach).min())
    return np.array(lo), np.array(hi)


def _inside_points(packed: PackedRegions, k: int, n: int, rng: np.random.Generator) -> Arr:
    """Points of region k: its first ball's centre pulled towards random ball points."""
    c, r = packed.centres[k, : packed.n_balls[k]], packed.radii[k, : packed.n_balls[k]]
    e = rng.normal(size=(n, packed.dim))
    x = c[0] + r[0] * e / np.linalg.norm(e, axis=1, keepdims=True) * rng.uniform(size=(n, 1))
    d2 = np.sum((x[:, None] - c[None]) ** 2, axis=2)
    return x[np.all(d2 <= r**2, axis=1)]


@needs_numba
@SETTINGS
@given(data=team(), n_directions=st.sampled_from([0, 7, 64]))
def test_bounds_backends_agree_and_twin_is_sound(
    data: tuple[PackedRegions, NDArray[np.int64]], n_directions: int
) -> None:
    packed, pairs = data
    c, r, nb = packed.centres, packed.radii, packed.n_balls.astype(np.int64)
    for fast_face, twin_face in zip(_faces(c, r, nb), faces_numpy(c, r, nb)[3:], strict=True):
        np.testing.assert_array_equal(twin_face, fast_face)
    fast = distance_bounds(packed, pairs, n_directions, backend="numba")
    twin = distance_bounds(packed, pairs, n_directions, backend="numpy")
    for a, b in zip(twin, fast, strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    d_min, d_max, gap = twin
    scale = 1.0 + np.maximum(np.abs(c).max(axis=(1, 2)), r.max(axis=1))
    slack = 2 * FEAS_TOL * np.maximum(scale[pairs[:, 0]], scale[pairs[:, 1]]) + 1e-12
    lower, upper = _ball_pair_bounds(packed, pairs)
    assert np.all(gap >= 0)
    assert np.all(d_min >= lower - slack)
    assert np.all(d_max <= upper + slack)
    assert np.all(d_max >= d_min)
    rng = np.random.default_rng(0)
    pts = [_inside_points(packed, k, 200, rng) for k in range(len(packed.radii))]
    for row, (a, b) in enumerate(pairs):
        if len(pts[a]) and len(pts[b]):
            dist = np.linalg.norm(pts[a][:, None] - pts[b][None], axis=2)
            assert d_min[row] - gap[row] <= dist.min() + slack[row]
            assert d_max[row] >= d_min[row]


def test_backend_names_are_checked() -> None:
    packed = pack_regions([Region.ball([0.0, 0.0], 0.5), Region.ball([2.0, 0.0], 0.5)])
    pairs = np.array([[0, 1]])
    pts = _samples(packed, 4, 0)
    with pytest.raises(InvalidProblemError, match="backend"):
        distance_bounds(packed, pairs, backend="fortran")
    with pytest.raises(InvalidProblemError, match="backend"):
        smoothed_distance_cdf(packed, pairs, np.array([1.0]), pts, backend="")
    lo, hi, _ = distance_bounds(packed, pairs, backend="numpy")  # the ball-pair interval
    np.testing.assert_allclose([lo[0], hi[0]], [1.0, 3.0], atol=1e-12)


_NO_NUMBA = textwrap.dedent(
    """
    import sys
    sys.modules["numba"] = None  # importing numba now raises ImportError
    import numpy as np
    import solvers
    from solvers._graph_kernels import NUMBA_AVAILABLE
    from solvers.errors import InvalidProblemError
    from solvers.geometry import PackedRegions
    from solvers.scores.bounds import distance_bounds
    from solvers.scores.intersections import smoothed_distance_cdf

    assert not NUMBA_AVAILABLE
    d = np.load(sys.argv[1])
    regs = PackedRegions(d["centres"], d["radii"], d["n_balls"])
    for call in (
        lambda: distance_bounds(regs, d["pairs"], backend="numba"),
        lambda: smoothed_distance_cdf(regs, d["pairs"], d["r"], d["pts"], backend="numba"),
    ):
        try:
            call()
        except InvalidProblemError as err:
            assert err.field == "backend", err
        else:
            raise AssertionError("backend='numba' without numba must fail")
    lo, hi, gap = distance_bounds(regs, d["pairs"])
    cdf = smoothed_distance_cdf(regs, d["pairs"], d["r"], d["pts"])
    np.savez(sys.argv[2], lo=lo, hi=hi, gap=gap, cdf=cdf)
    """
)


@needs_numba
def test_without_numba_the_public_functions_give_the_numba_numbers(tmp_path: Path) -> None:
    rng = np.random.default_rng(7)
    regs = [Region.ball([0.2, 0.1, 0.0], 0.0)]
    for k in range(11):  # balls, lenses and 3-ball regions, some overlapping
        p = rng.uniform(-1.5, 1.5, size=3)
        cen = p + rng.uniform(-0.3, 0.3, size=(1 + k % 3, 3))
        rad = np.linalg.norm(cen - p, axis=1) + rng.uniform(0.05, 0.4, size=len(cen))
        regs.append(Region(cen, rad))
    packed = pack_regions(regs)
    pairs = np.array([(a, b) for a in range(12) for b in range(12) if a < b])
    pts = _samples(packed, 64, 1)
    r = np.linspace(0.0, 4.0, 9)
    src = tmp_path / "in.npz"
    out = tmp_path / "out.npz"
    c, rad, nb = packed.centres, packed.radii, packed.n_balls
    np.savez(src, centres=c, radii=rad, n_balls=nb, pairs=pairs, pts=pts, r=r)
    subprocess.run([sys.executable, "-c", _NO_NUMBA, str(src), str(out)], check=True, timeout=120)
    got = np.load(out)
    lo, hi, gap = distance_bounds(packed, pairs, backend="numba")
    cdf = smoothed_distance_cdf(packed, pairs, r, pts, backend="numba")
    np.testing.assert_allclose(got["cdf"], cdf, rtol=0, atol=1e-12)
    for name, ref in (("lo", lo), ("hi", hi), ("gap", gap)):
        np.testing.assert_allclose(got[name], ref, rtol=0, atol=1e-9)
