"""Line-smoothed distance distributions between intersections of balls.

Line-smoothed estimator of ``F_ij(r) = P(|X_i - X_j| <= r)`` (``X_i`` uniform in region i):
for a pair of samples ``(x, y)`` take the line through them. By the Blaschke–Petkantschin
formula, given that line the pair ``(s, t)`` of positions on the two chords has density
proportional to ``|s - t|^(dim - 1)``, so averaging the exact conditional probability
``P(|s - t| <= r | line)`` over the sample pairs is unbiased and much smoother than counting.
With ``D = t - s`` the chord difference has a trapezoidal density, hence the conditional
probability is a ratio of integrals of ``trapezoid(D) |D|^(dim - 1)``: piecewise polynomials
of degree <= 3 with breakpoints at the trapezoid corners and at 0, integrated exactly by a
2-point Gauss–Legendre rule per piece (all terms positive: no cancellation, even for tiny
chords far apart). Degenerate chords (point regions) are the limit of a flat trapezoid; two
point regions give the indicator of their distance.

The hot loops are compiled with numba and run over (pair, sample) without Python loops;
:mod:`._intersections_numpy` is their pure-numpy twin (``backend="numpy"``, and the default
when numba is not installed), vectorised over pairs, samples and radii.
Distance bounds (``d_min``, ``d_max``) of the same regions are in :mod:`.bounds`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._graph_kernels import NUMBA_AVAILABLE, njit
from ..errors import InvalidProblemError
from ..geometry import PackedRegions
from ._intersections_numpy import smoothed_kernel_numpy

__all__ = ["BACKENDS", "smoothed_distance_cdf"]

#: Kernel backends of the distance distributions and bounds.
BACKENDS = ("auto", "numba", "numpy")

# Compiled kernels; the numpy error model gives inf/nan instead of raising (and vectorises).
_jit = njit(cache=True, error_model="numpy")

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_GL = 1.0 / np.sqrt(3.0)  # 2-point Gauss-Legendre node (weights 1): exact up to degree 3


def _resolve_backend(backend: str) -> str:
    """``"numba"`` or ``"numpy"``: ``"auto"`` is numba when it is installed."""
    if backend not in BACKENDS:
        raise InvalidProblemError("backend", f"expected one of {BACKENDS}, got {backend!r}")
    if backend == "numba" and not NUMBA_AVAILABLE:
        raise InvalidProblemError("backend", "numba is not installed")
    if backend == "auto":
        return "numba" if NUMBA_AVAILABLE else "numpy"
    return backend


def _check_pairs(regions: PackedRegions, pairs: ArrayLike) -> IntArray:
    arr = np.asarray(pairs)
    if arr.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != 2 or not np.issubdtype(arr.dtype, np.integer):
        raise InvalidProblemError(
            "pairs", f"must be an integer array of shape (m, 2), got {arr.dtype} {arr.shape}"
        )
    n = regions.centres.shape[0]
    if np.any(arr < 0) or np.any(arr >= n):
        raise InvalidProblemError("pairs", f"region indices must lie in [0, {n})")
    if np.any(arr[:, 0] == arr[:, 1]):
        raise InvalidProblemError("pairs", "a pair must join two different regions")
    return np.ascontiguousarray(arr, dtype=np.int64)


# --------------------------------------------------------------------------------------------
# Line-smoothed distance distribution
# --------------------------------------------------------------------------------------------


@_jit
def _chords(
    cen: FloatArray,
    rad: FloatArray,
    nb: int,
    x: FloatArray,
    u: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
) -> None:
    """Chords ``[lo, hi]`` of the lines ``x[:, k] + s u[:, k]`` with the region.

    Arrays are (dim, M) so that the loop over samples is contiguous (and vectorisable).
    """
    dim, n_s = x.shape
    for k in range(n_s):
        lo[k] = -np.inf
        hi[k] = np.inf
    for b in range(nb):
        rr = rad[b] * rad[b]
        if dim == 3:
            c0, c1, c2 = cen[b, 0], cen[b, 1], cen[b, 2]
            for k in range(n_s):
                w0, w1, w2 = x[0, k] - c0, x[1, k] - c1, x[2, k] - c2
                bb = u[0, k] * w0 + u[1, k] * w1 + u[2, k] * w2
                disc = bb * bb - (w0 * w0 + w1 * w1 + w2 * w2 - rr)
                s = np.sqrt(disc if disc > 0.0 else 0.0)
                lo[k] = max(lo[k], -bb - s)
                hi[k] = min(hi[k], s - bb)
        else:
            c0, c1 = cen[b, 0], cen[b, 1]
            for k in range(n_s):
                w0, w1 = x[0, k] - c0, x[1, k] - c1
                bb = u[0, k] * w0 + u[1, k] * w1
                disc = bb * bb - (w0 * w0 + w1 * w1 - rr)
                s = np.sqrt(disc if disc > 0.0 else 0.0)
                lo[k] = max(lo[k], -bb - s)
                hi[k] = min(hi[k], s - bb)
    for k in range(n_s):  # the line passes through x, which rounding must not exclude
        lo[k] = min(lo[k], 0.0)
        hi[k] = max(hi[k], 0.0)


@_jit
def _piece(a: float, b: float, lo: float, hi: float, inv_lmin: float, cubic: bool) -> float:
    """Exact integral over [a, b] of trapezoid(D) * |D|^(dim-1) (no breakpoint inside)."""
    if b <= a:
        return 0.0
    h = 0.5 * (b - a)
    mid = 0.5 * (a + b)
    total = 0.0
    for node in (-_GL, _GL):
        d = mid + h * node
        g = 1.0
        if inv_lmin > 0.0:
            g = min(1.0, (d - lo) * inv_lmin, (hi - d) * inv_lmin)
        ad = abs(d)
        total += g * (ad * ad if cubic else ad)
    return h * total


@_jit
def _window(
    a: float, b: float, lo: float, hi: float, m1: float, m2: float, inv_lmin: float, cubic: bool
) -> float:
    """Integral over a window [a, b] of [lo, hi], split at the corners m1 <= m2 and at 0."""
    p1 = min(max(m1, a), b)
    p2 = min(max(m2, a), b)
    p3 = min(max(0.0, a), b)
    if p3 < p1:
        p1, p2, p3 = p3, p1, p2
    elif p3 < p2:
        p2, p3 = p3, p2
    return (
        _piece(a, p1, lo, hi, inv_lmin, cubic)
        + _piece(p1, p2, lo, hi, inv_lmin, cubic)
        + _piece(p2, p3, lo, hi, inv_lmin, cubic)
        + _piece(p3, b, lo, hi, inv_lmin, cubic)
    )


@_jit
def _smoothed_kernel(
    centres: FloatArray,
    radii: FloatArray,
    n_balls: IntArray,
    pairs: IntArray,
    rq: FloatArray,
    st: FloatArray,
) -> FloatArray:
    """Mean over samples of P(|s - t| <= r | line); samples transposed to (n, dim, M)."""
    m, q = rq.shape
    dim, n_s = st.shape[1], st.shape[2]
    cubic = dim == 3
    out = np.zeros((m, q))
    for p in range(m):
        i, j = pairs[p, 0], pairs[p, 1]
        x, y = st[i], st[j]
        u = np.empty((dim, n_s))
        length = np.zeros(n_s)
        for t in range(dim):
            for k in range(n_s):
                u[t, k] = y[t, k] - x[t, k]
                length[k] += u[t, k] * u[t, k]
        for k in range(n_s):
            length[k] = np.sqrt(length[k])
            if length[k] > 0.0:
                for t in range(dim):
                    u[t, k] /= length[k]
            else:  # coincident samples: any line through them (a null event)
                for t in range(dim):
                    u[t, k] = 1.0 if t == 0 else 0.0
        a1, b1 = np.empty(n_s), np.empty(n_s)
        a2, b2 = np.empty(n_s), np.empty(n_s)
        _chords(centres[i], radii[i], n_balls[i], x, u, a1, b1)
        _chords(centres[j], radii[j], n_balls[j], y, u, a2, b2)
        acc = np.zeros(q)
        for k in range(n_s):
            # D = t - s with s in [a1, b1] (from x) and t in length + [a2, b2] (from y).
            lo = length[k] + a2[k] - b1[k]
            hi = length[k] + b2[k] - a1[k]
            l1, l2 = b1[k] - a1[k], b2[k] - a2[k]
            lmin, lmax = min(l1, l2), max(l1, l2)
            reach = max(-lo, hi)
            near = 0.0 if lo <= 0.0 <= hi else min(abs(lo), abs(hi))
            den = -1.0
            for c in range(q):
                r = rq[p, c]
                if lmax <= 0.0:
                    acc[c] += 1.0 if abs(lo) <= r else 0.0
                elif r >= reach:
                    acc[c] += 1.0
                elif r > near:
                    # The ratio is scale-free: integrate in units of reach (no underflow).
                    sc = 1.0 / reach
                    lo_s, hi_s, lmin_s = lo * sc, hi * sc, lmin * sc
                    inv_lmin = 1.0 / lmin_s if lmin_s > 0.0 else 0.0
                    m1, m2 = lo_s + lmin_s, hi_s - lmin_s
                    if den < 0.0 and cubic:  # ∫ trapezoid D^2 = lmax E[D^2], in closed form
                        mu = 0.5 * (lo_s + hi_s)
                        l1_s, l2_s = l1 * sc, l2 * sc
                        den = max(l1_s, l2_s) * (mu * mu + (l1_s * l1_s + l2_s * l2_s) / 12.0)
                    elif den < 0.0:
                        den = _window(lo_s, hi_s, lo_s, hi_s, m1, m2, inv_lmin, cubic)
                    r_s = r * sc
                    num = _window(
                        max(lo_s, -r_s), min(hi_s, r_s), lo_s, hi_s, m1, m2, inv_lmin, cubic
                    )
                    acc[c] += min(num / den, 1.0)
        for c in range(q):
            out[p, c] = acc[c] / n_s
    return out


def smoothed_distance_cdf(
    regions: PackedRegions,
    pairs: ArrayLike,
    radii: ArrayLike,
    samples: FloatArray,
    backend: str = "auto",
) -> FloatArray:
    """Line-smoothed estimate of ``F_ij(r) = P(|X_i - X_j| <= r)``, shape (m, q).

    Parameters
    ----------
    regions : PackedRegions
    pairs : int array (m, 2)
        Indices of two different regions per pair.
    radii : float array (q,) or (m, q)
        Distances ``r`` at which ``F`` is wanted (shared or per pair).
    samples : float array (n, M, dim)
        Uniform samples of every region, e.g. from :func:`~.sampling.sample_regions`; sample
        ``k`` of region i is paired with sample ``k`` of region j.
    backend : {"auto", "numba", "numpy"}
        Compiled kernel or its pure-numpy twin (same operations, same results up to
        rounding); ``"auto"`` is numba when it is installed.

    Returns
    -------
    ndarray (m, q)
        Unbiased estimates in [0, 1], non-decreasing in ``r`` along each row.

    Examples
    --------
    >>> from solvers.geometry import Region, pack_regions
    >>> from solvers.scores.sampling import sample_regions
    >>> regs = pack_regions([Region.ball([0, 0, 0], 0.0), Region.ball([1, 0, 0], 0.0)])
    >>> pts = sample_regions(regs, 8)
    >>> smoothed_distance_cdf(regs, np.array([[0, 1]]), np.array([0.5, 1.5]), pts).tolist()
    [[0.0, 1.0]]
    >>> smoothed_distance_cdf(
    ...     regs, np.array([[0, 1]]), np.array([0.5, 1.5]), pts, backend="numpy"
    ... ).tolist()
    [[0.0, 1.0]]
    """
    kernel = _smoothed_kernel if _resolve_backend(backend) == "numba" else smoothed_kernel_numpy
    pairs_arr = _check_pairs(regions, pairs)
    m = len(pairs_arr)
    r = np.asarray(radii, dtype=np.float64)
    if r.ndim == 1:
        r = np.broadcast_to(r, (m, r.shape[0]))
    if r.ndim != 2 or r.shape[0] != m:
        raise InvalidProblemError("radii", f"must have shape (q,) or ({m}, q), got {r.shape}")
    if not np.all(np.isfinite(r)):
        raise InvalidProblemError("radii", "must be finite")
    pts = np.ascontiguousarray(samples, dtype=np.float64)
    n, _, dim = regions.centres.shape
    if pts.ndim != 3 or pts.shape[0] != n or pts.shape[2] != dim or pts.shape[1] == 0:
        raise InvalidProblemError("samples", f"must have shape ({n}, M, {dim}), got {pts.shape}")
    if m == 0 or r.shape[1] == 0:
        return np.zeros((m, r.shape[1]))
    out = kernel(
        np.ascontiguousarray(regions.centres, dtype=np.float64),
        np.ascontiguousarray(regions.radii, dtype=np.float64),
        np.ascontiguousarray(regions.n_balls, dtype=np.int64),
        pairs_arr,
        np.ascontiguousarray(r),
        np.ascontiguousarray(pts.transpose(0, 2, 1)),
    )
    # Each radius is integrated separately; enforce the monotonicity rounding could break.
    order = np.argsort(r, axis=1, kind="stable")
    mono = np.maximum.accumulate(np.take_along_axis(out, order, axis=1), axis=1)
    np.put_along_axis(out, order, mono, axis=1)
    return np.clip(out, 0.0, 1.0)
