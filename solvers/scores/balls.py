"""Exact distance distributions between two uniformly distributed balls.

For ``X`` uniform in ``B(c1, a)`` and ``Y`` uniform in ``B(c2, b)`` (independent; uniform in
volume in 3-D, in area for disks in 2-D), with ``delta = |c1 - c2|``, this module evaluates

    F(r) = P(|X - Y| <= r),

the distance distribution behind the uniform reading of the risk and confidence scores
(``P<(rho) = F(rho R)``, ``P>(alpha) = 1 - F(alpha R) / F(R)``), and the interval
``[d_min, d_max]`` of possible distances used by the interval reading.

Method (``notes/scores.md``). F is symmetric in ``(a, b)``: swap so that ``a >= b`` and work
in units of ``a``. Conditioning on ``t = |X - c2|``,

    F(r) = integral of dens(t) * phi(t) dt,

with ``dens`` the law of ``t`` (area of the sphere, resp. length of the circle, of radius
``t`` about ``c2`` inside ball 1, over the size of ball 1) and ``phi(t)`` the share of ball 2
within ``r`` of a point at distance ``t`` from ``c2``. ``phi`` is constant,
``min(1, (r / b)^dim)``, for ``t <= |r - b|``, a lens for ``|r - b| < t < r + b`` and 0 beyond.
The constant part integrates in closed form to ``phi * P(t <= |r - b|)``, itself a lens
(volume or area) of ball 1; only the lens part needs quadrature, on at most two pieces
split at ``|a - delta|``, where ``dens`` changes form.

* 3-D: on each piece ``dens * phi`` is a polynomial of degree <= 6, so 4 Gauss-Legendre
  nodes per piece (8 evaluations per pair and radius) integrate it exactly; F is exact up
  to rounding (<= 2e-14 against 30-digit quadrature over ~1400 near-degenerate cases).
* 2-D: the pieces have square-root behaviour at their ends; ``t = m - h cos(theta)``
  removes it and :data:`N_NODES_2D` Gauss-Legendre nodes in ``theta`` are used per piece.
  The error is ~1e-15 in generic configurations; it grows when a breakpoint of ``dens``
  lies just outside a piece (``|r - b|`` within ~1e-3 of ``|a - delta|``, in units of
  ``a``), reaching 1e-8 in the worst of ~2800 adversarial cases.

Lengths along the line of centres are carried as offsets from ``delta`` (``t - delta``,
``r - delta``), so balls that are tiny against their distance keep full accuracy.

Everything is vectorised over pairs and radii (in cache-sized blocks of pairs); per-pair
quantities are computed once and broadcast over the ``q`` radii of each pair.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidProblemError

__all__ = ["N_NODES_2D", "ball_distance_cdf", "ball_distance_interval"]

FloatArray = NDArray[np.float64]

#: Gauss-Legendre nodes per piece in 3-D (exact for the degree-6 integrand).
_X3, _W3 = np.polynomial.legendre.leggauss(4)

#: Gauss-Legendre nodes in ``theta`` per piece in 2-D (16: error up to 1e-7, 32: 2e-9).
N_NODES_2D = 24
_X2, _W2 = np.polynomial.legendre.leggauss(N_NODES_2D)
# Nodes and weights of the substitution t = m - h cos(theta), theta in [0, pi]: on a piece of
# half-width h, t = m - h * _C2 and dt = h sin(theta) dtheta: the weight of a node is h * _WS2.
_TH2 = 0.5 * np.pi * (_X2 + 1.0)
_C2 = np.cos(_TH2)
_WS2 = 0.5 * np.pi * _W2 * np.sin(_TH2)


_BLOCK_NODES = 2**15


def _as_pairs(
    delta: ArrayLike, a: ArrayLike, b: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Validate the per-pair inputs: equal 1-D shapes, finite, non-negative."""
    out = []
    for name, value in (("delta", delta), ("a", a), ("b", b)):
        arr = np.asarray(value, dtype=np.float64)
        if arr.ndim != 1:
            raise InvalidProblemError(name, f"must be a 1-D array of shape (m,), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise InvalidProblemError(name, "must be finite")
        if np.any(arr < 0.0):
            raise InvalidProblemError(name, "must be non-negative")
        out.append(arr)
    if not out[0].shape == out[1].shape == out[2].shape:
        shapes = ", ".join(str(x.shape) for x in out)
        raise InvalidProblemError("delta", f"delta, a, b must have equal shapes, got {shapes}")
    return out[0], out[1], out[2]


def ball_distance_interval(
    delta: ArrayLike, a: ArrayLike, b: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Range ``[d_min, d_max]`` of distances between two balls.

    Parameters
    ----------
    delta : array_like, shape (m,)
        Distances between the centres.
    a, b : array_like, shape (m,)
        Radii of the two balls (0 for a point).

    Returns
    -------
    d_min, d_max : ndarray, shape (m,)
        ``max(0, delta - a - b)`` and ``delta + a + b``; valid also for nested balls, whose
        distance set contains 0.

    Examples
    --------
    >>> lo, hi = ball_distance_interval([3.0, 0.5], [1.0, 2.0], [0.5, 0.5])
    >>> lo.tolist(), hi.tolist()
    ([1.5, 0.0], [4.5, 3.0])
    """
    d, ra, rb = _as_pairs(delta, a, b)
    big, small = np.maximum(ra, rb), np.minimum(ra, rb)
    # Summed in a fixed order, so that the result does not depend on the order of a and b
    # and matches the interval used by ball_distance_cdf to the last bit.
    return np.maximum(0.0, d - big - small), d + big + small


# The lens helpers take the triangle "excesses" of the sides (r1, r2, dist) from the caller,
# g0 = r1 + r2 - dist, g1 = dist + r1 - r2, g2 = dist + r2 - r1, s = r1 + r2 + dist, so
# that they can be formed from accurately known differences (see _cdf).


def _lens3(
    r1: FloatArray,
    r2: FloatArray,
    dist: FloatArray,
    g0: FloatArray,
    g1: FloatArray,
    g2: FloatArray,
) -> FloatArray:
    """Volume of ``B(0, r1) ∩ B(dist e, r2)`` over ``4 pi / 3``, for ``|r1 - r2| < dist < r1 + r2``.

    Sum of the two caps ``h^2 (3 R - h) / 4``, with cap heights ``g0 g2 / (2 dist)`` and
    ``g0 g1 / (2 dist)``: products of small factors, which stay accurate when one radius is
    much smaller than the other.
    """
    k = g0 / (2.0 * dist)
    h1 = g2 * k
    h2 = g1 * k
    out: FloatArray = 0.25 * (h1 * h1 * (3.0 * r1 - h1) + h2 * h2 * (3.0 * r2 - h2))
    return out


def _x_minus_sin(x: FloatArray) -> FloatArray:
    """``x - sin(x)`` for ``0 <= x <= 0.25`` by its Taylor series (relative error ~3e-16)."""
    x2 = x * x
    inner = 1.0 - x2 / 110.0 * (1.0 - x2 / 156.0)
    out: FloatArray = (x * x2 / 6.0) * (
        1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0 * inner))
    )
    return out


def _lens2(
    r1: FloatArray,
    r2: FloatArray,
    dist: FloatArray,
    g0: FloatArray,
    g1: FloatArray,
    g2: FloatArray,
    s: FloatArray,
    thin: tuple[bool, bool],
) -> FloatArray:
    """Area of ``B(0, r1) ∩ B(dist e, r2)`` in the plane, for ``|r1 - r2| < dist < r1 + r2``.

    Sum of the two circular segments ``R^2 (theta - sin theta cos theta)``. The half-angles
    come from ``arctan2`` (well conditioned, unlike ``arccos`` near +-1) with ``q = 2 dist y``
    (y the half chord) from Heron's formula. The segment of a circle much larger than the
    other is thin and cancels in that form; ``thin`` selects the circles whose segment is
    evaluated by the series of ``x - sin x`` where its angle is small.
    """
    q = np.sqrt(np.maximum(g0 * g1 * g2 * s, 0.0))
    quarter = 0.25 / (dist * dist)
    out = np.zeros(np.broadcast_shapes(q.shape, r1.shape, r2.shape))
    for radius, cos_num, stable in (
        (r1, 2.0 * dist * r1 - g0 * g2, thin[0]),
        (r2, 2.0 * dist * r2 - g0 * g1, thin[1]),
    ):
        theta = np.arctan2(q, cos_num)
        # R^2 sin(theta) cos(theta) = q * cos_num / (4 dist^2), from the same triangle.
        seg = radius * radius * theta - q * cos_num * quarter
        if stable:
            seg = np.where(theta < 0.125, 0.5 * radius * radius * _x_minus_sin(2.0 * theta), seg)
        out += seg
    return out


def _near_fraction(e: FloatArray, d: FloatArray, dim: int) -> FloatArray:
    """Share of the unit ball ``B(c1, 1)`` within ``d + e`` of ``c2``, where ``|c1 - c2| = d``."""
    rho = d + e
    g0, g1, g2 = 1.0 + e, 1.0 - e, 2.0 * d + e - 1.0
    # Feed the lens formula harmless values outside its range, where it is not used.
    lens_case = (g0 > 0.0) & (g1 > 0.0) & (g2 > 0.0)
    dist = np.where(lens_case, d, 1.0)
    h0, h1, h2 = (np.where(lens_case, g, 0.0) for g in (g0, g1, g2))
    one = np.ones_like(rho)
    if dim == 3:
        lens = _lens3(one, rho, dist, h0, h1, h2)
    else:
        lens = _lens2(one, rho, dist, h0, h1, h2, 2.0 * d + e + 1.0, (True, True)) / np.pi
    # Disjoint, ball 1 inside the other, the other inside ball 1, overlapping.
    out: FloatArray = np.where(
        lens_case, lens, np.where(g0 <= 0.0, 0.0, np.where(g1 <= 0.0, 1.0, rho**dim))
    )
    return out


def _cdf(d: FloatArray, b: FloatArray, rho: FloatArray, dim: int) -> FloatArray:
    """F for a unit ball 1 and ``b <= 1``; d, b shape (m, 1), ``rho = r - d`` shape (m, q).

    Distances ``t`` from ``c2`` are handled as ``tau = t - d`` and radii as ``rho = r - d``:
    when the balls are small against their distance, every factor that vanishes at a
    breakpoint is then a sum of small terms instead of a difference of large ones.
    """
    r = d + rho
    b_safe = np.where(b > 0.0, b, 1.0)
    # Constant part of phi: t <= |r - b|, where e = |r - b| - d.
    e = np.where(r >= b, rho - b, b - r - d)
    inside = np.where(r >= b, 1.0, np.minimum(r / b_safe, 1.0) ** dim)
    f = inside * _near_fraction(e, d, dim)

    # Lens part: |r - b| < t < r + b, within the support of t (t >= d - 1, t <= 1 + d), split
    # at |1 - d| where the law of t changes form. Bounds as tau = t - d.
    lo = np.maximum(e, np.maximum(-1.0, -d))
    hi = np.maximum(np.minimum(rho + b, 1.0), lo)
    cut = np.clip(np.where(d <= 1.0, 1.0 - 2.0 * d, -1.0), lo, hi)
    mid = np.stack([lo + cut, cut + hi], axis=-1) * 0.5
    half = np.stack([cut - lo, hi - cut], axis=-1) * 0.5
    # Empty pieces get weight 0; keep their nodes at t >= 1 so that every term is finite.
    mid = np.where(half > 0.0, mid, np.maximum(1.0 - d, 0.0)[..., None])
    if dim == 3:
        tau = mid[..., None] + half[..., None] * _X3  # (m, q, 2 pieces, 4 nodes)
    else:
        tau = mid[..., None] - half[..., None] * _C2  # (m, q, 2 pieces, N_NODES_2D)
    d4, b4 = d[..., None, None], b[..., None, None]
    r4, rho4 = r[..., None, None], rho[..., None, None]
    t = d4 + tau
    g0 = (rho4 + b4) - tau
    g1 = (2.0 * d4 + rho4 - b4) + tau
    g2 = (b4 - rho4) + tau
    ends = (1.0 - tau) * (1.0 + tau)
    if dim == 3:
        # Law of t: sphere area inside ball 1 over its volume; times the lens fraction of
        # ball 2 this is a polynomial of degree <= 6 on each piece.
        in_ball = tau <= 1.0 - 2.0 * d4  # t <= 1 - d: the sphere |x - c2| = t is in ball 1
        dens = np.where(in_ball, 3.0 * t * t, (0.75 / np.where(d4 > 0.0, d4, 1.0)) * t * ends)
        phi = _lens3(r4, b4, t, g0, g1, g2)
        w = half * (1.0 / b_safe**3)[..., None]
        weights = _W3
    else:
        # Law of t: arc 2 t psi of the circle |x - c2| = t inside disk 1, over pi. Inside
        # (t <= 1 - d) the clipped q is +0 and the cosine term negative, so psi = pi.
        q = ends * (2.0 * d4 + tau - 1.0) * (2.0 * d4 + tau + 1.0)
        psi = np.arctan2(np.sqrt(np.maximum(q, 0.0)), 2.0 * d4 * t - ends)
        dens = (2.0 / np.pi) * t * psi
        # Only the segment of the r-circle can be thin against disk 2 (r >> b).
        phi = _lens2(r4, b4, t, g0, g1, g2, g1 + 2.0 * b4, (True, False))
        w = half * (1.0 / (np.pi * b_safe * b_safe))[..., None]
        weights = _WS2
    out: FloatArray = f + np.einsum("...p,k,...pk->...", w, weights, dens * phi)
    return out


def ball_distance_cdf(
    delta: ArrayLike, a: ArrayLike, b: ArrayLike, r: ArrayLike, dim: int = 3
) -> FloatArray:
    """Distance distribution ``F(r) = P(|X - Y| <= r)`` between two uniform balls.

    ``X`` is uniform in ``B(c1, a)``, ``Y`` uniform in ``B(c2, b)``, independent, with
    ``delta = |c1 - c2|``; uniform in volume for ``dim = 3`` and in area (disks) for
    ``dim = 2``.

    Parameters
    ----------
    delta : array_like, shape (m,)
        Distances between the centres, finite and >= 0.
    a, b : array_like, shape (m,)
        Radii, finite and >= 0; a radius of 0 is a point.
    r : array_like, shape (m,) or (m, q)
        Radii at which to evaluate F, ``q`` per pair. Negative values give 0, values at or
        beyond ``delta + a + b`` (including ``inf``) give 1; NaN is rejected.
    dim : {3, 2}
        Dimension.

    Returns
    -------
    ndarray, shape of ``r``
        ``F(r)`` in [0, 1]. Exact up to rounding in 3-D; in 2-D the quadrature error is
        below ~1e-8 (see the module docstring). Two points give ``1[delta <= r]``;
        otherwise F is continuous and non-decreasing in ``r``.

    Examples
    --------
    >>> f = ball_distance_cdf([0.8], [0.25], [0.25], [[0.5, 0.8, 1.0]])
    >>> bool(abs(f[0, 0] - 0.0152) < 1e-3)
    True
    >>> ball_distance_cdf([0.0, 1.0], [0.0, 0.0], [0.0, 0.0], [0.5, 0.5]).tolist()
    [1.0, 0.0]
    """
    if dim not in (2, 3):
        raise InvalidProblemError("dim", f"must be 2 or 3, got {dim!r}")
    d, ra, rb = _as_pairs(delta, a, b)
    rr = np.asarray(r, dtype=np.float64)
    m = d.shape[0]
    if rr.ndim not in (1, 2) or rr.shape[0] != m:
        raise InvalidProblemError("r", f"must have shape ({m},) or ({m}, q), got {rr.shape}")
    if np.any(np.isnan(rr)):
        raise InvalidProblemError("r", "must not contain NaN")
    r2 = rr[:, None] if rr.ndim == 1 else rr

    # Symmetric in (a, b): integrate over the larger ball, so that a = 0 means two points.
    big = np.maximum(ra, rb)[:, None]
    small = np.minimum(ra, rb)[:, None]
    dc = d[:, None]
    d_min = np.maximum(0.0, dc - big - small)
    d_max = dc + big + small
    point = big <= 0.0
    # Work in units of the larger radius. F is 0 up to d_min and 1 from d_max on, so radii
    # are clipped to that range (keeping infinities out), and passed as r - delta, which is
    # exact when r is near delta. Capping the centre distance at 1e100 radii changes F by a
    # relative ~1e-100 only, and keeps cubes finite.
    inv = 1.0 / np.where(point, 1.0, big)
    d_n = np.minimum(dc * inv, 1e100)
    b_n = small * inv
    b_n = np.where(b_n > 1e-100, b_n, 0.0)  # keeps b^3 from underflowing to 0
    rho = (np.clip(r2, d_min, d_max) - dc) * inv
    d_n, rho = np.where(point, 0.0, d_n), np.where(point, 0.0, rho)  # placeholder for points
    # Two points need no quadrature (idealised methods pose only points): integrate the
    # other pairs only, in blocks that keep the node arrays cache-sized (~2^15 nodes).
    f = np.zeros_like(rho)
    balls = np.flatnonzero(~point[:, 0])
    nodes = 2 * (_X3.size if dim == 3 else _X2.size) * max(rho.shape[1], 1)
    block = max(1, _BLOCK_NODES // nodes)
    for s in range(0, balls.size, block):
        rows = balls[s : s + block]
        f[rows] = _cdf(d_n[rows], b_n[rows], rho[rows], dim)
    f = np.clip(f, 0.0, 1.0)
    f = np.where(r2 >= d_max, 1.0, np.where(r2 <= d_min, 0.0, f))
    f = np.where(point, (dc <= r2).astype(np.float64), f)
    result: FloatArray = f.reshape(rr.shape)
    return result
