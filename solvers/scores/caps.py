"""Heights of spherical caps and circular segments of a given size: the inverse volume maps.

Sampling a lens (two balls) uniformly inverts its volume marginal along the axis, which
needs the height of a cap (3-D) or segment (2-D) of a ball with a prescribed volume or
area. In 3-D that is the trigonometric root of a cubic; in 2-D a Kepler-type equation
``phi - sin(phi) = m``, solved by Newton. Both are vectorised over caps.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["cap_heights"]

FloatArray = NDArray[np.float64]

_NEWTON_STEPS = 12


def _phi_minus_sin(phi: FloatArray) -> FloatArray:
    """``phi - sin(phi)``, by its series below 0.25 where the difference cancels."""
    p2 = phi * phi
    # six terms: the first omitted one is below 1e-18 of the sum for phi < 0.25 (four
    # terms left about 2e-12 of it near 0.25)
    series = 1.0 - p2 / 110.0 * (1.0 - p2 / 156.0)
    series = phi * p2 / 6.0 * (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0 * (1.0 - p2 / 72.0 * series)))
    return np.where(phi < 0.25, series, phi - np.sin(phi))


def _segment_angle(m: FloatArray) -> FloatArray:
    """The central angle ``phi`` in [0, pi] with ``phi - sin(phi) = m``, by Newton from above."""
    s = np.cbrt(6.0 * m)
    phi = np.minimum(s + s * s * s / 60.0, np.pi)  # two terms of the inverse series
    live = np.arange(len(phi))
    for _ in range(_NEWTON_STEPS):  # each entry stops on its own once its step is tiny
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


def cap_heights(r: FloatArray, size: FloatArray, dim: int) -> FloatArray:
    """Heights of the caps (3-D) or circular segments (2-D) of radius ``r`` with that size.

    Examples
    --------
    >>> h = cap_heights(np.array([1.0, 1.0]), np.array([np.pi / 2, np.pi]), 2)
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
        # t^2 (3 - t) = 4 w with t = h / r in [0, 2]: the trigonometric root of the cubic,
        # t = 1 + 2 cos((2 pi - arccos(1 - 2w)) / 3), written without its two cancellations
        # (1 - 2w, and 1 + 2 cos(.) near t = 0) that lost all digits of thin caps (w < 1e-16)
        x = 2.0 * np.arcsin(np.sqrt(w)) / 3.0  # = arccos(1 - 2w) / 3
        t = 2.0 * np.sin(0.5 * x) ** 2 + np.sqrt(3.0) * np.sin(x)
        out[pos] = rp * np.minimum(np.maximum(t, 0.0), 2.0)
        return out
    big_m = np.minimum(np.maximum(2.0 * sp / (rp * rp), 0.0), 2.0 * np.pi)
    flip = big_m > np.pi  # solved on [0, pi] using the symmetry
    phi = _segment_angle(np.where(flip, 2.0 * np.pi - big_m, big_m))
    phi = np.where(flip, 2.0 * np.pi - phi, phi)
    out[pos] = 2.0 * rp * np.sin(0.25 * phi) ** 2
    return out
