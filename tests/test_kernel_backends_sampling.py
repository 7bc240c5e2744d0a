"""The numba kernels of sampling and box proposals against their pure-numpy twins.

Both backends are fed identical inputs (the uniforms are drawn outside the kernels). Integer
and boolean outputs must be equal. Floats are compared with ``rtol=1e-12`` plus an absolute
tolerance of ``1e-12`` times the region's scale (largest |centre| + radius): the support
kernel uses only arithmetic and square roots and matches to the last bit, but the lens map
goes through ``arccos``/``cbrt``/``sin``/``cos``, whose numpy (SIMD) and libm versions differ
by an ulp, and that error is absolute in units of the coordinates (axial offsets from a lens
centre), not relative to a coordinate that happens to be near zero.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from solvers._graph_kernels import NUMBA_AVAILABLE
from solvers.errors import InvalidProblemError
from solvers.geometry import PackedRegions, Region, pack_regions
from solvers.scores._sampling_numpy import (
    cap_height_numpy,
    inside_all_numpy,
    map_proposals_numpy,
)
from solvers.scores.planning import KIND_LENS, KIND_REJECT, plan_regions
from solvers.scores.proposals import box_proposals, support_bounds
from solvers.scores.sampling import (
    _cap_height,
    _inside_all,
    _lens_frames,
    _map_proposals,
    _Proposals,
    sample_regions,
)

Arr = NDArray[np.float64]

pytestmark = pytest.mark.skipif(not NUMBA_AVAILABLE, reason="compares against numba")

ROOT = Path(__file__).resolve().parents[1]
RTOL = 1e-12
SETTINGS = settings(max_examples=150, derandomize=True, deadline=None)


def rotation(rng: np.random.Generator, dim: int) -> Arr:
    q, rr = np.linalg.qr(rng.normal(size=(dim, dim)))
    return q * np.sign(np.diag(rr))


def generic(rng: np.random.Generator, dim: int, k: int) -> Region:
    """k balls around a common point (the origin), some of them just reaching it."""
    off = rng.normal(size=(k, dim)) * rng.uniform(0.2, 2.0, size=(k, 1))
    slack = 10.0 ** rng.uniform(-3, 0, size=k)
    return Region(off, np.linalg.norm(off, axis=1) * (1 + slack) + 1e-3)


def thin_lens(rng: np.random.Generator, dim: int) -> Region:
    ra, rb = rng.uniform(0.3, 2.0, size=2)
    eps = 10.0 ** rng.uniform(-6, -2)
    axis = rotation(rng, dim)[0]
    return Region(np.stack([np.zeros(dim), (ra + rb) * (1 - eps) * axis]), np.array([ra, rb]))


def needle(rng: np.random.Generator, dim: int, k: int) -> Region:
    """Three nearly-unit balls on a triangle of side just under sqrt(3): a needle in 3-D, a
    speck in 2-D; extra balls (k > 3) are large ones through the middle."""
    eps = 10.0 ** rng.uniform(-4, -2)
    ang = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    side = np.sqrt(3) * (1 - eps)
    c = side / np.sqrt(3) * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    if dim == 3:
        c = np.hstack([c, np.zeros((3, 1))])
    r = 1.0 + rng.uniform(-1, 1, size=3) * eps * 0.1
    extra = rng.normal(size=(max(k - 3, 0), dim))
    c = np.vstack([c, extra])
    r = np.concatenate([r, np.linalg.norm(extra, axis=1) + 0.05])
    return Region(c, r)


def fat(rng: np.random.Generator, dim: int, k: int) -> Region:
    """A lens of two unit balls whose tips are cut off by k - 2 (at least one) huge balls: a
    region that its lens proposal fills better than its box."""
    c = np.zeros((max(k, 3), dim))
    c[:2, 0] = [-0.5, 0.5]
    e = np.zeros((len(c) - 2, dim))
    e[:, 1] = rng.choice([-1.0, 1.0], size=len(e))  # across the lens, where it reaches 0.866
    cut = rng.uniform(0.75, 0.85, size=len(e))
    c[2:] = (cut[:, None] - 100.0) * e  # the huge ball reaches cut along e
    return Region(c, np.concatenate([np.ones(2), np.full(len(e), 100.0)]))


REGION_KINDS = ("generic", "thin_lens", "needle", "tiny", "fat")


def build(kind: str, seed: int, dim: int, k: int) -> Region:
    """A region of that kind, rotated and shifted; ``tiny`` scales a generic one by 1e-3..1e-9."""
    rng = np.random.default_rng(seed)
    if kind == "generic":
        reg = generic(rng, dim, k)
    elif kind == "thin_lens":
        reg = thin_lens(rng, dim)
    elif kind == "needle":
        reg = needle(rng, dim, k)
    elif kind == "fat":
        reg = fat(rng, dim, k)
    else:
        reg = generic(rng, dim, k)
        s = 10.0 ** rng.uniform(-9, -3)
        reg = Region(reg.centres * s, reg.radii * s)
    q, shift = rotation(rng, dim), rng.normal(size=dim)
    return Region(reg.centres @ q.T + shift, reg.radii)


region_args = st.tuples(st.sampled_from(REGION_KINDS), st.integers(0, 2**31 - 1), st.integers(1, 5))
packs = st.tuples(st.sampled_from([2, 3]), st.lists(region_args, min_size=1, max_size=4))


def make_pack(spec: tuple[int, list[tuple[str, int, int]]]) -> PackedRegions:
    dim, items = spec
    return pack_regions([build(kind, seed, dim, k) for kind, seed, k in items])


def scale(packed: PackedRegions) -> float:
    return float(np.abs(packed.centres).max() + packed.radii.max())


def assert_close(a: Arr, b: Arr, atol: float) -> None:
    assert a.shape == b.shape
    assert np.array_equal(np.isfinite(a), np.isfinite(b))
    assert np.allclose(a, b, rtol=RTOL, atol=atol), np.max(np.abs(a - b))


def sample_or_error(packed: PackedRegions, seed: int, qmc: bool, backend: str) -> Arr | str:
    try:
        return sample_regions(packed, 64, seed=seed, qmc=qmc, backend=backend)
    except InvalidProblemError as err:  # too thin to sample: both must say so alike
        return str(err)


@SETTINGS
@given(packs, st.integers(0, 1000), st.booleans())
def test_sample_regions_backends_agree(
    spec: tuple[int, list[tuple[str, int, int]]], seed: int, qmc: bool
) -> None:
    packed = make_pack(spec)
    a = sample_or_error(packed, seed, qmc, "numba")
    b = sample_or_error(packed, seed, qmc, "numpy")
    if isinstance(a, str) or isinstance(b, str):
        assert a == b
        return
    assert_close(a, b, 1e-12 * scale(packed))


@SETTINGS
@given(packs, st.integers(0, 1000))
def test_box_proposals_and_support_bounds_backends_agree(
    spec: tuple[int, list[tuple[str, int, int]]], seed: int
) -> None:
    packed = make_pack(spec)
    c, r, nb = packed.centres, packed.radii, packed.n_balls
    assume(c.shape[1] >= 2)  # box proposals are made for regions of several balls only
    atol = 1e-12 * scale(packed)
    boxes = [box_proposals(c, r, nb, backend=b) for b in ("numba", "numpy")]
    for x, y in zip(*boxes, strict=True):
        assert_close(x, y, atol)
    u = np.random.default_rng(seed).normal(size=(len(r), 7, c.shape[2]))
    h = [support_bounds(c, r, nb, c[:, 0], u, backend=b) for b in ("numba", "numpy")]
    assert_close(h[0], h[1], atol)


@SETTINGS
@given(packs, st.integers(0, 1000))
def test_map_and_inside_kernels_agree_on_identical_uniforms(
    spec: tuple[int, list[tuple[str, int, int]]], seed: int
) -> None:
    """Lens and box maps on the same uniforms (both proposals of every multi-ball region),
    then the membership test on the very same points: booleans must be equal."""
    packed = make_pack(spec)
    plan = plan_regions(packed)
    rows = np.flatnonzero((plan.kind == KIND_LENS) | (plan.kind == KIND_REJECT))
    if len(rows) == 0:
        return
    cen = np.ascontiguousarray(packed.centres[rows])
    rad = np.ascontiguousarray(packed.radii[rows])
    nb = np.ascontiguousarray(packed.n_balls[rows], dtype=np.int64)
    prop = _Proposals(cen, rad, nb, plan.ball_a[rows], plan.ball_b[rows], "numba")
    rng = np.random.default_rng(seed)
    dim = cen.shape[2]
    owner = rng.integers(0, len(rows), size=500)
    u = rng.random((500, dim))
    u[:4] = [[0.0] * dim, [1.0] * dim, [0.5] * dim, [1e-300] * dim]  # ends of the unit cube
    for use_box in (np.zeros_like(prop.use_box), prop.use_box):
        args = (prop.frame, prop.prm, prop.box, use_box, owner, u)
        p_nb, p_np = _map_proposals(*args), map_proposals_numpy(*args)
        assert_close(p_nb, p_np, 1e-12 * scale(packed))
        # boundary points: a ball's extreme point along x, exactly on its sphere
        pts = np.vstack([p_nb, cen[owner[:50], 0] + rad[owner[:50], 0, None] * np.eye(dim)[0]])
        own = np.concatenate([owner, owner[:50]])
        ok = _inside_all(cen, rad, nb, own, pts)
        assert np.array_equal(ok, inside_all_numpy(cen, rad, nb, own, pts))


@settings(max_examples=60, derandomize=True, deadline=None)
@given(
    st.sampled_from([2, 3]),
    st.floats(1e-9, 1e3),
    st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.0, 1e-300, 1e-12, 0.5, 1.0 - 1e-12, 1.0])),
)
def test_cap_height_twin(dim: int, r: float, frac: float) -> None:
    """Heights of caps holding a fraction of the ball, and of a degenerate radius 0; the root
    of the cubic / Kepler equation is accurate to about eps * r (cancellation in 1 + 2 cos)."""
    full = np.pi * r * r if dim == 2 else 4.0 * np.pi * r**3 / 3.0
    rs = np.array([r, r, 0.0])
    sizes = np.array([frac * full, (1.0 - frac) * full, frac])
    ref = np.array([_cap_height(float(a), float(s), dim) for a, s in zip(rs, sizes, strict=True)])
    got = cap_height_numpy(rs, sizes, dim)
    assert np.allclose(got, ref, rtol=RTOL, atol=1e-14 * r)
    assert got[2] == 0.0


def test_lens_frames_feed_identical_lens_maps_on_a_grid() -> None:
    """A full grid of uniforms through thin and fat lenses in 2-D and 3-D."""
    for dim in (2, 3):
        ca = np.zeros((3, dim))
        cb = np.zeros((3, dim))
        cb[:, 0] = [1.0, 1.999999, 0.5]
        ra = np.array([1.0, 1.0, 0.7])
        frame, prm = _lens_frames(ca, ra, cb, ra[::-1].copy())
        g = np.linspace(0.0, 1.0, 17)
        u = np.stack(np.meshgrid(*[g] * dim, indexing="ij"), -1).reshape(-1, dim)
        owner = np.repeat(np.arange(3), len(u))
        u = np.tile(u, (3, 1))
        box = np.zeros((3, dim + 1, dim))
        no_box = np.zeros(3, dtype=np.bool_)
        a = _map_proposals(frame, prm, box, no_box, owner, u)
        b = map_proposals_numpy(frame, prm, box, no_box, owner, u)
        assert_close(a, b, 1e-12 * 3.0)


def test_backend_keyword_is_validated() -> None:
    packed = pack_regions([Region(np.array([[0.0, 0.0], [1.0, 0.0]]), np.ones(2))])
    with pytest.raises(InvalidProblemError, match="backend"):
        sample_regions(packed, 8, backend="cuda")
    with pytest.raises(InvalidProblemError, match="backend"):
        box_proposals(packed.centres, packed.radii, packed.n_balls, backend="")
    auto = sample_regions(packed, 8, seed=2)
    assert np.array_equal(auto, sample_regions(packed, 8, seed=2, backend="numba"))


FIXED = [  # (kind, seed, balls) per dim: every kind of region, rejection ones included
    ("generic", 1, 1),
    ("generic", 2, 4),
    ("thin_lens", 3, 2),
    ("needle", 4, 3),
    ("needle", 5, 5),
    ("tiny", 6, 3),
    ("fat", 7, 3),
    ("fat", 8, 4),
]

FIELDS = (("c", "centres"), ("r", "radii"), ("n", "n_balls"))

_CHILD = """
import sys
sys.modules["numba"] = None  # importing numba now raises ImportError
import numpy as np
import solvers
from solvers._graph_kernels import NUMBA_AVAILABLE
from solvers.errors import InvalidProblemError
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
try:
    sample_regions(packed, 4, backend="numba")
    out["refused"] = np.array(False)
except InvalidProblemError as err:
    out["refused"] = np.array(err.field == "backend")
np.savez(sys.argv[2], **out)
"""


def test_without_numba_the_public_functions_give_the_numba_numbers(tmp_path: Path) -> None:
    packs = {dim: pack_regions([build(kind, s, dim, k) for kind, s, k in FIXED]) for dim in (2, 3)}
    source, target = tmp_path / "regions.npz", tmp_path / "no_numba.npz"
    arrays = {f"{a}{dim}": getattr(p, f) for dim, p in packs.items() for a, f in FIELDS}
    np.savez(source, **arrays)
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(_CHILD), str(source), str(target)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    got = np.load(target)
    assert bool(got["refused"])
    for packed in packs.values():  # the fixed regions reach both proposals of rejection
        plan = plan_regions(packed)
        rej = np.flatnonzero(plan.kind == KIND_REJECT)
        c, r, nb = packed.centres[rej], packed.radii[rej], packed.n_balls[rej]
        use_box = _Proposals(c, r, nb, plan.ball_a[rej], plan.ball_b[rej], "numba").use_box
        assert use_box.any() and not use_box.all()
    for dim, packed in packs.items():
        atol = 1e-12 * scale(packed)
        for qmc in (True, False):
            ref = sample_regions(packed, 256, seed=7, qmc=qmc, backend="numba")
            assert_close(got[f"x{dim}{int(qmc)}"], ref, atol)
        vol = box_proposals(packed.centres, packed.radii, packed.n_balls, backend="numba").volume
        assert_close(got[f"v{dim}"], vol, 0.0)
