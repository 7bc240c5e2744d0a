"""Oriented-box proposals for sampling small or thin intersections of three or more balls.

References are independent of the code under test: extents and support values maximised by
scipy's SLSQP, a midpoint quadrature of the volume of three balls over their common plane,
closed-form lens volumes, and plain rejection from an axis-aligned box (computed by SLSQP) in
a frame where the region is aligned, rotated afterwards. Then properties of the sampler on
regions of every kind (containment, the cap heights against the cap-size formula, the lens map
on the faces of the unit cube), and that it needs no numba: the sampler is numpy only.
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy import optimize, stats

from solvers.errors import InvalidProblemError
from solvers.geometry import Region, pack_regions
from solvers.scores.planning import KIND_BALL, KIND_LENS, KIND_REJECT, _cap_size, plan_regions
from solvers.scores.proposals import box_proposals, support_bounds
from solvers.scores.sampling import (
    MIN_ACCEPTANCE,
    _cap_heights,
    _lens_frames,
    _map_proposals,
    _Proposals,
    sample_regions,
)

Arr = NDArray[np.float64]


def rotation(seed: int, dim: int) -> Arr:
    q, rr = np.linalg.qr(np.random.default_rng(seed).normal(size=(dim, dim)))
    q = q * np.sign(np.diag(rr))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def triangle(dim: int, side: float, radius: float) -> tuple[Arr, Arr]:
    """Centres on an equilateral triangle whose circumcentre is the origin, equal radii."""
    ang = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    c = side / np.sqrt(3) * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    if dim == 3:
        c = np.hstack([c, np.zeros((3, 1))])
    return c, np.full(3, radius)


# The regions that the lens proposal could not sample: a needle of three unit balls in 3-D
# (side just under sqrt(3): acceptance about 7e-9) and a tiny triangle of three discs in 2-D.
NEEDLE = triangle(3, np.sqrt(3) * (1 - 1e-4), 1.0)
SPECK = triangle(2, np.sqrt(3) * (1 - 1e-3), 1.0)
CASES = {"needle3": (NEEDLE, 3), "speck2": (SPECK, 2)}


def placed(case: tuple[Arr, Arr], dim: int, seed: int = 7) -> tuple[Region, Arr, Arr]:
    """The case rotated and shifted (so that no frame of the code is the canonical one)."""
    c, r = case
    q = rotation(seed, dim)
    shift = np.random.default_rng(seed + 1).normal(size=dim)
    return Region(c @ q.T + shift, r), q, shift


def slsqp_max(c: Arr, r: Arr, u: Arr, x0: Arr, scale: float) -> float:
    """max u·x over the intersection (a lower bound, attained by a point of it), by SLSQP in
    units of ``scale`` around a point x0 of it."""
    minimize: Any = optimize.minimize  # the stubs' overloads do not cover dict constraints
    res = minimize(
        lambda z: -u @ z,
        np.zeros(len(u)),
        jac=lambda z: -u,
        method="SLSQP",
        constraints=[
            {
                "type": "ineq",
                "fun": lambda z: (r**2 - np.sum((x0 + scale * z - c) ** 2, axis=1)) / scale**2,
                "jac": lambda z: -2 * (x0 + scale * z - c) / scale,
            }
        ],
        options={"ftol": 1e-15, "maxiter": 500},
    )
    # SLSQP may end slightly outside: pull back towards x0 onto K, so that u·x <= h(u).
    step = scale * res.x
    a = x0 - c
    ad, dd = a @ step, step @ step
    t = (-ad + np.sqrt(np.maximum(ad**2 - dd * (np.sum(a * a, axis=1) - r**2), 0.0))) / dd
    x = x0 + min(1.0, float(t.min())) * (1 - 1e-9) * step
    assert np.all(np.linalg.norm(x - c, axis=1) <= r * (1 + 1e-15))  # in K up to rounding
    return float(u @ x)


def lens_volume(c1: Arr, r1: float, c2: Arr, r2: float) -> float:
    """Volume of a 3-D lens of two overlapping balls (two caps)."""
    d = float(np.linalg.norm(c2 - c1))
    h1 = (r2 - r1 + d) * (r2 + r1 - d) / (2 * d)
    h2 = (r1 - r2 + d) * (r1 + r2 - d) / (2 * d)
    return float(np.pi / 3 * (h1**2 * (3 * r1 - h1) + h2**2 * (3 * r2 - h2)))


def disc_lens_area(d: float, r: float) -> float:
    return float(2 * r * r * np.arccos(d / (2 * r)) - d / 2 * np.sqrt(4 * r * r - d * d))


def canonical_box(c: Arr, r: Arr, x0: Arr, scale: float) -> tuple[Arr, Arr]:
    """Axis-aligned box around the intersection (SLSQP extents, widened by 1% per side)."""
    eye = np.eye(c.shape[1])
    hi = np.array([slsqp_max(c, r, e, x0, scale) for e in eye])
    lo = -np.array([slsqp_max(c, r, -e, x0, scale) for e in eye])
    pad = 0.01 * (hi - lo)
    return lo - pad, hi + pad


def reference_sample(c: Arr, r: Arr, box: tuple[Arr, Arr], n: int, seed: int) -> Arr:
    rng = np.random.default_rng(seed)
    out, got = [], 0
    while got < n:
        x = rng.uniform(box[0], box[1], size=(4 * n, c.shape[1]))
        x = x[np.all(np.sum((x[:, None] - c) ** 2, axis=-1) <= r**2, axis=1)]
        out.append(x)
        got += len(x)
    return np.concatenate(out)[:n]


def test_constructed_regions_were_beyond_the_lens_and_now_sample() -> None:
    c, r = NEEDLE
    vol = three_ball_volume(c, r, 800)[0]
    assert vol / lens_volume(c[0], 1.0, c[1], 1.0) < MIN_ACCEPTANCE  # the old proposal
    cs, rs = SPECK
    d = float(np.linalg.norm(cs[0] - cs[1]))
    area = reference_area(cs, rs)
    assert area / disc_lens_area(d, 1.0) < MIN_ACCEPTANCE
    for case, dim in CASES.values():
        reg, _, _ = placed(case, dim)
        x = sample_regions(pack_regions([reg]), 4096, seed=3)[0]
        assert np.all(reg.contains(x, tol=1e-13))
    # The case the lens proposal used to refuse, at one part in 1e7.
    thin = Region(*triangle(3, 1.0, (1 + 1e-7) / np.sqrt(3)))
    x = sample_regions(pack_regions([thin]), 1024, seed=1)[0]
    assert np.all(thin.contains(x, tol=1e-14))
    assert np.ptp(x[:, 2]) > 0.5 * 2 * np.sqrt(2e-7 / 3)  # it spans the needle's length


def reference_area(c: Arr, r: Arr) -> float:
    """Area of a small 2-D intersection by a fine midpoint grid over its SLSQP box."""
    lo, hi = canonical_box(c, r, np.zeros(2), 1e-3)
    n = 1500
    g = [lo[k] + (hi[k] - lo[k]) * (np.arange(n) + 0.5) / n for k in range(2)]
    x = np.stack(np.meshgrid(*g, indexing="ij"), axis=-1).reshape(-1, 2)
    inside = np.all(np.sum((x[:, None] - c) ** 2, axis=-1) <= r**2, axis=1)
    return float(inside.mean() * np.prod(hi - lo))


def three_ball_volume(c: Arr, r: Arr, n: int) -> tuple[float, float]:
    """Volume of three balls centred in the plane z = 0: midpoint rule of the height
    ``2 min_i sqrt(r_i^2 - |p - c_i|^2)`` over the plane; error estimated by halving n."""
    lo, hi = canonical_box(c[:, :2], r, np.zeros(2), 1e-4)

    def rule(m: int) -> float:
        g = [lo[k] + (hi[k] - lo[k]) * (np.arange(m) + 0.5) / m for k in range(2)]
        p = np.stack(np.meshgrid(*g, indexing="ij"), axis=-1).reshape(-1, 1, 2)
        slack = np.min(r**2 - np.sum((p - c[:, :2]) ** 2, axis=-1), axis=1)
        return float(np.sum(2 * np.sqrt(np.maximum(slack, 0.0))) * np.prod(hi - lo) / m**2)

    fine = rule(n)
    return fine, abs(fine - rule(n // 2))


def test_box_volume_by_acceptance_matches_quadrature() -> None:
    """Uniform points of the box accepted by the balls estimate vol(K): if the box missed a
    part of K, or its volume were wrong, the estimate would disagree with the quadrature."""
    c, r = NEEDLE
    vol, quad_err = three_ball_volume(c, r, 800)
    reg, _, _ = placed(NEEDLE, 3)
    p = pack_regions([reg])
    box = box_proposals(p.centres, p.radii, p.n_balls)
    n = 1 << 20
    y = np.random.default_rng(11).uniform(box.lo[0], box.hi[0], size=(n, 3))
    x = box.origin[0] + y @ box.frame[0]
    frac = float(reg.contains(x, tol=0.0).mean())
    box_vol = float(np.prod(box.hi[0] - box.lo[0]))
    assert box.volume[0] == pytest.approx(box_vol)
    est, sd = frac * box_vol, box_vol * np.sqrt(frac * (1 - frac) / n)
    assert frac > 0.1  # a tight box, not merely a valid one
    assert abs(est - vol) <= 5 * sd + 5 * quad_err


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("qmc", [True, False])
def test_thin_samples_match_an_independent_reference(name: str, qmc: bool) -> None:
    case, dim = CASES[name]
    reg, q, shift = placed(case, dim)
    n, n_ref = 1 << 14, 1 << 16
    x = sample_regions(pack_regions([reg]), n, seed=5, qmc=qmc)[0]
    assert np.all(reg.contains(x, tol=1e-13))
    c, r = case
    box = canonical_box(c, r, np.zeros(dim), 1e-4)
    ref = reference_sample(c, r, box, n_ref, seed=6)
    local = (x - shift) @ q  # back to the canonical frame
    sd = ref.std(axis=0)
    se = np.sqrt(1 / n + 1 / n_ref)
    assert np.all(np.abs(local.mean(axis=0) - ref.mean(axis=0)) <= 5 * sd * se)
    # Var of a sample covariance entry <= E[x_i^2 x_j^2]/n, bounded via the reference.
    cen = ref - ref.mean(axis=0)
    fourth = np.sqrt(np.mean(cen[:, :, None] ** 2 * cen[:, None, :] ** 2, axis=0))
    assert np.all(np.abs(np.cov(local.T) - np.cov(ref.T)) <= 5 * fourth * se)
    dirs = np.vstack([np.eye(dim), np.ones(dim) / np.sqrt(dim)])
    for u in dirs:  # Kolmogorov-Smirnov on projections, alpha 1e-3 each
        assert stats.ks_2samp(local @ u, ref @ u).pvalue > 1e-3


def random_region(data: st.DataObject, dim: int, k: int) -> tuple[Arr, Arr, Arr]:
    """Balls around a common point p (so the intersection is non-empty), or a thin triangle."""
    seed = data.draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    if k == 3 and data.draw(st.booleans()):
        eps = 10.0 ** data.draw(st.floats(-5, -2))
        c, r = triangle(dim, np.sqrt(3) * (1 - eps), 1.0)
        q = rotation(seed, dim)
        shift = rng.normal(size=dim)
        return c @ q.T + shift, r * rng.uniform(1.0, 1.0 + eps / 10, size=3), shift
    p = rng.normal(size=dim)
    c = p + rng.normal(size=(k, dim)) * rng.uniform(0.2, 1.0)
    r = np.linalg.norm(c - p, axis=1) + rng.uniform(0.002, 0.3, size=k)
    return c, r, p


@given(st.data(), st.sampled_from([(3, 3), (3, 4), (2, 3), (2, 4), (3, 6), (2, 5)]))
@settings(max_examples=50, deadline=None)
def test_box_contains_the_region_and_is_tight(data: st.DataObject, shape: tuple) -> None:
    dim, k = shape
    c, r, x0 = random_region(data, dim, k)
    p = pack_regions([Region(c, r)])
    box = box_proposals(p.centres, p.radii, p.n_balls)
    assert np.isfinite(box.volume[0])
    f, o, lo, hi = box.frame[0], box.origin[0], box.lo[0], box.hi[0]
    np.testing.assert_allclose(f @ f.T, np.eye(dim), atol=1e-12)
    width = hi - lo
    for j in range(dim):
        top = slsqp_max(c, r, f[j], x0, width[j]) - f[j] @ o
        bottom = -slsqp_max(c, r, -f[j], x0, width[j]) - f[j] @ o
        assert bottom >= lo[j] and top <= hi[j]  # contains the extremes (points of K)
        if k <= 4:  # exact support values (beyond, the box is valid but may be loose)
            assert max(hi[j] - top, bottom - lo[j]) <= 1e-6 * width[j] + 1e-12
    # Independent points of K (rejection from the bounding box of the balls) lie in the box.
    lo_b, hi_b = np.max(c - r[:, None], axis=0), np.min(c + r[:, None], axis=0)
    pts = np.random.default_rng(0).uniform(lo_b, hi_b, size=(20000, dim))
    pts = pts[np.all(np.linalg.norm(pts[:, None] - c, axis=-1) <= r, axis=1)]
    y = (pts - o) @ f.T
    assert np.all((y >= lo) & (y <= hi))


@given(st.data(), st.sampled_from([(3, 4), (3, 6), (2, 6)]))
@settings(max_examples=25, deadline=None)
def test_support_bounds_are_valid_and_exact_up_to_four_balls(
    data: st.DataObject, shape: tuple
) -> None:
    dim, k = shape
    c, r, x0 = random_region(data, dim, k)
    u = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1))).normal(size=(6, dim))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    h = support_bounds(c[None], r[None], np.array([k]), np.zeros((1, dim)), u[None])[0]
    size = float(r.min())
    for j in range(len(u)):
        best = slsqp_max(c, r, u[j], x0, size)
        assert h[j] >= best - 1e-9
        if k <= 4:
            assert h[j] <= best + 1e-7


def test_mixed_kinds_are_deterministic_and_inside() -> None:
    regions = [
        placed(NEEDLE, 3)[0],
        Region(*triangle(3, 1.0, 0.7)),  # a fat 3-ball region
        Region(np.array([[0.0, 0, 0], [0.5, 0, 0]]), np.array([0.4, 0.4])),  # a lens
        Region.ball([1.0, 2.0, 3.0], 0.5),
        Region(np.array([[0, 0, 0], [0.5, 0, 0], [0.2, 0.4, 0], [0.2, 0.1, 0.4]]), np.full(4, 0.5)),
    ]
    packed = pack_regions(regions)
    for qmc in (True, False):
        a = sample_regions(packed, 256, seed=4, qmc=qmc)
        assert np.array_equal(a, sample_regions(packed, 256, seed=4, qmc=qmc))
        assert not np.array_equal(a, sample_regions(packed, 256, seed=5, qmc=qmc))
        for k, reg in enumerate(regions):
            assert np.all(reg.contains(a[k], tol=1e-12))


# Regions of every kind the sampler meets, for the properties below: balls around a common
# point, thin lenses, needles (with extra balls), tiny regions far from the origin, and lenses
# cut by huge balls (which the lens proposal fills better than a box).
REGION_KINDS = ("generic", "thin_lens", "needle", "tiny", "fat")


def build(kind: str, seed: int, dim: int, k: int) -> Region:
    """A region of that kind with about k balls, rotated and shifted."""
    rng = np.random.default_rng(seed)
    if kind in ("generic", "tiny"):  # k balls around the origin, some of them just reaching it
        off = rng.normal(size=(k, dim)) * rng.uniform(0.2, 2.0, size=(k, 1))
        c, r = off, np.linalg.norm(off, axis=1) * (1 + 10.0 ** rng.uniform(-3, 0, size=k)) + 1e-3
        if kind == "tiny":
            s = 10.0 ** rng.uniform(-9, -3)
            c, r = c * s, r * s
    elif kind == "thin_lens":
        ra, rb = rng.uniform(0.3, 2.0, size=2)
        axis = np.eye(dim)[0] * (ra + rb) * (1 - 10.0 ** rng.uniform(-6, -2))
        c, r = np.stack([np.zeros(dim), axis]), np.array([ra, rb])
    elif kind == "needle":
        eps = 10.0 ** rng.uniform(-4, -2)
        c, r = triangle(dim, np.sqrt(3) * (1 - eps), 1.0)
        r = r + rng.uniform(-1, 1, size=3) * eps * 0.1
        extra = rng.normal(size=(max(k - 3, 0), dim))
        c = np.vstack([c, extra])
        r = np.concatenate([r, np.linalg.norm(extra, axis=1) + 0.05])
    else:  # fat: two unit balls whose rims are cut by huge balls reaching 0.75-0.85 across
        c = np.zeros((max(k, 3), dim))
        c[:2, 0] = [-0.5, 0.5]
        e = np.zeros((len(c) - 2, dim))
        e[:, 1] = rng.choice([-1.0, 1.0], size=len(e))
        c[2:] = (rng.uniform(0.75, 0.85, size=(len(e), 1)) - 100.0) * e
        r = np.concatenate([np.ones(2), np.full(len(e), 100.0)])
    q = rotation(seed, dim)
    return Region(c @ q.T + rng.normal(size=dim), r)


def assert_inside(reg: Region, x: Arr) -> None:
    """Every point in every ball, up to rounding: a few ulps of the coordinates, plus 1e-9 of
    the radius for the lens map, which loses precision on the rim of thin 3-D lenses (the cap
    height comes from ``arccos(1 - 2 w)`` with w the cap's share of its ball, so it keeps about
    eps / w of w: 4.5e-11 of the radius at a thickness of 5e-7)."""
    d = np.linalg.norm(x[:, None, :] - reg.centres, axis=-1)
    slack = 1e-14 * np.abs(reg.centres).max() + 1e-9 * reg.radii.max()
    assert np.all(d <= reg.radii + slack), float(np.max(d - reg.radii))


FIXED = [  # (kind, seed, balls): every kind, rejection from both proposals included
    ("generic", 1, 1),
    ("generic", 2, 4),
    ("thin_lens", 3, 2),
    ("needle", 4, 3),
    ("needle", 5, 5),
    ("tiny", 6, 3),
    ("fat", 7, 3),
    ("fat", 8, 4),
]


@given(
    st.sampled_from([2, 3]),
    st.lists(
        st.tuples(st.sampled_from(REGION_KINDS), st.integers(0, 2**31 - 1), st.integers(1, 5)),
        min_size=1,
        max_size=4,
    ),
    st.integers(0, 1000),
    st.booleans(),
)
@settings(max_examples=80, derandomize=True, deadline=None)
def test_samples_of_every_kind_lie_in_their_regions(
    dim: int, items: list[tuple[str, int, int]], seed: int, qmc: bool
) -> None:
    regions = [build(kind, s, dim, k) for kind, s, k in items]
    try:
        x = sample_regions(pack_regions(regions), 64, seed=seed, qmc=qmc)
    except InvalidProblemError as err:  # refused only as too thin, naming the region
        assert err.field.startswith("regions[") and "thin" in str(err)
        return
    assert x.shape == (len(regions), 64, dim) and np.all(np.isfinite(x))
    for reg, pts in zip(regions, x, strict=True):
        assert_inside(reg, pts)


@settings(max_examples=60, derandomize=True, deadline=None)
@given(
    st.sampled_from([2, 3]),
    st.floats(1e-9, 1e3),
    st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.0, 1e-300, 1e-12, 0.5, 1.0 - 1e-12, 1.0])),
)
def test_cap_heights_invert_the_cap_size(dim: int, r: float, frac: float) -> None:
    """The lens map's inverse of the cap (3-D) or segment (2-D) size, back through the size
    formula; radius 0 gives height 0. Checked in size, where the inverse is well conditioned."""
    full = np.pi * r * r if dim == 2 else 4.0 * np.pi * r**3 / 3.0
    rs = np.array([r, r, 0.0])
    sizes = np.array([frac * full, (1.0 - frac) * full, frac])
    h = _cap_heights(rs, sizes, dim)
    assert np.all((h[:2] >= 0.0) & (h[:2] <= 2.0 * r)) and h[2] == 0.0
    assert np.allclose(_cap_size(rs[:2], h[:2], dim), sizes[:2], rtol=0.0, atol=1e-12 * full)


def test_lens_map_sends_the_closed_cube_onto_the_lens() -> None:
    """A grid of uniforms, faces of the unit cube included, through thin and fat lenses: every
    point in both balls, the axial coordinate spanning exactly the lens from tip to tip."""
    for dim in (2, 3):
        ca, cb = np.zeros((3, dim)), np.zeros((3, dim))
        cb[:, 0] = [1.0, 1.999999, 0.5]
        ra, rb = np.array([1.0, 1.0, 0.7]), np.array([0.7, 1.0, 1.0])
        frame, prm = _lens_frames(ca, ra, cb, rb)
        g = np.linspace(0.0, 1.0, 17)
        u = np.stack(np.meshgrid(*[g] * dim, indexing="ij"), -1).reshape(-1, dim)
        owner = np.repeat(np.arange(3), len(u))
        no_box = np.zeros(3, dtype=np.bool_)
        x = _map_proposals(
            frame, prm, np.zeros((3, dim + 1, dim)), no_box, owner, np.tile(u, (3, 1))
        )
        for i in range(3):
            pts = x[owner == i]
            assert_inside(Region(np.stack([ca[i], cb[i]]), np.array([ra[i], rb[i]])), pts)
            assert pts[:, 0].min() == pytest.approx(cb[i, 0] - rb[i], abs=1e-12)
            assert pts[:, 0].max() == pytest.approx(ra[i], abs=1e-12)


_CHILD = """
import sys
sys.modules["numba"] = None  # importing numba now raises ImportError
import numpy as np
import solvers
from solvers._graph_kernels import NUMBA_AVAILABLE
from solvers.geometry import PackedRegions
from solvers.scores.proposals import box_proposals
from solvers.scores.sampling import sample_regions
assert not NUMBA_AVAILABLE
data = np.load(sys.argv[1])
out = {}
for dim in (2, 3):
    packed = PackedRegions(data[f"c{dim}"], data[f"r{dim}"], data[f"n{dim}"])
    for qmc in (True, False):
        out[f"x{dim}{int(qmc)}"] = sample_regions(packed, 256, seed=7, qmc=qmc)
    out[f"v{dim}"] = box_proposals(packed.centres, packed.radii, packed.n_balls).volume
np.savez(sys.argv[2], **out)
"""


def test_without_numba_solvers_imports_and_samples_alike(tmp_path: Path) -> None:
    """The sampler is numpy only: with numba unimportable a child process gives the very same
    samples and boxes, for regions reaching every kind (both rejection proposals included)."""
    regions = {dim: [build(kind, s, dim, k) for kind, s, k in FIXED] for dim in (2, 3)}
    packs = {dim: pack_regions(regs) for dim, regs in regions.items()}
    fields = (("c", "centres"), ("r", "radii"), ("n", "n_balls"))
    source, target = tmp_path / "regions.npz", tmp_path / "no_numba.npz"
    np.savez(source, **{f"{a}{d}": getattr(p, f) for d, p in packs.items() for a, f in fields})
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(_CHILD), str(source), str(target)],
        cwd=Path(__file__).resolve().parents[1],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    got = np.load(target)
    for dim, packed in packs.items():
        plan = plan_regions(packed)
        assert {KIND_BALL, KIND_LENS, KIND_REJECT} <= set(plan.kind.tolist())
        rej = np.flatnonzero(plan.kind == KIND_REJECT)
        c, r, nb = packed.centres[rej], packed.radii[rej], packed.n_balls[rej]
        use_box = _Proposals(c, r, nb, plan.ball_a[rej], plan.ball_b[rej]).use_box
        assert use_box.any() and not use_box.all()
        for qmc in (True, False):
            x = sample_regions(packed, 256, seed=7, qmc=qmc)
            assert np.array_equal(got[f"x{dim}{int(qmc)}"], x)
            for reg, pts in zip(regions[dim], x, strict=True):
                assert_inside(reg, pts)
        vol = box_proposals(packed.centres, packed.radii, packed.n_balls).volume
        assert np.array_equal(got[f"v{dim}"], vol)


@pytest.mark.parametrize("dim", [2, 3])
def test_cap_heights_of_thin_caps_keep_their_relative_precision(dim: int) -> None:
    """Caps of a share down to 1e-30 of the ball: the height's size matches the share to
    rounding, relative (the 3-D root lost every digit below a share of about 1e-16, and
    2e-5 of it at 1e-12, through 1 - 2w and 1 + 2 cos(.))."""
    share = np.logspace(-30, 0, 61)
    full = np.pi if dim == 2 else 4.0 * np.pi / 3.0
    h = _cap_heights(np.ones_like(share), share * full, dim)
    assert np.allclose(_stable_cap_size(h, dim), share * full, rtol=1e-12, atol=0)


def _stable_cap_size(h: np.ndarray, dim: int) -> np.ndarray:
    """Size of the cap (3-D) or segment (2-D) of height ``h`` of the unit ball, without
    cancellation: the segment's angle from ``h = 2 sin^2(phi / 4)``, and ``phi - sin phi``
    by its Taylor series where the difference cancels."""
    if dim == 3:
        return np.pi * h * h * (3.0 - h) / 3.0
    phi = 4.0 * np.arcsin(np.sqrt(np.clip(h / 2.0, 0.0, 1.0)))
    terms = [(-1) ** k * phi ** (2 * k + 3) / math.factorial(2 * k + 3) for k in range(8)]
    series = np.sum(terms, axis=0)
    return 0.5 * np.where(phi < 0.5, series, phi - np.sin(phi))


def test_very_thin_lenses_keep_their_shape() -> None:
    """Two unit balls whose lens is 2t thick: in units of t the lens's shape tends to a limit,
    so the axial spread of its samples must not depend on t (below t = 1e-8 the samples
    used to collapse onto the two tips: spread 0.62 t at 1e-8, t at 1e-9, for 0.41 t)."""
    spreads = []
    for t in (1e-4, 1e-8, 1e-10):
        d = 2.0 - 2.0 * t
        lens = Region(np.array([[0.0, 0.0, 0.0], [d, 0.0, 0.0]]), np.array([1.0, 1.0]))
        x = sample_regions(pack_regions([lens]), 4096, seed=0)[0]
        spreads.append(float(np.std(x[:, 0] - d / 2.0)) / t)
    assert np.allclose(spreads, spreads[0], rtol=1e-3), spreads
