"""Properties of the region sampler on regions of every kind.

Containment of the samples, the cap heights against the cap-size formula (thin caps keep
their relative precision), the lens map on the faces of the unit cube, very thin lenses, and
that the sampler needs no numba (it is numpy only).
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from solvers.errors import InvalidProblemError
from solvers.geometry import Region, pack_regions
from solvers.scores.caps import cap_heights
from solvers.scores.planning import KIND_BALL, KIND_LENS, KIND_REJECT, _cap_size, plan_regions
from solvers.scores.proposals import box_proposals
from solvers.scores.sampling import (
    _lens_frames,
    _map_proposals,
    _Proposals,
    sample_regions,
)
from tests.region_sets import rotation, triangle

Arr = NDArray[np.float64]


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
    h = cap_heights(rs, sizes, dim)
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
    h = cap_heights(np.ones_like(share), share * full, dim)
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


@pytest.mark.parametrize("dim", [2, 3])
def test_balls_meeting_in_a_single_point_sample_as_that_point(dim: int) -> None:
    # such a region passes validation (balls meet to 1e-10) and /v1/regions can return one
    # (a report's ball touching the lens of its path balls); sampling refused it as too thin
    if dim == 2:  # three discs around the point
        ang = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
        u = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    else:  # four balls from the corners of a tetrahedron
        u = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3)
    q = rotation(5, dim)
    shift = np.random.default_rng(2).normal(size=dim) * 10.0
    region = Region(u @ q.T + shift, np.ones(len(u)))
    region.validate("region")
    x = sample_regions(pack_regions([region, Region.ball(shift, 0.5)]), 64, seed=1)
    assert np.abs(x[0] - shift).max() < 1e-9
    inside = np.linalg.norm(x[1] - shift, axis=-1)
    assert inside.max() <= 0.5 + 1e-12 and inside.std() > 0.05  # the other region as before


def test_a_point_the_certified_box_cannot_show_is_still_refused_by_name() -> None:
    # three balls in 3-D meeting in one point with coplanar centres: the box certificate
    # stays a unit wide along the normal, so the region cannot be told from a thin one
    ang = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    u = np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], axis=1)
    region = Region(u, np.ones(3))
    region.validate("region")
    with pytest.raises(InvalidProblemError, match=r"regions\[1\].*too thin"):
        sample_regions(pack_regions([Region.ball([3.0, 0, 0], 0.5), region]), 64, seed=1)
