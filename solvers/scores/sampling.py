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
    d, axis, x1 = _lens_axis(ca, ra, cb, rb)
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
    return RegionPlan(kind.astype(np.int64), ball_a.astype(np.int64), ball_b.astype(np.int64), point)


def _pair_lens_size(c: FloatArray, r: FloatArray, d: FloatArray, dim: int) -> FloatArray:
    """Size (volume or area) of the lens of every pair of balls, shape (n, K, K)."""
    ra, rb = r[:, :, None], r[:, None, :]
    safe = np.where(d > 0, d, 1.0)
    x1 = (d * d + ra * ra - rb * rb) / (2.0 * safe)
    return _lens_size(ra, rb, d, x1, dim)[2]


@lru_cache(maxsize=32)
def _sobol_columns(n_dims: int, m: int) -> NDArray[np.uint64]:
    """Generator columns (m, n_dims) of the unscrambled Sobol net with 2^m points."""
    pts = _qmc.Sobol(n_dims, scramble=False, bits=_BITS).random_base2(m)
    cols = (pts[(1 << np.arange(1, m + 1)) - 1] * (1 << _BITS)).astype(np.uint64)
    cols.flags.writeable = False
    return cols


def _scrambled_sobol(n_points: int, n_dims: int, rng: np.random.Generator) -> FloatArray:
    """Sobol points randomised by a linear matrix scramble and a digital shift (n_points, n_dims).

    The scramble is linear, so it is applied to the generator columns; points are then the
    Gray-code combinations of the scrambled columns.
    """
    m = max(int(np.ceil(np.log2(max(n_points, 2)))), 1)
    cols = _sobol_columns(n_dims, m)
    # Column h of each lower-triangular matrix (digits counted from the most significant).
    h = np.arange(_BITS, dtype=np.uint64)
    low = (np.uint64(1) << (np.uint64(_BITS) - h)) - np.uint64(1)
    lms = rng.integers(0, 1 << _BITS, size=(n_dims, _BITS), dtype=np.uint64) & low
    lms |= np.uint64(1) << (np.uint64(_BITS - 1) - h)
    scrambled = np.zeros_like(cols)
    for bit in range(_BITS):
        on = (cols >> np.uint64(_BITS - 1 - bit)) & np.uint64(1)
        scrambled ^= on * lms[None, :, bit]
    k = np.arange(n_points, dtype=np.uint64)
    gray = k ^ (k >> np.uint64(1))
    ints = np.zeros((n_points, n_dims), dtype=np.uint64)
    for c in range(m):
        ints ^= ((gray >> np.uint64(c)) & np.uint64(1))[:, None] * scrambled[c]
    ints ^= rng.integers(0, 1 << _BITS, size=n_dims, dtype=np.uint64)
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


def _invert_cap(r: FloatArray, size: FloatArray, dim: int) -> FloatArray:
    """Height h of the cap (3-D) or segment (2-D) of a ball of radius r with the given size."""
    rs = np.where(r > 0, r, 1.0)
    if dim == 3:
        w = np.clip(size / (4.0 * np.pi * rs**3 / 3.0), 0.0, 1.0)
        # t^2 (3 - t) = 4 w, t = h / r in [0, 2]: the trigonometric root of the cubic.
        t = 1.0 + 2.0 * np.cos((2.0 * np.pi - np.arccos(1.0 - 2.0 * w)) / 3.0)
        return r * np.clip(t, 0.0, 2.0)
    # phi - sin(phi) = M with phi the central angle; solve on [0, pi] using the symmetry.
    big_m = np.clip(2.0 * size / (rs * rs), 0.0, 2.0 * np.pi)
    flip = big_m > np.pi
    m = np.where(flip, 2.0 * np.pi - big_m, big_m)
    s = np.cbrt(6.0 * m)
    phi = np.minimum(s + s**3 / 60.0, np.pi)
    for _ in range(8):  # Newton on a convex increasing function: converges from above
        deriv = 2.0 * np.sin(0.5 * phi) ** 2
        step = np.where(deriv > 1e-300, (_phi_minus_sin(phi) - m) / np.maximum(deriv, 1e-300), 0.0)
        phi = np.clip(phi - step, 0.0, np.pi)
    phi = np.where(flip, 2.0 * np.pi - phi, phi)
    return 2.0 * r * np.sin(0.25 * phi) ** 2


def _phi_minus_sin(phi: FloatArray) -> FloatArray:
    """``phi - sin(phi)`` without cancellation for small ``phi``."""
    p2 = phi * phi
    series = phi * p2 / 6.0 * (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0 * (1.0 - p2 / 72.0)))
    return np.where(phi < 0.25, series, phi - np.sin(phi))


def _perp_basis(axis: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Two unit vectors orthogonal to ``axis`` (3-D) and to each other."""
    helper = np.zeros_like(axis)
    helper[np.arange(len(axis)), np.argmin(np.abs(axis), axis=1)] = 1.0
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, np.cross(axis, e1)


def _lens_points(
    ca: FloatArray, ra: FloatArray, cb: FloatArray, rb: FloatArray, u: FloatArray
) -> FloatArray:
    """Map uniforms (L, S, dim) exactly onto the L lenses B(ca, ra) ∩ B(cb, rb) (shapes (L, .))."""
    dim = u.shape[-1]
    d, axis, x1 = _lens_axis(ca, ra, cb, rb)
    ha, hb, size = _lens_size(ra, rb, d, x1, dim)
    size_b = _cap_size(rb, hb, dim)
    v = u[..., 0] * size[:, None]
    in_b = v <= size_b[:, None]
    # Cap of ball b measured from its far end, cap of ball a measured from its far end.
    hgt_b = _invert_cap(rb[:, None], v, dim)
    hgt_a = _invert_cap(ra[:, None], size[:, None] - v, dim)
    x = np.where(in_b, (d - rb)[:, None] + hgt_b, ra[:, None] - hgt_a)
    sec2 = np.where(in_b, hgt_b * (2.0 * rb[:, None] - hgt_b), hgt_a * (2.0 * ra[:, None] - hgt_a))
    sec = np.sqrt(np.maximum(sec2, 0.0))
    base = ca[:, None, :] + x[..., None] * axis[:, None, :]
    if dim == 3:
        e1, e2 = _perp_basis(axis)
        rad = sec * np.sqrt(u[..., 1])
        phi = 2.0 * np.pi * u[..., 2]
        return (
            base
            + (rad * np.cos(phi))[..., None] * e1[:, None, :]
            + (rad * np.sin(phi))[..., None] * e2[:, None, :]
        )
    perp = np.stack([-axis[:, 1], axis[:, 0]], axis=-1)
    return base + (sec * (2.0 * u[..., 1] - 1.0))[..., None] * perp[:, None, :]


def _inside(centres: FloatArray, radii: FloatArray, x: FloatArray) -> NDArray[np.bool_]:
    """Whether points x (L, S, dim) lie in the regions (centres (L, K, dim), radii (L, K))."""
    dist2 = np.sum((x[:, :, None, :] - centres[:, None, :, :]) ** 2, axis=-1)
    return np.all(dist2 <= (radii * radii)[:, None, :], axis=-1)


def _reject_fill(
    regions: PackedRegions,
    rows: IntArray,
    plan: RegionPlan,
    first: FloatArray,
    rng: np.random.Generator,
) -> FloatArray:
    """Exact-count rejection sampling of regions ``rows`` from their proposal lenses."""
    cen, rad = regions.centres[rows], regions.radii[rows]
    ia, ib = plan.ball_a[rows], plan.ball_b[rows]
    lr = np.arange(len(rows))
    ca, ra, cb, rb = cen[lr, ia], rad[lr, ia], cen[lr, ib], rad[lr, ib]
    pts = _lens_points(ca, ra, cb, rb, first)
    ok = _inside(cen, rad, pts)
    n_samples = first.shape[1]
    accepted = ok.sum(axis=1)
    tries = np.full(len(rows), n_samples, dtype=np.int64)
    for _ in range(_MAX_ROUNDS):
        todo_r, todo_s = np.nonzero(~ok)
        if len(todo_r) == 0:
            return pts
        rate = np.maximum(accepted, 0.5) / tries
        hopeless = rate < MIN_ACCEPTANCE
        if np.any(hopeless & (tries >= 4 * n_samples)):
            bad = int(rows[np.argmax(hopeless)])
            raise InvalidProblemError(
                f"regions[{bad}]",
                f"rejection sampling accepts only ~{rate[np.argmax(hopeless)]:.1e} of the "
                "proposals: the intersection is too thin to sample",
            )
        batch = int(np.clip(np.ceil(2.0 / rate[todo_r].min()), 1, 4096))
        batch = min(batch, max(1, 4_000_000 // len(todo_r)))
        u = rng.random((len(todo_r), batch, regions.dim))
        sub = _lens_points(ca[todo_r], ra[todo_r], cb[todo_r], rb[todo_r], u)
        good = _inside(cen[todo_r], rad[todo_r], sub)
        hit = good.any(axis=1)
        pick = np.argmax(good, axis=1)
        pts[todo_r[hit], todo_s[hit]] = sub[hit, pick[hit]]
        ok[todo_r[hit], todo_s[hit]] = True
        np.add.at(accepted, todo_r, good.sum(axis=1))
        np.add.at(tries, todo_r, batch)
    bad = int(rows[np.argmax(~ok.all(axis=1))])
    raise InvalidProblemError(f"regions[{bad}]", "rejection sampling did not fill every sample")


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
    seq = np.random.SeedSequence(int(seed))
    rng_u, rng_rej = (np.random.default_rng(s) for s in seq.spawn(2))
    u = _uniforms(n, n_samples, dim, rng_u, qmc)
    out = np.empty((n, n_samples, dim))
    rows_all = np.arange(n)
    ca = regions.centres[rows_all, plan.ball_a]
    ra = regions.radii[rows_all, plan.ball_a]
    sel = plan.kind == KIND_BALL
    out[sel] = _ball_points(ca[sel, None, :], ra[sel, None], u[sel])
    sel = plan.kind == KIND_POINT
    out[sel] = plan.point[sel, None, :]
    sel = plan.kind == KIND_LENS
    if sel.any():
        cb = regions.centres[rows_all[sel], plan.ball_b[sel]]
        rb = regions.radii[rows_all[sel], plan.ball_b[sel]]
        out[sel] = _lens_points(ca[sel], ra[sel], cb, rb, u[sel])
    sel = plan.kind == KIND_REJECT
    if sel.any():
        out[sel] = _reject_fill(regions, rows_all[sel], plan, u[sel], rng_rej)
    return out
