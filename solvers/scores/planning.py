"""Reduction of intersections of balls to their simplest form, as a plan for sampling them.

Balls containing another ball of the region (or the chosen proposal lens) are dropped and two
touching balls leave a single point, so that every region becomes one of four kinds: a point,
a ball, a lens (two balls), or three or more balls sampled by rejection from the smallest lens
of two of them. The lens geometry (axis, cap and lens sizes, farthest point) is shared with
:mod:`.sampling`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from ..geometry import TOUCH_TOL, PackedRegions

__all__ = ["KIND_BALL", "KIND_LENS", "KIND_POINT", "KIND_REJECT", "RegionPlan", "plan_regions"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

KIND_BALL, KIND_LENS, KIND_POINT, KIND_REJECT = 0, 1, 2, 3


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
