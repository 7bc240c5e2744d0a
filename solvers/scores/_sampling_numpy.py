"""Pure-numpy twins of the compiled kernels of :mod:`.sampling`.

:func:`cap_height_numpy`, :func:`map_proposals_numpy` and :func:`inside_all_numpy` take the
same arguments and return the same arrays as ``_cap_height`` (vectorised over its inputs),
``_map_proposals`` and ``_inside_all``. Operand order follows the compiled kernels, so the
products, sums and square roots round alike; the transcendental functions (``cos``, ``sin``,
``arccos``, ``cbrt``, powers) of numpy and of numba's libm may differ in the last bit, so
mapped points agree to a few units in the last place rather than exactly. Samples are
processed in blocks of :data:`_BLOCK` so that temporaries stay a few megabytes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["cap_height_numpy", "inside_all_numpy", "map_proposals_numpy"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

_BLOCK = 1 << 16
_NEWTON_STEPS = 12


def _phi_minus_sin(phi: FloatArray) -> FloatArray:
    """``phi - sin(phi)``, by its series below 0.25 where the difference cancels."""
    p2 = phi * phi
    series = phi * p2 / 6.0 * (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0 * (1.0 - p2 / 72.0)))
    return np.where(phi < 0.25, series, phi - np.sin(phi))


def _segment_angle(m: FloatArray) -> FloatArray:
    """The central angle ``phi`` in [0, pi] with ``phi - sin(phi) = m``, by Newton from above."""
    s = np.cbrt(6.0 * m)
    phi = np.minimum(s + s * s * s / 60.0, np.pi)  # numba's s**3 is s * s * s
    live = np.arange(len(phi))
    for _ in range(_NEWTON_STEPS):  # each entry stops on its own, as in the scalar kernel
        p = phi[live]
        deriv = 2.0 * np.sin(0.5 * p) ** 2
        moving = ~(deriv <= 1e-300)
        live, p, deriv = live[moving], p[moving], deriv[moving]
        step = (_phi_minus_sin(p) - m[live]) / deriv
        p = np.minimum(np.maximum(p - step, 0.0), np.pi)
        phi[live] = p
        live = live[~(np.abs(step) <= 1e-16 * (1.0 + p))]
        if len(live) == 0:
            break
    return phi


def cap_height_numpy(r: FloatArray, size: FloatArray, dim: int) -> FloatArray:
    """Heights of the caps (3-D) or circular segments (2-D) of radius ``r`` with that size.

    Examples
    --------
    >>> h = cap_height_numpy(np.array([1.0, 1.0]), np.array([np.pi / 2, np.pi]), 2)
    >>> np.round(h, 12).tolist()  # half and all of the unit disc
    [1.0, 2.0]
    """
    r = np.asarray(r, dtype=np.float64).ravel()
    size = np.asarray(size, dtype=np.float64).ravel()
    out = np.zeros(len(r))
    pos = r > 0.0
    rp, sp = r[pos], size[pos]
    if dim == 3:
        w = np.minimum(np.maximum(sp / (4.0 * np.pi * (rp * rp * rp) / 3.0), 0.0), 1.0)
        # t^2 (3 - t) = 4 w with t = h / r in [0, 2]: the trigonometric root of the cubic.
        t = 1.0 + 2.0 * np.cos((2.0 * np.pi - np.arccos(1.0 - 2.0 * w)) / 3.0)
        out[pos] = rp * np.minimum(np.maximum(t, 0.0), 2.0)
        return out
    big_m = np.minimum(np.maximum(2.0 * sp / (rp * rp), 0.0), 2.0 * np.pi)
    flip = big_m > np.pi  # solved on [0, pi] using the symmetry
    phi = _segment_angle(np.where(flip, 2.0 * np.pi - big_m, big_m))
    phi = np.where(flip, 2.0 * np.pi - phi, phi)
    out[pos] = 2.0 * rp * np.sin(0.25 * phi) ** 2
    return out


def _map_block(
    frame: FloatArray,
    prm: FloatArray,
    box: FloatArray,
    use_box: BoolArray,
    owner: IntArray,
    u: FloatArray,
) -> FloatArray:
    dim = u.shape[1]
    out = np.empty(u.shape)
    in_box = use_box[owner]
    b, ub = box[owner[in_box]], u[in_box]
    pts = b[:, 0].copy()
    for j in range(dim):  # corner + sum_j u_j edge_j, summed in the kernel's order
        pts += ub[:, j, None] * b[:, 1 + j]
    out[in_box] = pts
    lens = ~in_box
    f, p, ul = frame[owner[lens]], prm[owner[lens]], u[lens]
    ra, rb, d, size, size_b, scale = (p[:, t] for t in range(6))
    v = ul[:, 0] * size
    near_b = v <= size_b  # cap of ball b, else of ball a, each measured from its far end
    rc = np.where(near_b, rb, ra)
    h = cap_height_numpy(rc, np.where(near_b, v, size - v), dim)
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


def map_proposals_numpy(
    frame: FloatArray,
    prm: FloatArray,
    box: FloatArray,
    use_box: BoolArray,
    owner: IntArray,
    u: FloatArray,
) -> FloatArray:
    """Map uniforms u (N, dim) onto the lens or box proposals of regions ``owner``, (N, dim).

    Arguments as the compiled ``_map_proposals`` of :mod:`.sampling`.

    Examples
    --------
    >>> box = np.array([[[1.0, 2.0], [2.0, 0.0], [0.0, 3.0]]])  # corner, then the two edges
    >>> map_proposals_numpy(np.zeros((1, 4, 2)), np.zeros((1, 6)), box, np.array([True]),
    ...                     np.array([0]), np.array([[0.5, 0.5]])).tolist()
    [[2.0, 3.5]]
    """
    out = np.empty(u.shape)
    for lo in range(0, len(u), _BLOCK):  # blocks bound the temporaries, not a loop per sample
        sl = slice(lo, lo + _BLOCK)
        out[sl] = _map_block(frame, prm, box, use_box, owner[sl], u[sl])
    return out


def inside_all_numpy(
    centres: FloatArray, radii: FloatArray, n_balls: IntArray, owner: IntArray, pts: FloatArray
) -> BoolArray:
    """Whether each point lies in every ball of its region ``owner``, (N,).

    Examples
    --------
    >>> c, r = np.array([[[0.0, 0.0], [1.0, 0.0]]]), np.ones((1, 2))
    >>> inside_all_numpy(c, r, np.array([2]), np.array([0, 0]),
    ...                  np.array([[0.5, 0.0], [-0.5, 0.0]])).tolist()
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
