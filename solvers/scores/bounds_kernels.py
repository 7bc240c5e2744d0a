"""Compiled kernels of :func:`~.bounds.distance_bounds` (the method is described there).

Faces of an intersection of balls (circles where two spheres meet, vertices where three do),
the best feasible face candidate as projection or support point, and the ``d_min`` / ``d_max``
searches over pairs built on them. Every compiled function of the distance bounds lives in
this one module on purpose: numba's on-disk cache of a kernel does not notice edits to the
compiled functions it calls from other modules, so splitting them would risk stale code.
The kernels come from :func:`solvers._graph_kernels.njit`, so the module imports (as plain
Python) without numba; :mod:`._bounds_numpy` is their vectorised pure-numpy twin.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._graph_kernels import njit

__all__ = ["FEAS_TOL", "GAP_TOL", "MAX_PROJECTIONS"]

# Compiled kernels; the numpy error model gives inf/nan instead of raising (and vectorises).
_jit = njit(cache=True, error_model="numpy")

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: Relative feasibility tolerance of face candidates.
FEAS_TOL = 1e-10
#: Alternating projections stop when the certified gap is below this (relative to the scale).
GAP_TOL = 1e-13
#: Cap on the alternating projections of one pair.
MAX_PROJECTIONS = 3000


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
