"""Pure-numpy twin of the compiled line-smoothed estimator of :mod:`.intersections`.

Same method and the same floating-point operations in the same order as the compiled kernel
(the method is described in :mod:`.intersections`), vectorised across pairs, samples and
radii instead of looping over them. Python's ``min`` / ``max`` (which numba reproduces) keep
the first argument unless the second compares strictly smaller / larger; :func:`_pymin` and
:func:`_pymax` do the same, so even ties and NaNs resolve as in the kernel. The per-pair sum
over samples is a running (cumulative) sum, the kernel's order, so the two backends agree to
the last bit in practice rather than only to rounding.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["smoothed_kernel_numpy"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

_GL = 1.0 / np.sqrt(3.0)  # 2-point Gauss-Legendre node, as in the compiled kernel

# Elements of one (pairs, samples, radii) block; bounds the temporaries to a few MB each.
_BLOCK = 1 << 18


def _pymin(acc: FloatArray | float, value: FloatArray | float) -> FloatArray:
    """Python's ``min(acc, value)``: ``value`` only if it compares strictly smaller."""
    return np.where(np.less(value, acc), value, acc)


def _pymax(acc: FloatArray | float, value: FloatArray | float) -> FloatArray:
    """Python's ``max(acc, value)``: ``value`` only if it compares strictly larger."""
    return np.where(np.greater(value, acc), value, acc)


def _chords(
    cen: FloatArray, rad: FloatArray, nb: IntArray, x: FloatArray, u: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Chords ``[lo, hi]`` of the lines ``x + s u`` with the regions, each (P, M).

    ``cen`` (P, K, dim), ``rad`` (P, K), ``nb`` (P,) describe the region of each pair;
    ``x``, ``u`` are (P, dim, M). Padding balls (index >= nb) are left out.
    """
    dim = x.shape[1]
    lo = np.full(x[:, 0].shape, -np.inf)
    hi = np.full(x[:, 0].shape, np.inf)
    for b in range(cen.shape[1]):  # balls of a region: a small count
        # padding balls are left out (most regions are single balls)
        real = np.flatnonzero(b < nb)
        if len(real) == 0:
            break
        rows: slice | IntArray = slice(None) if len(real) == len(nb) else real
        xs, us = x[rows], u[rows]
        w = [xs[:, t] - cen[rows, b, t, None] for t in range(dim)]
        bb = us[:, 0] * w[0] + us[:, 1] * w[1]
        ww = w[0] * w[0] + w[1] * w[1]
        if dim == 3:
            bb = bb + us[:, 2] * w[2]
            ww = ww + w[2] * w[2]
        rr = (rad[rows, b] * rad[rows, b])[:, None]
        disc = bb * bb - (ww - rr)
        s = np.sqrt(np.where(disc > 0.0, disc, 0.0))
        lo[rows] = _pymax(lo[rows], -bb - s)
        hi[rows] = _pymin(hi[rows], s - bb)
    # the line passes through x, which rounding must not exclude
    return _pymin(lo, 0.0), _pymax(hi, 0.0)


def _piece(
    a: FloatArray, b: FloatArray, lo: FloatArray, hi: FloatArray, inv: FloatArray, cubic: bool
) -> FloatArray:
    """Exact integral over [a, b] of trapezoid(D) * |D|^(dim-1) (no breakpoint inside)."""
    h = 0.5 * (b - a)
    mid = 0.5 * (a + b)
    total = np.zeros_like(h)
    for node in (-_GL, _GL):
        d = mid + h * node
        g = np.where(inv > 0.0, _pymin(_pymin(1.0, (d - lo) * inv), (hi - d) * inv), 1.0)
        ad = np.abs(d)
        total = total + g * (ad * ad if cubic else ad)
    return np.where(b <= a, 0.0, h * total)


def _window(
    a: FloatArray,
    b: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    m1: FloatArray,
    m2: FloatArray,
    inv: FloatArray,
    cubic: bool,
) -> FloatArray:
    """Integral over a window [a, b] of [lo, hi], split at the corners m1 <= m2 and at 0."""
    p1 = _pymin(_pymax(m1, a), b)
    p2 = _pymin(_pymax(m2, a), b)
    p3 = _pymin(_pymax(0.0, a), b)
    first = p3 < p1  # the kernel's two swaps that sort (p1, p2, p3)
    second = ~first & (p3 < p2)
    p1, p2, p3 = (
        np.where(first, p3, p1),
        np.where(first, p1, np.where(second, p3, p2)),
        np.where(first, p2, np.where(second, p2, p3)),
    )
    return (
        _piece(a, p1, lo, hi, inv, cubic)
        + _piece(p1, p2, lo, hi, inv, cubic)
        + _piece(p2, p3, lo, hi, inv, cubic)
        + _piece(p3, b, lo, hi, inv, cubic)
    )


def _block(
    centres: FloatArray,
    radii: FloatArray,
    n_balls: IntArray,
    pairs: IntArray,
    rq: FloatArray,
    st: FloatArray,
) -> FloatArray:
    """Mean over samples of P(|s - t| <= r | line) for a block of pairs, (P, q)."""
    i, j = pairs[:, 0], pairs[:, 1]
    x, y = st[i], st[j]  # (P, dim, M)
    dim, n_s = st.shape[1], st.shape[2]
    cubic = dim == 3
    u = y - x
    length = u[:, 0] * u[:, 0]
    for t in range(1, dim):
        length = length + u[:, t] * u[:, t]
    length = np.sqrt(length)
    # coincident samples: any line through them (a null event); the kernel takes e_0
    axis0 = (np.arange(dim) == 0).astype(np.float64)[None, :, None]
    pos = (length > 0.0)[:, None, :]
    u = np.where(pos, u / np.where(pos, length[:, None, :], 1.0), axis0)
    a1, b1 = _chords(centres[i], radii[i], n_balls[i], x, u)
    a2, b2 = _chords(centres[j], radii[j], n_balls[j], y, u)
    # D = t - s with s in [a1, b1] (from x) and t in length + [a2, b2] (from y).
    lo = length + a2 - b1
    hi = length + b2 - a1
    l1, l2 = b1 - a1, b2 - a2
    lmin, lmax = _pymin(l1, l2), _pymax(l1, l2)
    reach = _pymax(-lo, hi)
    near = np.where((lo <= 0.0) & (hi >= 0.0), 0.0, _pymin(np.abs(lo), np.abs(hi)))
    r = rq[:, None, :]  # (P, 1, q) against per-sample (P, M, 1)
    lo3, reach3 = lo[..., None], reach[..., None]
    point = (lmax <= 0.0)[..., None]
    contrib = np.where(point, (np.abs(lo3) <= r).astype(np.float64), 0.0)
    full = r >= reach3
    contrib = np.where(~point & full, 1.0, contrib)
    need = ~point & ~full & (r > near[..., None])
    p, k, c = np.nonzero(need)
    if len(p):
        contrib[p, k, c] = _ratio(
            lo[p, k], hi[p, k], l1[p, k], l2[p, k], lmin[p, k], reach[p, k], rq[p, c], cubic
        )
    # running sum over samples: the kernel's summation order
    return np.cumsum(contrib, axis=1)[:, -1, :] / n_s


def _ratio(
    lo: FloatArray,
    hi: FloatArray,
    l1: FloatArray,
    l2: FloatArray,
    lmin: FloatArray,
    reach: FloatArray,
    r: FloatArray,
    cubic: bool,
) -> FloatArray:
    """P(|D| <= r) for trapezoids with near < r < reach (flat arrays of equal length)."""
    # The ratio is scale-free: integrate in units of reach (no underflow).
    sc = 1.0 / reach
    lo_s, hi_s, lmin_s = lo * sc, hi * sc, lmin * sc
    with np.errstate(divide="ignore"):
        inv = np.where(lmin_s > 0.0, 1.0 / lmin_s, 0.0)
    m1, m2 = lo_s + lmin_s, hi_s - lmin_s
    if cubic:  # ∫ trapezoid D^2 = lmax E[D^2], in closed form
        mu = 0.5 * (lo_s + hi_s)
        l1_s, l2_s = l1 * sc, l2 * sc
        den = _pymax(l1_s, l2_s) * (mu * mu + (l1_s * l1_s + l2_s * l2_s) / 12.0)
    else:
        den = _window(lo_s, hi_s, lo_s, hi_s, m1, m2, inv, cubic)
    r_s = r * sc
    num = _window(_pymax(lo_s, -r_s), _pymin(hi_s, r_s), lo_s, hi_s, m1, m2, inv, cubic)
    return _pymin(num / den, 1.0)


def smoothed_kernel_numpy(
    centres: FloatArray,
    radii: FloatArray,
    n_balls: IntArray,
    pairs: IntArray,
    rq: FloatArray,
    st: FloatArray,
) -> FloatArray:
    """Mean over samples of P(|s - t| <= r | line); samples transposed to (n, dim, M).

    The numpy counterpart of the compiled ``_smoothed_kernel`` (same arguments, same
    result), evaluated in blocks of pairs so that the temporaries stay small.
    """
    m, q = rq.shape
    n_s = st.shape[2]
    out = np.empty((m, q))
    step = max(1, _BLOCK // max(n_s * q, 1))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for start in range(0, m, step):  # blocks of pairs, each vectorised
            sl = slice(start, start + step)
            out[sl] = _block(centres, radii, n_balls, pairs[sl], rq[sl], st)
    return out
