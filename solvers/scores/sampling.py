"""Exact uniform samples in intersections of balls, for the uniform reading of the scores.

Every region is first reduced to its simplest form by :func:`~.planning.plan_regions` (balls
containing another ball, or the proposal lens, are dropped; two touching balls leave a single
point), then sampled by kind:

* ball: ``c + r u^(1/dim) e`` with ``e`` a uniform direction (area-preserving maps);
* lens (two balls): the axial coordinate inverts the volume marginal (two spherical caps,
  a cubic with a trigonometric root in 3-D; two circular segments, a Kepler-type equation
  solved by Newton in 2-D), then a uniform point of the cross-section (disk or chord);
* three or more balls: rejection from the smaller (in volume) of two proposals containing the
  region: the smallest lens of two of its balls, or an oriented box whose extents are certified
  upper bounds of the region's support function (:mod:`.proposals`); the choice depends on the
  geometry only. Slot ``k`` first tries the ``k``-th quasi-random point mapped into the
  proposal, rejected slots are refilled by i.i.d. pseudo-random proposals until every slot is
  accepted. The result is exactly uniform (a marginally uniform first try followed by
  independent tries), the count is exact and nothing is self-normalised.

Quasi-random mode uses one Sobol sequence with ``dim`` coordinates per region, randomised by a
linear matrix scramble and a digital shift (each point is then uniform, see :mod:`.sobol`), so
that the ``k``-th samples of any two regions form a low-discrepancy design for that pair.

The proposal map and the membership test are compiled with numba; :mod:`._sampling_numpy`
holds their pure-numpy twins (``backend="numpy"``, used by ``"auto"`` when numba is absent).
All uniforms are drawn outside the kernels, so both backends see the same numbers.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._graph_kernels import njit
from ..errors import InvalidProblemError
from ..geometry import PackedRegions
from ._sampling_numpy import inside_all_numpy, map_proposals_numpy
from .planning import (
    KIND_BALL,
    KIND_LENS,
    KIND_POINT,
    KIND_REJECT,
    RegionPlan,
    _cap_size,
    _lens_axis,
    _lens_size,
    plan_regions,
)
from .proposals import box_proposals, resolve_backend
from .sobol import region_uniforms

__all__ = ["sample_regions"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_MAX_ROUNDS = 40
#: Below this estimated acceptance rate rejection sampling is refused as hopeless.
MIN_ACCEPTANCE = 1e-4

# Compiled kernels; the numpy error model gives inf/nan instead of raising.
_jit = njit(cache=True, error_model="numpy")


def _ball_points(centre: FloatArray, radius: FloatArray, u: FloatArray) -> FloatArray:
    """Map uniforms (..., dim) onto the balls B(centre, radius) (broadcast shapes (..., dim))."""
    dim = u.shape[-1]
    if dim == 3:
        z = 1.0 - 2.0 * u[..., 1]
        s = np.sqrt(np.maximum(1.0 - z * z, 0.0))
        phi = 2.0 * np.pi * u[..., 2]
        e = np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=-1)
        rho = np.cbrt(u[..., 0])
    else:
        phi = 2.0 * np.pi * u[..., 1]
        e = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
        rho = np.sqrt(u[..., 0])
    return centre + (radius * rho)[..., None] * e


@_jit
def _cap_height(r: float, size: float, dim: int) -> float:
    """Height of the cap (3-D) or circular segment (2-D) of a ball of radius r with that size."""
    if r <= 0.0:
        return 0.0
    if dim == 3:
        w = min(max(size / (4.0 * np.pi * r**3 / 3.0), 0.0), 1.0)
        # t^2 (3 - t) = 4 w with t = h / r in [0, 2]: the trigonometric root of the cubic.
        t = 1.0 + 2.0 * np.cos((2.0 * np.pi - np.arccos(1.0 - 2.0 * w)) / 3.0)
        return r * min(max(t, 0.0), 2.0)
    # phi - sin(phi) = M for the central angle phi; solved on [0, pi] using the symmetry.
    big_m = min(max(2.0 * size / (r * r), 0.0), 2.0 * np.pi)
    flip = big_m > np.pi
    m = 2.0 * np.pi - big_m if flip else big_m
    s = np.cbrt(6.0 * m)
    phi = min(s + s**3 / 60.0, np.pi)
    for _ in range(12):  # Newton on a convex increasing function: converges from above
        p2 = phi * phi
        if phi < 0.25:  # phi - sin(phi) without cancellation
            f = phi * p2 / 6.0 * (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0 * (1.0 - p2 / 72.0)))
        else:
            f = phi - np.sin(phi)
        deriv = 2.0 * np.sin(0.5 * phi) ** 2
        if deriv <= 1e-300:
            break
        step = (f - m) / deriv
        phi = min(max(phi - step, 0.0), np.pi)
        if abs(step) <= 1e-16 * (1.0 + phi):
            break
    if flip:
        phi = 2.0 * np.pi - phi
    return 2.0 * r * np.sin(0.25 * phi) ** 2


@_jit
def _map_proposals(
    frame: FloatArray,
    prm: FloatArray,
    box: FloatArray,
    use_box: NDArray[np.bool_],
    owner: IntArray,
    u: FloatArray,
) -> FloatArray:
    """Map uniforms u (N, dim) onto the proposals of regions ``owner``: lens or box.

    Lenses (frame (L, 4, dim), prm (L, 6)): frame rows are centre a, unit axis a -> b, two unit
    vectors across (only the first in 2-D); prm holds radius a, radius b, centre distance, lens
    size, size of the cap of ball b, all in units of the length scale prm[:, 5] (so that tiny
    lenses do not underflow). Boxes (L, dim + 1, dim), used where ``use_box``: a corner, then
    the edge vectors (orthogonal), so that the map is affine and volume-preserving.
    """
    n, dim = u.shape
    out = np.empty((n, dim))
    for k in range(n):
        if use_box[owner[k]]:
            b = box[owner[k]]
            for t in range(dim):
                out[k, t] = b[0, t]
                for j in range(dim):
                    out[k, t] += u[k, j] * b[1 + j, t]
            continue
        f, p = frame[owner[k]], prm[owner[k]]
        ra, rb, d, size, size_b, scale = p[0], p[1], p[2], p[3], p[4], p[5]
        v = u[k, 0] * size
        if v <= size_b:  # cap of ball b, measured from its far end
            h = _cap_height(rb, v, dim)
            x = d - rb + h
            sec = np.sqrt(max(h * (2.0 * rb - h), 0.0))
        else:  # cap of ball a, measured from its far end
            g = _cap_height(ra, size - v, dim)
            x = ra - g
            sec = np.sqrt(max(g * (2.0 * ra - g), 0.0))
        x *= scale
        sec *= scale
        if dim == 3:
            rad = sec * np.sqrt(u[k, 1])
            c1 = rad * np.cos(2.0 * np.pi * u[k, 2])
            c2 = rad * np.sin(2.0 * np.pi * u[k, 2])
            for t in range(3):
                out[k, t] = f[0, t] + x * f[1, t] + c1 * f[2, t] + c2 * f[3, t]
        else:
            c1 = sec * (2.0 * u[k, 1] - 1.0)
            for t in range(2):
                out[k, t] = f[0, t] + x * f[1, t] + c1 * f[2, t]
    return out


@_jit
def _inside_all(
    centres: FloatArray, radii: FloatArray, n_balls: IntArray, owner: IntArray, pts: FloatArray
) -> NDArray[np.bool_]:
    """Whether each point lies in every ball of its region ``owner``."""
    n, dim = pts.shape
    ok = np.ones(n, dtype=np.bool_)
    for k in range(n):
        i = owner[k]
        for b in range(n_balls[i]):
            d2 = 0.0
            for t in range(dim):
                e = pts[k, t] - centres[i, b, t]
                d2 += e * e
            if d2 > radii[i, b] * radii[i, b]:
                ok[k] = False
                break
    return ok


def _lens_frames(
    ca: FloatArray, ra: FloatArray, cb: FloatArray, rb: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Frames (L, 4, dim) and parameters (L, 6) of proper lenses, for :func:`_map_proposals`."""
    n, dim = ca.shape
    scale = np.maximum(np.maximum(ra, rb), 1e-300)
    _, axis, _ = _lens_axis(ca, ra, cb, rb)
    ra, rb = ra / scale, rb / scale
    d, _, x1 = _lens_axis(ca / scale[:, None], ra, cb / scale[:, None], rb)
    _, hb, size = _lens_size(ra, rb, d, x1, dim)
    frame = np.zeros((n, 4, dim))
    frame[:, 0], frame[:, 1] = ca, axis
    if dim == 3:
        helper = np.zeros_like(axis)
        helper[np.arange(n), np.argmin(np.abs(axis), axis=1)] = 1.0
        e1 = np.cross(axis, helper)
        e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
        frame[:, 2], frame[:, 3] = e1, np.cross(axis, e1)
    else:
        frame[:, 2] = np.stack([-axis[:, 1], axis[:, 0]], axis=-1)
    prm = np.stack([ra, rb, d, size, _cap_size(rb, hb, dim), scale], axis=1)
    return frame, prm


class _Proposals:
    """Per region the smaller of its proposal lens and its oriented box.

    Both contain the region, so their acceptance rates share the numerator vol(region) and the
    smaller proposal accepts more; the choice depends on the geometry only, never on draws.
    """

    def __init__(
        self,
        cen: FloatArray,
        rad: FloatArray,
        nb: IntArray,
        ia: IntArray,
        ib: IntArray,
        backend: str,
    ):
        lr = np.arange(len(cen))
        self.backend = backend
        self.frame, self.prm = _lens_frames(cen[lr, ia], rad[lr, ia], cen[lr, ib], rad[lr, ib])
        box = box_proposals(cen, rad, nb, backend)
        lens_volume = self.prm[:, 3] * self.prm[:, 5] ** cen.shape[2]
        self.use_box = box.volume < lens_volume
        corner = box.origin + np.einsum("nj,njd->nd", box.lo, box.frame)
        edges = (box.hi - box.lo)[:, :, None] * box.frame
        self.box = np.where(
            self.use_box[:, None, None], np.concatenate([corner[:, None], edges], 1), 0.0
        )

    def map(self, owner: IntArray, u: FloatArray) -> FloatArray:
        return _map(self.frame, self.prm, self.box, self.use_box, owner, u, self.backend)


def _map(
    frame: FloatArray,
    prm: FloatArray,
    box: FloatArray,
    use_box: NDArray[np.bool_],
    owner: IntArray,
    u: FloatArray,
    backend: str,
) -> FloatArray:
    """:func:`_map_proposals` on the chosen backend."""
    kernel = _map_proposals if backend == "numba" else map_proposals_numpy
    out: FloatArray = kernel(frame, prm, box, use_box, owner, u)
    return out


def _inside(
    centres: FloatArray,
    radii: FloatArray,
    n_balls: IntArray,
    owner: IntArray,
    pts: FloatArray,
    backend: str,
) -> NDArray[np.bool_]:
    """:func:`_inside_all` on the chosen backend."""
    kernel = _inside_all if backend == "numba" else inside_all_numpy
    ok: NDArray[np.bool_] = kernel(centres, radii, n_balls, owner, pts)
    return ok


def _reject_fill(
    regions: PackedRegions,
    rows: IntArray,
    plan: RegionPlan,
    first: FloatArray,
    rng: np.random.Generator,
    backend: str,
) -> FloatArray:
    """Exact-count rejection sampling of regions ``rows`` from their proposals (lens or box).

    Slot k first tries ``first[:, k]``; every rejected slot then takes the first accepted of
    fresh i.i.d. proposals (batches sized by the region's observed acceptance rate).
    """
    n_rows, n_samples, dim = first.shape
    lr = np.arange(n_rows)
    cen = np.ascontiguousarray(regions.centres[rows])
    rad = np.ascontiguousarray(regions.radii[rows])
    nb = np.ascontiguousarray(regions.n_balls[rows], dtype=np.int64)
    proposals = _Proposals(cen, rad, nb, plan.ball_a[rows], plan.ball_b[rows], backend)
    owner = np.repeat(lr, n_samples)
    pts = proposals.map(owner, first.reshape(-1, dim))
    ok = _inside(cen, rad, nb, owner, pts, backend)
    accepted = np.bincount(owner[ok], minlength=n_rows)
    tries = np.full(n_rows, n_samples, dtype=np.int64)
    for _ in range(_MAX_ROUNDS):
        todo = np.flatnonzero(~ok)
        if len(todo) == 0:
            return pts.reshape(n_rows, n_samples, dim)
        rate = (accepted + 0.5) / tries
        hopeless = (rate < MIN_ACCEPTANCE) & (tries * MIN_ACCEPTANCE >= 30)
        if hopeless.any():
            bad = int(np.argmax(hopeless))
            raise InvalidProblemError(
                f"regions[{int(rows[bad])}]",
                f"rejection sampling accepts only ~{rate[bad]:.1e} of its proposals: the "
                "intersection of balls is too thin to sample",
            )
        reg = owner[todo]
        batch = np.clip(np.ceil(2.0 / rate[reg]), 1, 4096).astype(np.int64)
        if batch.sum() > 4_000_000:  # bound the memory of one round
            batch = np.maximum(1, batch * 4_000_000 // batch.sum())
        slot = np.repeat(todo, batch)
        cand_reg = owner[slot]
        cand = proposals.map(cand_reg, rng.random((len(slot), dim)))
        good = _inside(cen, rad, nb, cand_reg, cand, backend)
        filled, first_hit = np.unique(slot[good], return_index=True)
        pts[filled] = cand[good][first_hit]
        ok[filled] = True
        accepted += np.bincount(cand_reg[good], minlength=n_rows)
        tries += np.bincount(cand_reg, minlength=n_rows)
    bad = int(owner[np.argmax(~ok)])
    raise InvalidProblemError(f"regions[{int(rows[bad])}]", "rejection sampling did not finish")


def sample_regions(
    regions: PackedRegions,
    n_samples: int,
    seed: int = 0,
    qmc: bool = True,
    backend: str = "auto",
) -> FloatArray:
    """Exactly uniform samples in every region, shape (n, n_samples, dim).

    Parameters
    ----------
    regions : PackedRegions
        Non-empty intersections of balls (validated by :class:`~solvers.geometry.Region`).
    n_samples : int
        Samples per region (a power of two gives the best quasi-random balance).
    seed : int
        Seed of the scramble and of the pseudo-random draws; same seed, same samples.
    qmc : bool
        Randomised Sobol points (default) or i.i.d. pseudo-random points. Either way every
        sample is uniform in its region and samples of different regions are independent.
    backend : {"auto", "numba", "numpy"}
        Compiled kernels or their pure-numpy twins, fed the same uniforms; ``"auto"`` uses
        numba when it is importable. The twins round transcendental functions differently in
        the last bit, so samples agree to about 1e-15 of the regions' scale (see the tests).

    Examples
    --------
    >>> from solvers.geometry import Region, pack_regions
    >>> regs = pack_regions([Region.ball([0.0, 0.0], 1.0), Region.ball([3.0, 0.0], 0.0)])
    >>> x = sample_regions(regs, 64, seed=1)
    >>> x.shape, bool(np.all(np.linalg.norm(x[0], axis=1) <= 1.0)), x[1, 0].tolist()
    ((2, 64, 2), True, [3.0, 0.0])
    """
    if int(n_samples) < 1:
        raise InvalidProblemError("n_samples", f"must be a positive integer, got {n_samples}")
    n_samples = int(n_samples)
    backend = resolve_backend(backend)
    plan = plan_regions(regions)
    n, _, dim = regions.centres.shape
    rng_u, rng_rej = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    u = region_uniforms(n, n_samples, dim, rng_u, qmc)
    out = np.empty((n, n_samples, dim))
    rows = np.arange(n)
    ca = regions.centres[rows, plan.ball_a]
    ra = regions.radii[rows, plan.ball_a]
    sel = plan.kind == KIND_BALL
    out[sel] = _ball_points(ca[sel, None, :], ra[sel, None], u[sel])
    sel = plan.kind == KIND_POINT
    out[sel] = plan.point[sel, None, :]
    sel = plan.kind == KIND_LENS
    if sel.any():
        cb = regions.centres[rows[sel], plan.ball_b[sel]]
        rb = regions.radii[rows[sel], plan.ball_b[sel]]
        frame, prm = _lens_frames(ca[sel], ra[sel], cb, rb)
        owner = np.repeat(np.arange(int(sel.sum())), n_samples)
        no_box, boxes = np.zeros(len(frame), dtype=np.bool_), np.zeros((len(frame), dim + 1, dim))
        pts = _map(frame, prm, boxes, no_box, owner, u[sel].reshape(-1, dim), backend)
        out[sel] = pts.reshape(-1, n_samples, dim)
    sel = plan.kind == KIND_REJECT
    if sel.any():
        out[sel] = _reject_fill(regions, rows[sel], plan, u[sel], rng_rej, backend)
    return out
