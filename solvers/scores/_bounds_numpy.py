"""Pure-numpy twin of the compiled distance bounds of :mod:`.bounds_kernels`.

The same algorithm, step for step, vectorised across pairs: the same face candidates in the
same order, the same starts, iteration rules and stopping tests. The searches stop per pair
at data-dependent steps, so each one iterates over the still active pairs (a mask) until
none is left; loops run only over small counts (balls, starts of the ``d_max`` search,
iterations). Floating-point operations are those of the kernels in the same order (sums of
coordinates left to right, Python's ``min`` / ``max`` tie rule), so both backends give the
same numbers, usually to the last bit.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from ._intersections_numpy import _pymax, _pymin
from .bounds_kernels import FEAS_TOL, GAP_TOL, MAX_PROJECTIONS

__all__ = ["Faces", "bounds_numpy", "faces_numpy"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

# Candidate rows of one evaluation of the best face candidate (bounds the temporaries).
_ROWS = 1 << 14
# Slots of the d_max search kept for the full ascent, and its step cap (as the kernel).
_N_TOP = 8
_ASCENT_STEPS = 400


class Faces(NamedTuple):
    """Regions with their faces, the ``geo`` tuple of the kernels."""

    centres: FloatArray  # (n, K, dim)
    radii: FloatArray  # (n, K)
    n_balls: IntArray  # (n,)
    cm: FloatArray  # circle centres (n, C, dim)
    cn: FloatArray  # circle unit normals (n, C, dim)
    cr: FloatArray  # circle radii (n, C)
    nc: IntArray  # circles per region (n,)
    vt: FloatArray  # vertices (n, V, dim)
    nv: IntArray  # vertices per region (n,)


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    """Dot product over the last axis, summed left to right from 0.0 as the kernels do."""
    s = 0.0 + a[..., 0] * b[..., 0]
    for t in range(1, a.shape[-1]):
        s = s + a[..., t] * b[..., t]
    return s


def _dist(a: FloatArray, b: FloatArray) -> FloatArray:
    d = a - b
    return np.sqrt(_dot(d, d))


def _scale(centres: FloatArray, radii: FloatArray, n_balls: IntArray) -> FloatArray:
    """``1 + max(radius, |coordinate|)`` over the real balls of each region."""
    real = np.arange(radii.shape[-1]) < n_balls[..., None]
    big = np.maximum(radii, np.abs(centres).max(axis=-1))
    return 1.0 + np.max(np.where(real, big, 0.0), axis=-1, initial=0.0)


def _violation(c: FloatArray, r: FloatArray, nb: IntArray, x: FloatArray) -> FloatArray:
    """``max_k |x - c_k| - r_k`` over the real balls; c (..., K, dim), x (..., C, dim)."""
    v = np.full(x.shape[:-1], -np.inf)
    for k in range(c.shape[-2]):  # balls of a region: a small count
        val = _dist(x, c[..., k, None, :]) - r[..., k, None]
        v = np.where((k < nb)[..., None], _pymax(v, val), v)
    return v


def _perp_unit(nvec: FloatArray, w: FloatArray) -> FloatArray:
    """Unit direction of the part of ``w`` orthogonal to ``nvec`` (any, if that part is 0)."""
    dim = nvec.shape[-1]
    nvec, w = np.broadcast_arrays(nvec, w)
    a = _dot(w, nvec)
    out = w - a[..., None] * nvec
    nn = np.sqrt(_dot(out, out))
    good = (nn > 1e-13 * np.sqrt(_dot(w, w))) & (nn > 0.0)
    n0, n1 = nvec[..., 0], nvec[..., 1]
    zero = np.zeros_like(n0)
    if dim == 2:
        other = np.stack([-n1, n0], axis=-1)
    else:  # nvec x e_k with e_k the axis least aligned with nvec (first on ties)
        n2 = nvec[..., 2]
        k1 = np.abs(n1) < np.abs(n0)
        k2 = np.abs(n2) < np.abs(np.where(k1, n1, n0))
        other = np.where(
            k2[..., None],
            np.stack([n1, -n0, zero], axis=-1),
            np.where(k1[..., None], np.stack([-n2, zero, n0], -1), np.stack([zero, n2, -n1], -1)),
        )
        other = other / np.sqrt(_dot(other, other))[..., None]
    return np.where(good[..., None], out / np.where(good, nn, 1.0)[..., None], other)


def faces_numpy(centres: FloatArray, radii: FloatArray, n_balls: IntArray) -> Faces:
    """Circles and vertices of every region, as the compiled ``_faces`` (same order)."""
    n, kmax, dim = centres.shape
    n_circ = max(kmax * (kmax - 1) // 2, 1)
    n_vert = max(kmax * (kmax - 1) * (kmax - 2) // 3, 1)
    scale = _scale(centres, radii, n_balls)
    tol = FEAS_TOL * scale
    ms, ns, rs, lasts, oks = [], [], [], [], []
    with np.errstate(invalid="ignore", divide="ignore"):  # d = 0: no circle, masked out
        for k in range(kmax):  # pairs of balls, in the kernel's order
            for kk in range(k + 1, kmax):
                ck, ckk, rk, rkk = centres[:, k], centres[:, kk], radii[:, k], radii[:, kk]
                d = _dist(ckk, ck)
                ok = (kk < n_balls) & ~(d <= np.abs(rk - rkk) + tol)  # else nested
                touch = d >= rk + rkk  # touching spheres: a single point
                x1 = np.where(touch, rk, (d * d + rk * rk - rkk * rkk) / (2.0 * d))
                rho = np.where(touch, 0.0, np.sqrt(_pymax(rk * rk - x1 * x1, 0.0)))
                nrm = (ckk - ck) / d[:, None]
                ms.append(ck + x1[:, None] * nrm)
                ns.append(nrm)
                rs.append(rho)
                lasts.append(np.full(n, kk))
                oks.append(ok)
    cm, cn = np.zeros((n, n_circ, dim)), np.zeros((n, n_circ, dim))
    cr, c_last = np.zeros((n, n_circ)), np.zeros((n, n_circ), dtype=np.int64)
    nc = np.zeros(n, dtype=np.int64)
    if oks:
        ok_all = np.stack(oks, axis=1)
        row, col = np.nonzero(ok_all)
        slot = (np.cumsum(ok_all, axis=1) - 1)[row, col]  # compaction keeps the order
        cm[row, slot] = np.stack(ms, axis=1)[row, col]
        cn[row, slot] = np.stack(ns, axis=1)[row, col]
        cr[row, slot] = np.stack(rs, axis=1)[row, col]
        c_last[row, slot] = np.stack(lasts, axis=1)[row, col]
        nc = ok_all.sum(axis=1).astype(np.int64)
    vt = np.zeros((n, n_vert, dim))
    nv = np.zeros(n, dtype=np.int64)
    if dim == 3:
        vt, nv = _vertices(centres, radii, n_balls, cm, cn, cr, nc, c_last, scale, n_vert)
    return Faces(centres, radii, n_balls, cm, cn, cr, nc, vt, nv)


def _vertices(
    c: FloatArray,
    r: FloatArray,
    nb: IntArray,
    cm: FloatArray,
    cn: FloatArray,
    cr: FloatArray,
    nc: IntArray,
    c_last: IntArray,
    scale: FloatArray,
    n_vert: int,
) -> tuple[FloatArray, IntArray]:
    """Feasible points where a circle meets a third sphere; order (circle, ball, sign)."""
    n, kmax, _ = c.shape
    tol = FEAS_TOL * scale
    xs, oks = [], []
    with np.errstate(invalid="ignore", divide="ignore"):
        for q in range(cm.shape[1]):
            rho, nq = cr[:, q], cn[:, q]
            for jb in range(kmax):
                wp = cm[:, q] - c[:, jb]
                along, ww = _dot(wp, nq), _dot(wp, wp)
                wp = wp - along[:, None] * nq
                amp = np.sqrt(_dot(wp, wp))
                ok = (q < nc) & (jb > c_last[:, q]) & (jb < nb)
                ok &= ~(rho <= 0.0) & ~(amp <= 1e-14 * scale)
                cosa = (r[:, jb] * r[:, jb] - ww - rho * rho) / (2.0 * rho * amp)
                ok &= ~(np.abs(cosa) > 1.0)
                sina = np.sqrt(1.0 - cosa * cosa)
                wp = wp / amp[:, None]
                e = np.stack(
                    [
                        nq[:, 1] * wp[:, 2] - nq[:, 2] * wp[:, 1],
                        nq[:, 2] * wp[:, 0] - nq[:, 0] * wp[:, 2],
                        nq[:, 0] * wp[:, 1] - nq[:, 1] * wp[:, 0],
                    ],
                    axis=1,
                )
                for sgn in (-1.0, 1.0):
                    x = cm[:, q] + rho[:, None] * (cosa[:, None] * wp + (sgn * sina)[:, None] * e)
                    feasible = _violation(c, r, nb, x[:, None])[:, 0] <= tol
                    xs.append(x)
                    oks.append(ok & feasible)
    ok_all = np.stack(oks, axis=1)
    row, col = np.nonzero(ok_all)
    slot = (np.cumsum(ok_all, axis=1) - 1)[row, col]
    vt = np.zeros((n, n_vert, 3))
    vt[row, slot] = np.stack(xs, axis=1)[row, col]
    return vt, ok_all.sum(axis=1).astype(np.int64)


def _best(
    mode: int, reg: IntArray, geo: Faces, vec: FloatArray, tol: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Best feasible face candidate of each region ``reg`` (B,): (value (B,), point (B, dim)).

    mode 0: support point in direction ``vec`` (value ``vec . x``); mode 1: projection of
    the point ``vec`` (value ``-|x - vec|``). The first best feasible candidate wins; if
    rounding leaves none feasible, the first least infeasible one.
    """
    value, point = np.empty(len(reg)), np.empty(vec.shape)
    nb = geo.n_balls[reg]
    # Rows of regions with the same ball count share their padding-free candidate list:
    # most regions are single balls, which then cost one candidate instead of a dozen.
    for k in np.unique(nb):  # ball counts: a small count
        rows = np.flatnonzero(nb == k)
        for s in range(0, len(rows), _ROWS):
            sub = rows[s : s + _ROWS]
            value[sub], point[sub] = _best_block(mode, reg[sub], geo, vec[sub], tol[sub], int(k))
    return value, point


def _best_block(
    mode: int, reg: IntArray, geo: Faces, vec: FloatArray, tol: FloatArray, kmax: int
) -> tuple[FloatArray, FloatArray]:
    """:func:`_best` for regions of ``kmax`` balls each (the candidates in kernel order)."""
    c, r, nb = geo.centres[reg, :kmax], geo.radii[reg, :kmax], geo.n_balls[reg]
    n_circ, n_vert = int(geo.nc[reg].max()), int(geo.nv[reg].max())
    v3 = vec[:, None, :]
    if mode == 0:
        parts = [c + r[..., None] * v3]
        valid = [np.ones(r.shape, dtype=bool)]
    else:
        nw = _dist(v3, c)
        parts = [v3, c + (r / np.where(nw == 0.0, 1.0, nw))[..., None] * (v3 - c)]
        # a point at a ball's centre lies in the ball: that ball offers no candidate
        valid = [np.ones((len(reg), 1), dtype=bool), nw != 0.0]
    if n_circ:
        cm, cn, cr = geo.cm[reg, :n_circ], geo.cn[reg, :n_circ], geo.cr[reg, :n_circ, None]
        w = _perp_unit(cn, v3) if mode == 0 else _perp_unit(cn, v3 - cm)
        ring = np.stack([cm + cr * w, cm + (-cr) * w], axis=2)
        parts.append(ring.reshape(len(reg), 2 * n_circ, vec.shape[1]))
        valid.append(np.repeat(np.arange(n_circ) < geo.nc[reg][:, None], 2, axis=1))
    if n_vert:
        parts.append(geo.vt[reg, :n_vert])
        valid.append(np.arange(n_vert) < geo.nv[reg][:, None])
    x = np.concatenate(parts, axis=1)
    ok = np.concatenate(valid, axis=1)
    score = _dot(v3, x) if mode == 0 else -_dist(x, v3)
    viol = _violation(c, r, nb, x)
    feasible = ok & (viol <= tol[:, None])
    chosen = feasible & (score > -np.inf)
    pick = np.argmax(np.where(chosen, score, -np.inf), axis=1)
    fallback = np.argmin(np.where(ok & ~feasible & (viol < np.inf), viol, np.inf), axis=1)
    pick = np.where(chosen.any(axis=1), pick, fallback)
    rows = np.arange(len(reg))
    return score[rows, pick], x[rows, pick]


def _d_min(
    i: IntArray, j: IntArray, geo: Faces, tol: FloatArray, gap_tol: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """(upper, lower) bounds of the distance of every pair: alternating projections."""
    a = _best(1, i, geo, geo.centres[j, 0], tol)[1]
    upper, lower = np.full(len(i), np.inf), np.zeros(len(i))
    meet = np.zeros(len(i), dtype=bool)
    live = np.arange(len(i))
    for _ in range(MAX_PROJECTIONS):
        if len(live) == 0:
            break
        li, lj, lt = i[live], j[live], tol[live]
        b = _best(1, lj, geo, a[live], lt)[1]
        a_new = _best(1, li, geo, b, lt)[1]
        a[live] = a_new
        dist = _dist(a_new, b)
        upper[live] = _pymin(upper[live], dist)
        hit = dist <= lt
        meet[live[hit]] = True
        go = ~hit
        u = (b[go] - a_new[go]) / dist[go, None]
        h_a = _best(0, li[go], geo, u, lt[go])[0]
        h_b = _best(0, lj[go], geo, -u, lt[go])[0]
        rest = live[go]
        lower[rest] = _pymax(lower[rest], -h_b - h_a)
        live = rest[~(upper[rest] - lower[rest] <= gap_tol[rest])]
    upper[meet], lower[meet] = 0.0, 0.0
    return upper, lower


def _ascend_once(
    i: IntArray, j: IntArray, geo: Faces, u: FloatArray, tol: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``psi(u) = h_A(u) + h_B(-u)``, ``|x - y|`` and the next direction ``(x - y) / |x - y|``."""
    h_a, x = _best(0, i, geo, u, tol)
    h_b, y = _best(0, j, geo, -u, tol)
    dist = _dist(x, y)
    stay = dist <= 0.0
    nxt = np.where(stay[:, None], u, (x - y) / np.where(stay, 1.0, dist)[:, None])
    return h_a + h_b, dist, nxt


def _starts(i: IntArray, j: IntArray, geo: Faces, grid: FloatArray) -> tuple[FloatArray, BoolArray]:
    """Start directions of every pair (m, S, dim) and which exist, in the kernel's order."""
    m, dim = len(i), geo.centres.shape[2]
    kmax, vmax = geo.centres.shape[1], geo.vt.shape[1]
    ball_ok = np.arange(kmax)[None] < geo.n_balls[:, None]
    vert_ok = np.arange(vmax)[None] < geo.nv[:, None]
    pts = np.concatenate([geo.centres, geo.vt], axis=1)
    pts_ok = np.concatenate([ball_ok, vert_ok], axis=1)
    dirs = [(pts[i][:, :, None] - pts[j][:, None, :]).reshape(m, -1, dim)]
    ok = [(pts_ok[i][:, :, None] & pts_ok[j][:, None, :]).reshape(m, -1)]
    circ_ok = np.arange(geo.cm.shape[1])[None] < geo.nc[:, None]
    for own, other, sign in ((i, j, 1.0), (j, i, -1.0)):
        # farthest point of a circle of one region from a centre of the other
        own_c = geo.centres[own][:, :, None]  # (m, K, 1, dim)
        cm, cr = geo.cm[other][:, None], geo.cr[other][:, None]  # (m, 1, C, ...)
        w = _perp_unit(geo.cn[other][:, None], own_c - cm)
        far = cm - cr[..., None] * w
        dirs.append((sign * (own_c - far)).reshape(m, -1, dim))
        ok.append((ball_ok[own][:, :, None] & circ_ok[other][:, None, :]).reshape(m, -1))
    dirs.append(np.broadcast_to(grid, (m, *grid.shape)))
    ok.append(np.ones((m, grid.shape[0]), dtype=bool))
    return np.concatenate(dirs, axis=1), np.concatenate(ok, axis=1)


def _d_max(
    i: IntArray, j: IntArray, geo: Faces, grid: FloatArray, tol: FloatArray, eps: FloatArray
) -> FloatArray:
    """Largest distance found by the ascent from every start, then from the 8 best."""
    m = len(i)
    starts, ok = _starts(i, j, geo, grid)
    norm = np.sqrt(_dot(starts, starts))
    ok &= norm != 0.0
    p, s = np.nonzero(ok)
    psi = np.full(ok.shape, -np.inf)
    nxt = np.zeros(starts.shape)
    dist = np.zeros(ok.shape)
    psi[p, s], dist[p, s], nxt[p, s] = _ascend_once(
        i[p], j[p], geo, starts[p, s] / norm[p, s, None], tol[p]
    )
    best = np.max(np.where(dist > 0.0, dist, 0.0), axis=1)
    # The kernel's sequential top-8 table: a start replaces the first weakest slot when
    # strictly better. Replayed start by start (slots matter when psi values tie).
    top_val, top_u = np.full((m, _N_TOP), -np.inf), np.zeros((m, _N_TOP, starts.shape[2]))
    rows = np.arange(m)
    for k in range(ok.shape[1]):  # starts of a pair: a small count
        worst = np.argmin(top_val, axis=1)
        better = ok[:, k] & (psi[:, k] > top_val[rows, worst])
        top_val[rows[better], worst[better]] = psi[better, k]
        top_u[rows[better], worst[better]] = nxt[better, k]
    pair, slot = np.nonzero(top_val > -np.inf)
    return _pymax(best, _ascend(i, j, geo, pair, top_u[pair, slot], tol, eps, m))


def _ascend(
    i: IntArray,
    j: IntArray,
    geo: Faces,
    pair: IntArray,
    u: FloatArray,
    tol: FloatArray,
    eps: FloatArray,
    m: int,
) -> FloatArray:
    """Monotone ascent ``u <- (x - y) / |x - y|`` from every (pair, u) row; the largest
    ``|x - y|`` seen per pair (m,). A row stops when psi gains at most ``eps``."""
    psi = np.full(len(pair), -np.inf)
    best = np.zeros(len(pair))
    live = np.arange(len(pair))
    for step in range(_ASCENT_STEPS + 1):
        if len(live) == 0:
            break
        lp = pair[live]
        new, dist, nxt = _ascend_once(i[lp], j[lp], geo, u[live], tol[lp])
        best[live] = _pymax(best[live], dist)
        stop = (new - psi[live] <= eps[lp]) if step > 0 else np.zeros(len(live), dtype=bool)
        psi[live] = np.where(stop, _pymax(psi[live], new), new)
        u[live] = nxt
        live = live[~stop & ~(dist <= 0.0)]
    out = np.zeros(m)
    np.maximum.at(out, pair, best)
    return out


def bounds_numpy(
    geo: Faces, pairs: IntArray, grid: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(d_min, d_max, gap)`` of every pair: the counterpart of ``_bounds_kernel``."""
    i, j = pairs[:, 0], pairs[:, 1]
    region_scale = _scale(geo.centres, geo.radii, geo.n_balls)
    scale = _pymax(region_scale[i], region_scale[j])
    with np.errstate(invalid="ignore", divide="ignore"):
        upper, lower = _d_min(i, j, geo, FEAS_TOL * scale, GAP_TOL * scale)
        d_max = _d_max(i, j, geo, grid, FEAS_TOL * scale, 1e-15 * scale)
    return upper, _pymax(d_max, upper), _pymax(upper - lower, 0.0)
