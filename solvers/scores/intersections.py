"""Distance distributions and distance bounds between intersections of balls.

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

Distance bounds use exact face candidates of an intersection of balls (spherical patches,
circles where two spheres meet, vertices where three meet): the projection onto a region and
its support function are the best feasible candidate. ``d_min`` comes from alternating
projections, certified by the support-function bound
``d >= min_{y in B} u.y - max_{x in A} u.x``; ``d_max`` maximises the convex function
``h_A(u) + h_B(-u)`` over unit directions by monotone ascent (``u <- x - y``) from candidate
directions (centre lines, cap-to-circle and vertex lines) and a direction grid.

The hot loops are compiled with numba and run over (pair, sample) without Python loops.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidProblemError
from ..geometry import PackedRegions

__all__ = ["distance_bounds", "smoothed_distance_cdf"]

# Compiled kernels; the numpy error model gives inf/nan instead of raising (and vectorises).
_jit = njit(cache=True, error_model="numpy")

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_GL = 1.0 / np.sqrt(3.0)  # 2-point Gauss-Legendre node (weights 1): exact up to degree 3
#: Relative feasibility tolerance of face candidates.
FEAS_TOL = 1e-10
#: Alternating projections stop when the certified gap is below this (relative to the scale).
GAP_TOL = 1e-13
MAX_PROJECTIONS = 3000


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
                    if den < 0.0:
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
    regions: PackedRegions, pairs: ArrayLike, radii: ArrayLike, samples: FloatArray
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
    """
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
    out = _smoothed_kernel(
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


# --------------------------------------------------------------------------------------------
# Faces of an intersection of balls: circles where two spheres meet, vertices where three do.
# Scalar loops (no array expressions) keep the compiled code small and allocation-free.
# --------------------------------------------------------------------------------------------


@_jit
def _dot(a: FloatArray, b: FloatArray) -> float:
    s = 0.0
    for t in range(a.shape[0]):
        s += a[t] * b[t]
    return s


@_jit
def _dist(a: FloatArray, b: FloatArray) -> float:
    s = 0.0
    for t in range(a.shape[0]):
        d = a[t] - b[t]
        s += d * d
    return np.sqrt(s)


@_jit
def _scale(c: FloatArray, r: FloatArray, nb: int) -> float:
    s = 0.0
    for k in range(nb):
        s = max(s, r[k])
        for t in range(c.shape[1]):
            s = max(s, abs(c[k, t]))
    return 1.0 + s


@_jit
def _perp_unit(nvec: FloatArray, w: FloatArray, out: FloatArray) -> None:
    """Unit direction of the part of ``w`` orthogonal to ``nvec`` (any, if that part is 0)."""
    dim = nvec.shape[0]
    a = _dot(w, nvec)
    nn = 0.0
    for t in range(dim):
        out[t] = w[t] - a * nvec[t]
        nn += out[t] * out[t]
    nn = np.sqrt(nn)
    if nn > 1e-13 * np.sqrt(_dot(w, w)) and nn > 0.0:
        for t in range(dim):
            out[t] /= nn
        return
    if dim == 2:
        out[0], out[1] = -nvec[1], nvec[0]
        return
    k = 0  # nvec x e_k with e_k the axis least aligned with nvec
    if abs(nvec[1]) < abs(nvec[k]):
        k = 1
    if abs(nvec[2]) < abs(nvec[k]):
        k = 2
    if k == 0:
        out[0], out[1], out[2] = 0.0, nvec[2], -nvec[1]
    elif k == 1:
        out[0], out[1], out[2] = -nvec[2], 0.0, nvec[0]
    else:
        out[0], out[1], out[2] = nvec[1], -nvec[0], 0.0
    nn = np.sqrt(_dot(out, out))
    for t in range(3):
        out[t] /= nn


@_jit
def _violation(c: FloatArray, r: FloatArray, nb: int, x: FloatArray) -> float:
    v = -np.inf
    for k in range(nb):
        v = max(v, _dist(x, c[k]) - r[k])
    return v


@_jit
def _faces(centres: FloatArray, radii: FloatArray, n_balls: IntArray) -> tuple:
    """Circles (centre, unit normal, radius) of every pair of spheres that meet in a circle,
    and the feasible vertices of every triple (3-D), per region."""
    n, kmax, dim = centres.shape
    n_circ = max(kmax * (kmax - 1) // 2, 1)
    n_vert = max(kmax * (kmax - 1) * (kmax - 2) // 3, 1)
    cm = np.zeros((n, n_circ, dim))
    cn = np.zeros((n, n_circ, dim))
    cr = np.zeros((n, n_circ))
    c_last = np.zeros((n, n_circ), dtype=np.int64)
    nc = np.zeros(n, dtype=np.int64)
    vt = np.zeros((n, n_vert, dim))
    nv = np.zeros(n, dtype=np.int64)
    wp = np.empty(dim)
    x = np.empty(dim)
    for i in range(n):
        c, r, nb = centres[i], radii[i], n_balls[i]
        scale = _scale(c, r, nb)
        tol = FEAS_TOL * scale
        for k in range(nb):
            for kk in range(k + 1, nb):
                d = _dist(c[kk], c[k])
                if d <= abs(r[k] - r[kk]) + tol:
                    continue  # nested or identical spheres: no circle on the boundary
                if d >= r[k] + r[kk]:
                    x1, rho = r[k], 0.0  # touching spheres: a single point
                else:
                    x1 = (d * d + r[k] * r[k] - r[kk] * r[kk]) / (2.0 * d)
                    rho = np.sqrt(max(r[k] * r[k] - x1 * x1, 0.0))
                q = nc[i]
                for t in range(dim):
                    cn[i, q, t] = (c[kk, t] - c[k, t]) / d
                    cm[i, q, t] = c[k, t] + x1 * cn[i, q, t]
                cr[i, q] = rho
                c_last[i, q] = kk
                nc[i] += 1
        if dim != 3:
            continue
        for q in range(nc[i]):
            rho = cr[i, q]
            nq = cn[i, q]
            for jb in range(c_last[i, q] + 1, nb):
                # Points m + rho e of the circle on sphere jb: e . wp = rhs with wp in-plane.
                along = 0.0
                ww = 0.0
                for t in range(3):
                    wp[t] = cm[i, q, t] - c[jb, t]
                    along += wp[t] * nq[t]
                    ww += wp[t] * wp[t]
                for t in range(3):
                    wp[t] -= along * nq[t]
                amp = np.sqrt(_dot(wp, wp))
                if rho <= 0.0 or amp <= 1e-14 * scale:
                    continue
                cosa = (r[jb] * r[jb] - ww - rho * rho) / (2.0 * rho * amp)
                if abs(cosa) > 1.0:
                    continue
                sina = np.sqrt(1.0 - cosa * cosa)
                for t in range(3):
                    wp[t] /= amp
                e0 = nq[1] * wp[2] - nq[2] * wp[1]
                e1 = nq[2] * wp[0] - nq[0] * wp[2]
                e2 = nq[0] * wp[1] - nq[1] * wp[0]
                for sgn in (-1.0, 1.0):
                    x[0] = cm[i, q, 0] + rho * (cosa * wp[0] + sgn * sina * e0)
                    x[1] = cm[i, q, 1] + rho * (cosa * wp[1] + sgn * sina * e1)
                    x[2] = cm[i, q, 2] + rho * (cosa * wp[2] + sgn * sina * e2)
                    if _violation(c, r, nb, x) <= tol:
                        for t in range(3):
                            vt[i, nv[i], t] = x[t]
                        nv[i] += 1
    return cm, cn, cr, nc, vt, nv


@_jit
def _best(
    mode: int,
    i: int,
    geo: tuple,
    vec: FloatArray,
    tol: float,
    out: FloatArray,
    x: FloatArray,
    w: FloatArray,
) -> float:
    """Best feasible face candidate of region i, written to ``out`` (x, w: scratch).

    mode 0: support point in direction ``vec`` (returns ``vec . x``);
    mode 1: projection of the point ``vec`` (returns ``-|x - vec|``).
    Falls back to the least infeasible candidate if rounding leaves none feasible.
    """
    centres, radii, n_balls, cm, cn, cr, nc, vt, nv = geo
    c, r, nb = centres[i], radii[i], n_balls[i]
    dim = c.shape[1]
    best, least = -np.inf, np.inf
    n_circ = nc[i]
    for idx in range(1 + nb + 2 * n_circ + nv[i]):
        if idx == 0:
            if mode == 0:
                continue
            for t in range(dim):
                x[t] = vec[t]
        elif idx <= nb:
            k = idx - 1
            if mode == 0:
                for t in range(dim):
                    x[t] = c[k, t] + r[k] * vec[t]
            else:
                nw = _dist(vec, c[k])
                if nw == 0.0:
                    continue  # the point is this ball's centre, so it lies in the ball
                for t in range(dim):
                    x[t] = c[k, t] + (r[k] / nw) * (vec[t] - c[k, t])
        elif idx <= nb + 2 * n_circ:
            q = (idx - nb - 1) // 2
            sgn = 1.0 if (idx - nb - 1) % 2 == 0 else -1.0
            if mode == 0:
                _perp_unit(cn[i, q], vec, w)
            else:
                for t in range(dim):
                    x[t] = vec[t] - cm[i, q, t]
                _perp_unit(cn[i, q], x, w)
            for t in range(dim):
                x[t] = cm[i, q, t] + sgn * cr[i, q] * w[t]
        else:
            v = idx - nb - 2 * n_circ - 1
            for t in range(dim):
                x[t] = vt[i, v, t]
        score = _dot(vec, x) if mode == 0 else -_dist(x, vec)
        viol = _violation(c, r, nb, x)
        if viol <= tol:
            if score > best:
                best = score
                for t in range(dim):
                    out[t] = x[t]
        elif best == -np.inf and viol < least:
            least = viol
            for t in range(dim):
                out[t] = x[t]
    if best == -np.inf:
        best = _dot(vec, out) if mode == 0 else -_dist(out, vec)
    return best


# --------------------------------------------------------------------------------------------
# d_min (alternating projections, certified) and d_max (support-function ascent)
# --------------------------------------------------------------------------------------------


@_jit
def _d_min(i: int, j: int, geo: tuple, tol: float, gap_tol: float, buf: FloatArray) -> tuple:
    """(upper, lower) bounds of the distance between regions i and j; buf: (7, dim) scratch."""
    a, b, xa, xb, u, x, w = buf[0], buf[1], buf[2], buf[3], buf[4], buf[5], buf[6]
    dim = a.shape[0]
    _best(1, i, geo, geo[0][j, 0], tol, a, x, w)
    upper, lower = np.inf, 0.0
    for _ in range(MAX_PROJECTIONS):
        _best(1, j, geo, a, tol, b, x, w)
        _best(1, i, geo, b, tol, a, x, w)
        dist = _dist(a, b)
        upper = min(upper, dist)
        if dist <= tol:
            return 0.0, 0.0
        for t in range(dim):
            u[t] = (b[t] - a[t]) / dist
        h_a = _best(0, i, geo, u, tol, xa, x, w)
        for t in range(dim):
            u[t] = -u[t]
        h_b = _best(0, j, geo, u, tol, xb, x, w)
        lower = max(lower, -h_b - h_a)
        if upper - lower <= gap_tol:
            break
    return upper, lower


@_jit
def _ascend(
    i: int, j: int, geo: tuple, u: FloatArray, steps: int, tol: float, eps: float, buf: FloatArray
) -> tuple:
    """Monotone ascent ``u <- (x - y) / |x - y|`` of the convex ``psi(u) = h_A(u) + h_B(-u)``.

    Returns (psi, largest |x - y| seen); ``u`` is updated in place. buf: (5, dim) scratch.
    """
    x, y, v, s1, s2 = buf[0], buf[1], buf[2], buf[3], buf[4]
    dim = u.shape[0]
    psi = -np.inf
    best = 0.0
    for step in range(steps + 1):
        h_a = _best(0, i, geo, u, tol, x, s1, s2)
        for t in range(dim):
            v[t] = -u[t]
        new = h_a + _best(0, j, geo, v, tol, y, s1, s2)
        dist = _dist(x, y)
        best = max(best, dist)
        if step > 0 and new - psi <= eps:
            psi = max(psi, new)
            break
        psi = new
        if dist <= 0.0:
            break
        for t in range(dim):
            u[t] = (x[t] - y[t]) / dist
    return psi, best


@_jit
def _starts(i: int, j: int, geo: tuple, grid: FloatArray) -> FloatArray:
    """Candidate directions for d_max: centre and vertex lines, cap-to-circle, a grid."""
    centres, _, n_balls, cm, cn, cr, nc, vt, nv = geo
    dim = centres.shape[2]
    ka, kb = n_balls[i], n_balls[j]
    na, nb = ka + nv[i], kb + nv[j]
    out = np.empty((na * nb + ka * nc[j] + kb * nc[i] + grid.shape[0], dim))
    w = np.empty(dim)
    tmp = np.empty(dim)
    s = 0
    for p in range(na):
        pa = centres[i, p] if p < ka else vt[i, p - ka]
        for q in range(nb):
            pb = centres[j, q] if q < kb else vt[j, q - kb]
            for t in range(dim):
                out[s, t] = pa[t] - pb[t]
            s += 1
    for side in range(2):  # farthest point of a circle of one region from a centre of the other
        r_own, r_other = (i, j) if side == 0 else (j, i)
        sign = 1.0 if side == 0 else -1.0
        for k in range(n_balls[r_own]):
            for q in range(nc[r_other]):
                for t in range(dim):
                    tmp[t] = centres[r_own, k, t] - cm[r_other, q, t]
                _perp_unit(cn[r_other, q], tmp, w)
                for t in range(dim):
                    far = cm[r_other, q, t] - cr[r_other, q] * w[t]
                    out[s, t] = sign * (centres[r_own, k, t] - far)
                s += 1
    for g in range(grid.shape[0]):
        for t in range(dim):
            out[s + g, t] = grid[g, t]
    return out


@_jit
def _d_max(i: int, j: int, geo: tuple, grid: FloatArray, tol: float, eps: float) -> float:
    starts = _starts(i, j, geo, grid)
    dim = starts.shape[1]
    n_top = 8
    top_val = np.full(n_top, -np.inf)
    top_u = np.zeros((n_top, dim))
    buf = np.empty((5, dim))
    u = np.empty(dim)
    best = 0.0
    for s in range(starts.shape[0]):
        norm = np.sqrt(_dot(starts[s], starts[s]))
        if norm == 0.0:
            continue
        for t in range(dim):
            u[t] = starts[s, t] / norm
        psi, dist = _ascend(i, j, geo, u, 0, tol, eps, buf)
        best = max(best, dist)
        worst = np.argmin(top_val)
        if psi > top_val[worst]:
            top_val[worst] = psi
            for t in range(dim):
                top_u[worst, t] = u[t]
    for c in range(n_top):
        if top_val[c] > -np.inf:
            for t in range(dim):
                u[t] = top_u[c, t]
            best = max(best, _ascend(i, j, geo, u, 400, tol, eps, buf)[1])
    return best


@_jit
def _bounds_kernel(geo: tuple, pairs: IntArray, grid: FloatArray) -> tuple:
    centres, radii, n_balls = geo[0], geo[1], geo[2]
    m = pairs.shape[0]
    dim = centres.shape[2]
    d_min = np.empty(m)
    d_max = np.empty(m)
    gap = np.empty(m)
    for p in range(m):
        i, j = pairs[p, 0], pairs[p, 1]
        scale = max(
            _scale(centres[i], radii[i], n_balls[i]), _scale(centres[j], radii[j], n_balls[j])
        )
        buf = np.empty((7, dim))
        upper, lower = _d_min(i, j, geo, FEAS_TOL * scale, GAP_TOL * scale, buf)
        d_min[p] = upper
        gap[p] = max(upper - lower, 0.0)
        d_max[p] = max(_d_max(i, j, geo, grid, FEAS_TOL * scale, 1e-15 * scale), upper)
    return d_min, d_max, gap


def _direction_grid(dim: int, count: int) -> FloatArray:
    """Nearly even unit directions (Fibonacci sphere in 3-D, equal angles in 2-D)."""
    k = np.arange(count) + 0.5
    if dim == 2:
        ang = 2.0 * np.pi * k / count
        return np.stack([np.cos(ang), np.sin(ang)], axis=1)
    z = 1.0 - 2.0 * k / count
    phi = np.pi * (3.0 - np.sqrt(5.0)) * k
    s = np.sqrt(1.0 - z * z)
    return np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=1)


def distance_bounds(
    regions: PackedRegions, pairs: ArrayLike, n_directions: int = 64
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Distance range of every pair of regions: ``(d_min, d_max, d_min_gap)``, each (m,).

    Parameters
    ----------
    regions : PackedRegions
    pairs : int array (m, 2)
    n_directions : int
        Size of the direction grid that seeds the ``d_max`` search (besides the exact
        candidate directions).

    Returns
    -------
    d_min : ndarray
        Distance between feasible points of the two regions (an upper bound of the true
        minimum distance, attained up to the certified ``d_min_gap``).
    d_max : ndarray
        Largest distance found between feasible points (a lower bound of the true maximum,
        exact up to rounding when the best candidate basin is the global one).
    d_min_gap : ndarray
        ``d_min`` minus a certified lower bound of the minimum distance (>= 0).

    Examples
    --------
    >>> from solvers.geometry import Region, pack_regions
    >>> lens = Region(np.array([[0.0, 0, 0], [1.0, 0, 0]]), np.array([1.0, 1.0]))
    >>> regs = pack_regions([lens, Region.ball([3.0, 0, 0], 0.5)])
    >>> lo, hi, gap = distance_bounds(regs, np.array([[0, 1]]))
    >>> [round(float(v), 9) for v in (lo[0], hi[0])], bool(gap[0] < 1e-9)
    ([1.5, 3.5], True)
    """
    pairs_arr = _check_pairs(regions, pairs)
    if len(pairs_arr) == 0:
        empty = np.zeros(0)
        return empty, empty.copy(), empty.copy()
    centres = np.ascontiguousarray(regions.centres, dtype=np.float64)
    radii = np.ascontiguousarray(regions.radii, dtype=np.float64)
    n_balls = np.ascontiguousarray(regions.n_balls, dtype=np.int64)
    geo = (centres, radii, n_balls, *_faces(centres, radii, n_balls))
    grid = _direction_grid(regions.dim, int(n_directions))
    d_min, d_max, gap = _bounds_kernel(geo, pairs_arr, grid)
    return d_min, d_max, gap
