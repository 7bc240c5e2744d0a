"""Exact uniform samples in intersections of balls, for the uniform reading of the scores.

Every region is first reduced to its simplest form by :func:`~.planning.plan_regions` (balls
containing another ball, or the proposal lens, are dropped; two touching balls leave a single
point), then sampled by kind:

* ball: ``c + r u^(1/dim) e`` with ``e`` a uniform direction (area-preserving maps);
* lens (two balls): the axial coordinate inverts the volume marginal (two spherical caps in
  3-D, two circular segments in 2-D, inverted by :mod:`.caps`), then a uniform point of the
  cross-section (disk or chord);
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

Everything is numpy, vectorised over samples (in blocks of :data:`_BLOCK`, which keep the
temporaries to a few megabytes) with Python loops only over the balls of a region and the
Newton steps of the 2-D lens map. The proposal map, the membership test and the box
certificates of :mod:`.proposals` once had numba kernels as well. On the paper's regions with
512 samples per region (``benchmarks/bench_kernels.py``) they made sampling only 1.1-1.2 times
faster: 2.9 ms with numba against 3.2 ms with numpy at N = 50, 69 against 84 ms at N = 1000,
well within the target of a whole greedy decision at N = 60 in 10 ms. The house rule keeps a
compiled kernel only where numpy cannot meet a target, so they were removed.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidProblemError
from ..geometry import PackedRegions
from .caps import cap_heights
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
from .proposals import box_proposals
from .sobol import region_uniforms

__all__ = ["sample_regions"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

_MAX_ROUNDS = 40
#: Below this estimated acceptance rate rejection sampling is refused as hopeless.
MIN_ACCEPTANCE = 1e-4
#: A region whose certified box is narrower than this (relative to its scale) in every
#: direction samples as its single point (a distance changes by less than that).
_POINT_WIDTH = 1e-9
_BLOCK = 1 << 16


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


def _map_block(
    frame: FloatArray,
    prm: FloatArray,
    box: FloatArray,
    use_box: BoolArray,
    owner: IntArray,
    u: FloatArray,
) -> FloatArray:
    """:func:`_map_proposals` on one block of samples."""
    dim = u.shape[1]
    out = np.empty(u.shape)
    in_box = use_box[owner]
    b, ub = box[owner[in_box]], u[in_box]
    pts = b[:, 0].copy()
    for j in range(dim):  # corner + sum_j u_j edge_j
        pts += ub[:, j, None] * b[:, 1 + j]
    out[in_box] = pts
    lens = ~in_box
    f, p, ul = frame[owner[lens]], prm[owner[lens]], u[lens]
    ra, rb, d, size, size_b, scale = (p[:, t] for t in range(6))
    v = ul[:, 0] * size
    near_b = v <= size_b  # cap of ball b, else of ball a, each measured from its far end
    rc = np.where(near_b, rb, ra)
    h = cap_heights(rc, np.where(near_b, v, size - v), dim)
    x = np.where(near_b, d - rb + h, ra - h)
    sec = np.sqrt(np.maximum(h * (2.0 * rc - h), 0.0))
    x *= scale
    sec *= scale
    if dim == 3:
        rad = sec * np.sqrt(ul[:, 1])
        c1 = rad * np.cos(2.0 * np.pi * ul[:, 2])
        c2 = rad * np.sin(2.0 * np.pi * ul[:, 2])
        pts = f[:, 0] + x[:, None] * f[:, 1] + c1[:, None] * f[:, 2] + c2[:, None] * f[:, 3]
    else:
        c1 = sec * (2.0 * ul[:, 1] - 1.0)
        pts = f[:, 0] + x[:, None] * f[:, 1] + c1[:, None] * f[:, 2]
    out[lens] = pts
    return out


def _map_proposals(
    frame: FloatArray,
    prm: FloatArray,
    box: FloatArray,
    use_box: BoolArray,
    owner: IntArray,
    u: FloatArray,
) -> FloatArray:
    """Map uniforms u (N, dim) onto the lens or box proposals of regions ``owner``, (N, dim).

    Lenses (frame (L, 4, dim), prm (L, 6)): frame rows are centre a, unit axis a -> b, two unit
    vectors across (only the first in 2-D); prm holds radius a, radius b, centre distance, lens
    size, size of the cap of ball b, all in units of the length scale prm[:, 5] (so that tiny
    lenses do not underflow). Boxes (L, dim + 1, dim), used where ``use_box``: a corner, then
    the edge vectors (orthogonal), so that the map is affine and volume-preserving.

    Examples
    --------
    >>> box = np.array([[[1.0, 2.0], [2.0, 0.0], [0.0, 3.0]]])  # corner, then the two edges
    >>> _map_proposals(np.zeros((1, 4, 2)), np.zeros((1, 6)), box, np.array([True]),
    ...                np.array([0]), np.array([[0.5, 0.5]])).tolist()
    [[2.0, 3.5]]
    """
    out = np.empty(u.shape)
    for lo in range(0, len(u), _BLOCK):  # blocks bound the temporaries, not a loop per sample
        sl = slice(lo, lo + _BLOCK)
        out[sl] = _map_block(frame, prm, box, use_box, owner[sl], u[sl])
    return out


def _inside_all(
    centres: FloatArray, radii: FloatArray, n_balls: IntArray, owner: IntArray, pts: FloatArray
) -> BoolArray:
    """Whether each point lies in every ball of its region ``owner``, (N,).

    Examples
    --------
    >>> c, r = np.array([[[0.0, 0.0], [1.0, 0.0]]]), np.ones((1, 2))
    >>> _inside_all(c, r, np.array([2]), np.array([0, 0]),
    ...             np.array([[0.5, 0.0], [-0.5, 0.0]])).tolist()
    [True, False]
    """
    n, dim = pts.shape
    ok = np.ones(n, dtype=np.bool_)
    for lo in range(0, n, _BLOCK):
        sl = slice(lo, lo + _BLOCK)
        own, p = owner[sl], pts[sl]
        nb = n_balls[own]
        good = np.ones(len(own), dtype=np.bool_)
        for b in range(centres.shape[1]):  # a loop over the balls of a region
            e = p - centres[own, b]
            d2 = e[:, 0] * e[:, 0]
            for t in range(1, dim):
                d2 = d2 + e[:, t] * e[:, t]
            rb = radii[own, b]
            good &= (b >= nb) | ~(d2 > rb * rb)
        ok[sl] = good
    return ok


def _degenerate_points(
    cen: FloatArray, rad: FloatArray, nb: IntArray
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """For regions whose certified box has no width (balls meeting in a single point, up to
    rounding and the 1e-10 to which regions are accepted): that point, and which they are."""
    box = box_proposals(cen, rad, nb)
    width = box.hi - box.lo
    scale = 1.0 + np.abs(box.origin).max(axis=-1) + rad.max(axis=-1)
    flat = ~np.isfinite(box.volume) | (width.max(axis=-1) <= _POINT_WIDTH * scale)
    mid = box.origin + np.einsum("nj,njd->nd", 0.5 * (box.lo + box.hi), box.frame)
    return mid, flat & np.all(np.isfinite(mid), axis=-1)


class _Proposals:
    """Per region the smaller of its proposal lens and its oriented box.

    Both contain the region, so their acceptance rates share the numerator vol(region) and the
    smaller proposal accepts more; the choice depends on the geometry only, never on draws.
    """

    def __init__(self, cen: FloatArray, rad: FloatArray, nb: IntArray, ia: IntArray, ib: IntArray):
        lr = np.arange(len(cen))
        self.frame, self.prm = _lens_frames(cen[lr, ia], rad[lr, ia], cen[lr, ib], rad[lr, ib])
        box = box_proposals(cen, rad, nb)
        lens_volume = self.prm[:, 3] * self.prm[:, 5] ** cen.shape[2]
        self.use_box = box.volume < lens_volume
        corner = box.origin + np.einsum("nj,njd->nd", box.lo, box.frame)
        edges = (box.hi - box.lo)[:, :, None] * box.frame
        self.box = np.where(
            self.use_box[:, None, None], np.concatenate([corner[:, None], edges], 1), 0.0
        )

    def map(self, owner: IntArray, u: FloatArray) -> FloatArray:
        return _map_proposals(self.frame, self.prm, self.box, self.use_box, owner, u)


def _reject_fill(
    regions: PackedRegions,
    rows: IntArray,
    plan: RegionPlan,
    first: FloatArray,
    rng: np.random.Generator,
) -> FloatArray:
    """Exact-count rejection sampling of regions ``rows`` from their proposals (lens or box).

    Slot k first tries ``first[:, k]``; every rejected slot then takes the first accepted of
    fresh i.i.d. proposals (batches sized by the region's observed acceptance rate).
    """
    n_rows, n_samples, dim = first.shape
    lr = np.arange(n_rows)
    cen, rad = regions.centres[rows], regions.radii[rows]
    nb = regions.n_balls[rows].astype(np.int64)
    proposals = _Proposals(cen, rad, nb, plan.ball_a[rows], plan.ball_b[rows])
    owner = np.repeat(lr, n_samples)
    pts = proposals.map(owner, first.reshape(-1, dim))
    ok = _inside_all(cen, rad, nb, owner, pts)
    accepted = np.bincount(owner[ok], minlength=n_rows)
    tries = np.full(n_rows, n_samples, dtype=np.int64)
    for _ in range(_MAX_ROUNDS):
        todo = np.flatnonzero(~ok)
        if len(todo) == 0:
            return pts.reshape(n_rows, n_samples, dim)
        rate = (accepted + 0.5) / tries
        hopeless = (rate < MIN_ACCEPTANCE) & (tries * MIN_ACCEPTANCE >= 30)
        if hopeless.any():
            stuck = np.flatnonzero(hopeless & ~ok.reshape(n_rows, n_samples).all(axis=1))
            point, where = _degenerate_points(cen[stuck], rad[stuck], nb[stuck])
            if not where.all():
                bad = int(stuck[np.argmin(where)])
                raise InvalidProblemError(
                    f"regions[{int(rows[bad])}]",
                    f"rejection sampling accepts only ~{rate[bad]:.1e} of its proposals: the "
                    "intersection of balls is too thin to sample",
                )
            # balls meeting in one point (within the tolerance validate accepts): the point
            flat = pts.reshape(n_rows, n_samples, dim)
            flat[stuck] = point[:, None, :]
            pts = flat.reshape(-1, dim)
            ok.reshape(n_rows, n_samples)[stuck] = True
            accepted[stuck] = n_samples
            continue
        reg = owner[todo]
        batch = np.clip(np.ceil(2.0 / rate[reg]), 1, 4096).astype(np.int64)
        if batch.sum() > 4_000_000:  # bound the memory of one round
            batch = np.maximum(1, batch * 4_000_000 // batch.sum())
        slot = np.repeat(todo, batch)
        cand_reg = owner[slot]
        cand = proposals.map(cand_reg, rng.random((len(slot), dim)))
        good = _inside_all(cen, rad, nb, cand_reg, cand)
        filled, first_hit = np.unique(slot[good], return_index=True)
        pts[filled] = cand[good][first_hit]
        ok[filled] = True
        accepted += np.bincount(cand_reg[good], minlength=n_rows)
        tries += np.bincount(cand_reg, minlength=n_rows)
    bad = int(owner[np.argmax(~ok)])
    raise InvalidProblemError(f"regions[{int(rows[bad])}]", "rejection sampling did not finish")


def sample_regions(
    regions: PackedRegions, n_samples: int, seed: int = 0, qmc: bool = True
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
        pts = _map_proposals(frame, prm, boxes, no_box, owner, u[sel].reshape(-1, dim))
        out[sel] = pts.reshape(-1, n_samples, dim)
    sel = plan.kind == KIND_REJECT
    if sel.any():
        out[sel] = _reject_fill(regions, rows[sel], plan, u[sel], rng_rej)
    return out
