"""Exact uniform samples in intersections of balls, for the uniform reading of the scores.

Every region is first reduced to its simplest form (balls containing another ball, or the
proposal lens, are dropped; two touching balls leave a single point), then sampled by kind:

* ball: ``c + r u^(1/dim) e`` with ``e`` a uniform direction (area-preserving maps);
* lens (two balls): the axial coordinate inverts the volume marginal (two spherical caps,
  a cubic with a trigonometric root in 3-D; two circular segments, a Kepler-type equation
  solved by Newton in 2-D), then a uniform point of the cross-section (disk or chord);
* three or more balls: rejection from the smallest lens of two of its balls. Slot ``k`` first
  tries the ``k``-th quasi-random point, rejected slots are refilled by i.i.d. pseudo-random
  proposals until every slot is accepted. The result is exactly uniform (a marginally uniform
  first try followed by independent tries), the count is exact and nothing is self-normalised.

Quasi-random mode uses one Sobol sequence with ``dim`` coordinates per region, randomised by a
linear matrix scramble and a digital shift (each point is then uniform), so that the ``k``-th
samples of any two regions form a low-discrepancy design for that pair.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray
from scipy.stats import qmc as _qmc

from ..errors import InvalidProblemError
from ..geometry import TOUCH_TOL, PackedRegions

__all__ = ["RegionPlan", "plan_regions", "sample_regions"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

KIND_BALL, KIND_LENS, KIND_POINT, KIND_REJECT = 0, 1, 2, 3
_BITS = 30
_MAX_SOBOL_DIM = 21201
_MAX_ROUNDS = 40
#: Below this estimated acceptance rate rejection sampling is refused as hopeless.
MIN_ACCEPTANCE = 1e-4

# Compiled kernels; the numpy error model gives inf/nan instead of raising.
_jit = njit(cache=True, error_model="numpy")


class RegionPlan(NamedTuple):
    """Reduced form of every region: ``kind`` and the (up to) two balls or point defining it.

    ``ball_a``/``ball_b`` index balls of the region (for a ball both are the same; for a
    rejection region they give the proposal lens); ``point`` is the location of point regions.
    """

    kind: IntArray
    ball_a: IntArray
    ball_b: IntArray
    point: FloatArray


def _lens_axis(
    ca: FloatArray, ra: FloatArray, cb: FloatArray, rb: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Centre distance, unit axis a -> b and axial position of the rim plane (from ``ca``)."""
    diff = cb - ca
    d = np.linalg.norm(diff, axis=-1)
    safe = np.where(d > 0, d, 1.0)
    axis = diff / safe[..., None]
    x1 = (d * d + ra * ra - rb * rb) / (2.0 * safe)
    return d, axis, x1


def _lens_size(
    ra: FloatArray, rb: FloatArray, d: FloatArray, x1: FloatArray, dim: int
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Heights of the two caps (of ball a beyond the rim plane, of ball b before it), and size."""
    ha = np.clip(ra - x1, 0.0, 2.0 * ra)
    hb = np.clip(rb - d + x1, 0.0, 2.0 * rb)
    return ha, hb, _cap_size(ra, ha, dim) + _cap_size(rb, hb, dim)


def _cap_size(r: FloatArray, h: FloatArray, dim: int) -> FloatArray:
    if dim == 3:
        return np.pi * h * h * (3.0 * r - h) / 3.0
    phi = 2.0 * np.arccos(np.clip(1.0 - h / np.where(r > 0, r, 1.0), -1.0, 1.0))
    return 0.5 * r * r * (phi - np.sin(phi))


def _lens_far_distance(
    ca: FloatArray, ra: FloatArray, cb: FloatArray, rb: FloatArray, p: FloatArray
) -> FloatArray:
    """Largest distance from ``p`` to a point of the proper lens ``B(ca, ra) ∩ B(cb, rb)``."""
    _, axis, x1 = _lens_axis(ca, ra, cb, rb)
    best = np.zeros(p.shape[:-1])
    for c, r, c_other, r_other in ((ca, ra, cb, rb), (cb, rb, ca, ra)):
        off = c - p
        n_off = np.linalg.norm(off, axis=-1)
        far = c + off * (r / np.where(n_off > 0, n_off, 1.0))[..., None]
        ok = np.linalg.norm(far - c_other, axis=-1) <= r_other * (1 + 1e-12) + 1e-12
        best = np.where(ok, np.maximum(best, n_off + r), best)
    rim_r = np.sqrt(np.maximum(ra * ra - x1 * x1, 0.0))
    rel = p - (ca + x1[..., None] * axis)
    along = np.sum(rel * axis, axis=-1)
    across = np.sqrt(np.maximum(np.sum(rel * rel, axis=-1) - along * along, 0.0))
    return np.maximum(best, np.hypot(along, across + rim_r))


def plan_regions(regions: PackedRegions) -> RegionPlan:
    """Reduce every region to a point, a ball, a lens or a rejection region (vectorised).

    Examples
    --------
    >>> from solvers.geometry import Region, pack_regions
    >>> big = Region(np.array([[0.0, 0, 0], [0.1, 0, 0]]), np.array([0.2, 1.0]))
    >>> int(plan_regions(pack_regions([big])).kind[0]) == KIND_BALL
    True
    """
    c, r, nb = regions.centres, regions.radii, regions.n_balls
    n, k_max, dim = c.shape
    idx = np.arange(k_max)
    valid = idx[None, :] < nb[:, None]
    d = np.linalg.norm(c[:, :, None, :] - c[:, None, :, :], axis=-1)
    tol = TOUCH_TOL * (1.0 + r[:, :, None] + r[:, None, :])
    pair_ok = valid[:, :, None] & valid[:, None, :] & (idx[:, None] != idx[None, :])
    inside = pair_ok & (d + r[:, :, None] <= r[:, None, :] + tol)  # ball k within ball l
    mutual = inside & inside.transpose(0, 2, 1)
    drops = inside & ~(mutual & (idx[:, None] > idx[None, :]))
    keep = valid & ~drops.any(axis=1)

    kept_pair = keep[:, :, None] & keep[:, None, :] & (idx[:, None] < idx[None, :])
    touch = kept_pair & (r[:, :, None] + r[:, None, :] - d <= tol)
    is_point = touch.any(axis=(1, 2))
    flat = np.argmax(np.where(kept_pair, -_pair_lens_size(c, r, d, dim), -np.inf).reshape(n, -1), 1)
    ka, kb = np.divmod(flat, k_max)
    rows = np.arange(n)
    # Balls that contain the chosen proposal lens add nothing.
    ca, cb = c[rows, ka][:, None], c[rows, kb][:, None]
    ra, rb = r[rows, ka][:, None], r[rows, kb][:, None]
    far = _lens_far_distance(ca, ra, cb, rb, c)
    multi = keep.sum(axis=1) >= 3
    covers = multi[:, None] & keep & (far <= r + TOUCH_TOL * (1.0 + r))
    covers[rows, ka] = covers[rows, kb] = False
    count = (keep & ~covers).sum(axis=1)

    first = np.argmax(keep, axis=1)
    kind = np.where(count == 1, KIND_BALL, np.where(count == 2, KIND_LENS, KIND_REJECT))
    ball_a = np.where(count == 1, first, ka)
    ball_b = np.where(count == 1, first, kb)
    tflat = np.argmax(touch.reshape(n, -1), axis=1)
    ta, tb = np.divmod(tflat, k_max)
    cta, ctb, rta = c[rows, ta], c[rows, tb], r[rows, ta]
    dt = np.linalg.norm(ctb - cta, axis=-1)
    point = cta + (ctb - cta) * (rta / np.where(dt > 0, dt, 1.0))[:, None]
    point = np.where(is_point[:, None], point, c[rows, first])
    kind = np.where(is_point, KIND_POINT, kind)
    return RegionPlan(
        kind.astype(np.int64), ball_a.astype(np.int64), ball_b.astype(np.int64), point
    )


def _pair_lens_size(c: FloatArray, r: FloatArray, d: FloatArray, dim: int) -> FloatArray:
    """Size (volume or area) of the lens of every pair of balls, shape (n, K, K)."""
    ra, rb = r[:, :, None], r[:, None, :]
    safe = np.where(d > 0, d, 1.0)
    x1 = (d * d + ra * ra - rb * rb) / (2.0 * safe)
    return _lens_size(ra, rb, d, x1, dim)[2]


@lru_cache(maxsize=32)
def _sobol_columns(n_dims: int, m: int) -> NDArray[np.uint64]:
    """Generator columns (m, n_dims) of the unscrambled Sobol net with 2^m points.

    scipy enumerates the net in Gray-code order, so its point 2^(c+1) - 1 is column c.
    """
    pts = _qmc.Sobol(n_dims, scramble=False, bits=_BITS).random_base2(m)
    cols = (pts[(1 << np.arange(1, m + 1)) - 1] * (1 << _BITS)).astype(np.uint64)
    cols.flags.writeable = False
    return cols


_DIGIT_SHIFT = np.arange(_BITS - 1, -1, -1, dtype=np.uint64)  # digit h sits at bit 29 - h


def _scrambled_sobol(n_points: int, n_dims: int, rng: np.random.Generator) -> FloatArray:
    """Sobol points randomised by a linear matrix scramble and a digital shift (n_points, n_dims).

    The scramble is linear over GF(2), so it is applied to the generator columns once; the
    points are then XOR combinations of the scrambled columns (binary order, built by doubling).
    """
    m = max(int(np.ceil(np.log2(max(n_points, 2)))), 1)
    cols = _sobol_columns(n_dims, m)
    h = np.arange(_BITS, dtype=np.uint64)
    lower = (np.uint64(1) << (np.uint64(_BITS) - h)) - np.uint64(1)
    lms = rng.integers(0, 1 << _BITS, size=(n_dims, _BITS), dtype=np.uint64) & lower
    lms |= np.uint64(1) << _DIGIT_SHIFT  # unit diagonal
    digits = (cols[:, :, None] >> _DIGIT_SHIFT) & np.uint64(1)
    scrambled = np.bitwise_xor.reduce(digits * lms[None], axis=2)
    ints = np.zeros((1 << m, n_dims), dtype=np.uint64)
    for c in range(m):
        ints[1 << c : 2 << c] = ints[: 1 << c] ^ scrambled[c]
    ints = ints[:n_points] ^ rng.integers(0, 1 << _BITS, size=n_dims, dtype=np.uint64)
    return (ints.astype(np.float64) + 0.5) / float(1 << _BITS)


def _uniforms(
    n_regions: int, n_points: int, dim: int, rng: np.random.Generator, qmc: bool
) -> FloatArray:
    """Uniform numbers of shape (n_regions, n_points, dim); Sobol dims per region if qmc."""
    total = n_regions * dim
    if not qmc:
        return rng.random((n_regions, n_points, dim))
    n_q = min(total, _MAX_SOBOL_DIM - _MAX_SOBOL_DIM % dim)
    u = _scrambled_sobol(n_points, n_q, rng)
    if n_q < total:  # beyond Sobol's dimensions: independent pseudo-random points (unbiased)
        u = np.concatenate([u, rng.random((n_points, total - n_q))], axis=1)
    return np.ascontiguousarray(u.reshape(n_points, n_regions, dim).transpose(1, 0, 2))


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
def _map_lenses(frame: FloatArray, prm: FloatArray, owner: IntArray, u: FloatArray) -> FloatArray:
    """Map uniforms u (N, dim) onto the lenses ``owner`` (frame (L, 4, dim), prm (L, 6)).

    frame rows: centre a, unit axis a -> b, two unit vectors across (only the first in 2-D);
    prm: radius a, radius b, centre distance, lens size, size of the cap of ball b, all in
    units of the length scale prm[:, 5] (so that tiny lenses do not underflow).
    """
    n, dim = u.shape
    out = np.empty((n, dim))
    for k in range(n):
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
    """Frames (L, 4, dim) and parameters (L, 6) of proper lenses, for :func:`_map_lenses`."""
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


def _reject_fill(
    regions: PackedRegions,
    rows: IntArray,
    plan: RegionPlan,
    first: FloatArray,
    rng: np.random.Generator,
) -> FloatArray:
    """Exact-count rejection sampling of regions ``rows`` from their proposal lenses.

    Slot k first tries ``first[:, k]``; every rejected slot then takes the first accepted of
    fresh i.i.d. proposals (batches sized by the region's observed acceptance rate).
    """
    n_rows, n_samples, dim = first.shape
    lr = np.arange(n_rows)
    cen = np.ascontiguousarray(regions.centres[rows])
    rad = np.ascontiguousarray(regions.radii[rows])
    nb = np.ascontiguousarray(regions.n_balls[rows], dtype=np.int64)
    ia, ib = plan.ball_a[rows], plan.ball_b[rows]
    frame, prm = _lens_frames(cen[lr, ia], rad[lr, ia], cen[lr, ib], rad[lr, ib])
    owner = np.repeat(lr, n_samples)
    pts = _map_lenses(frame, prm, owner, first.reshape(-1, dim))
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
        cand = _map_lenses(frame, prm, cand_reg, rng.random((len(slot), dim)))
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
    u = _uniforms(n, n_samples, dim, rng_u, qmc)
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
        out[sel] = _map_lenses(frame, prm, owner, u[sel].reshape(-1, dim)).reshape(
            -1, n_samples, dim
        )
    sel = plan.kind == KIND_REJECT
    if sel.any():
        out[sel] = _reject_fill(regions, rows[sel], plan, u[sel], rng_rej)
    return out
