"""Oriented bounding boxes of intersections of balls, as rejection proposals for :mod:`.sampling`.

A box ``{o + y F : lo <= y <= hi}`` with orthonormal rows ``F`` contains ``K = ∩_i B(c_i, r_i)``
whenever ``hi_j >= h(e_j)`` and ``-lo_j >= h(-e_j)``, with ``h(u) = max_{x in K} u·(x - o)``
the support function of ``K`` seen from ``o``. Every bound used here is a weak-duality
certificate: for any vectors ``mu_i`` with ``sum_i mu_i = u`` and any ``x`` in ``K``,

    ``u·(x - o) = sum_i mu_i·(c_i - o) + mu_i·(x - c_i) <= sum_i mu_i·(c_i - o) + r_i |mu_i|``

so each certificate is a valid outer bound whatever ``mu`` is (an inaccurate ``mu`` only
loosens it), and the box contains ``K`` by construction. The multipliers are taken from the
Karush-Kuhn-Tucker conditions at candidate maximisers on one, two or three spheres (three
in 3-D only), which makes the smallest certificate equal to ``h(u)``: by Helly's theorem the
maximum over ``K`` is the minimum over subfamilies of ``dim`` balls, and each such maximum sits
at one of those candidates. Triples are taken among at most four "core" balls (those of the
smallest pairwise lenses), so with more balls the box stays valid but may be loose.

Frames are tried along the axes of the core pairs (in 3-D with the plane through a third
core ball, which for three balls is their plane of symmetry), each also turned by 45 degrees,
and the axis-aligned frame; the smallest box wins.

The certificates are computed in numpy, vectorised over regions and directions with Python
loops only over the few balls, core pairs and triple points of a region. A numba version was
removed: on the paper's regions the whole sampler ran only 1.1-1.2 times faster with it (see
:mod:`.sampling`), which no target needs.
"""

from __future__ import annotations

from itertools import combinations
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from .planning import _pair_lens_size

__all__ = ["BoxProposals", "box_proposals", "support_bounds"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_CORE = 4
_EPS = float(np.finfo(np.float64).eps)


class BoxProposals(NamedTuple):
    """Oriented boxes ``{origin + y @ frame : lo <= y <= hi}`` containing each region.

    ``frame`` (n, dim, dim) has orthonormal rows; ``volume`` is ``inf`` where no proper box
    was found (the certificates proved the region empty up to rounding).
    """

    origin: FloatArray
    frame: FloatArray
    lo: FloatArray
    hi: FloatArray
    volume: FloatArray


def _core_balls(c: FloatArray, r: FloatArray, nb: IntArray) -> IntArray:
    """Up to four distinct balls of every region, met first along pairs by lens size."""
    n, k_max, dim = c.shape
    q = min(_CORE, k_max)
    d = np.linalg.norm(c[:, :, None, :] - c[:, None, :, :], axis=-1)
    size = _pair_lens_size(c, r, d, dim)
    iu, ju = np.triu_indices(k_max, 1)
    real = (ju[None, :] < nb[:, None]) & (d[:, iu, ju] > 0)
    order = np.argsort(np.where(real, size[:, iu, ju], np.inf), axis=1, kind="stable")
    seq = np.stack([iu[order], ju[order]], axis=2).reshape(n, -1)
    ok = np.repeat(np.take_along_axis(real, order, axis=1), 2, axis=1)
    rows = np.arange(n)
    core = np.zeros((n, q), dtype=np.int64)
    for t in range(q):  # the next ball met, not yet taken; else repeat the first (frames degrade)
        new = ok & np.all(seq[:, :, None] != core[:, None, :t], axis=2)
        pos = np.argmax(new, axis=1)
        core[:, t] = np.where(new[rows, pos], seq[rows, pos], core[:, 0])
    return core


def _unit(v: FloatArray, fallback: FloatArray) -> FloatArray:
    nrm = np.linalg.norm(v, axis=-1, keepdims=True)
    good = nrm > 1e-12 * (1.0 + np.abs(v).max(axis=-1, keepdims=True))
    return np.where(good, v / np.where(good, nrm, 1.0), fallback)


def _orthonormal_frames(axis: FloatArray, toward: FloatArray) -> FloatArray:
    """Frames (..., dim, dim): rows ``axis``, then ``toward`` made orthogonal (3-D), then normal."""
    dim = axis.shape[-1]
    e1 = _unit(axis, np.eye(dim)[0])
    if dim == 2:
        return np.stack([e1, np.stack([-e1[..., 1], e1[..., 0]], axis=-1)], axis=-2)
    helper = np.eye(3)[np.argmin(np.abs(e1), axis=-1)]
    b = toward - np.sum(toward * e1, axis=-1, keepdims=True) * e1
    h = helper - np.sum(helper * e1, axis=-1, keepdims=True) * e1
    e2 = _unit(b, _unit(h, np.eye(3)[1]))
    e3 = np.cross(e1, e2)
    e3 /= np.linalg.norm(e3, axis=-1, keepdims=True)
    e2 = np.cross(e3, e1)  # exactly orthogonal to working precision
    return np.stack([e1, e2, e3], axis=-2)


def _candidate_frames(c: FloatArray, core: IntArray) -> FloatArray:
    """Candidate frames (n, F, dim, dim): core-pair axes, each also turned by 45 degrees."""
    n, _, dim = c.shape
    rows = np.arange(n)[:, None]
    q = core.shape[1]
    if dim == 3:
        # One third ball per pair: the next core ball (for three balls, their common plane).
        pairs = list(combinations(range(q), 2)) or [(0, 0)]
        sel = np.array(
            [(i, j, next((t for t in range(q) if t not in (i, j)), i)) for i, j in pairs]
        ).T
    else:
        sel = np.array(list(combinations(range(q), 2)) or [(0, 0)]).T
    ci = c[rows, core[:, sel[0]]]
    axis = c[rows, core[:, sel[1]]] - ci
    toward = c[rows, core[:, sel[-1]]] - ci if dim == 3 else axis
    base = _orthonormal_frames(axis, toward)
    turned = base.copy()
    turned[..., 0, :] = (base[..., 0, :] + base[..., 1, :]) / np.sqrt(2.0)
    turned[..., 1, :] = (base[..., 1, :] - base[..., 0, :]) / np.sqrt(2.0)
    eye = np.broadcast_to(np.eye(dim), (n, 1, dim, dim))
    return np.concatenate([eye, base, turned], axis=1)


def _triple_points(c: FloatArray, r: FloatArray) -> FloatArray:
    """The two common points of three spheres, c (n, T, 3, 3) -> (n, T, 2, 3); nan if none."""
    p, cj, cl = c[..., 0, :], c[..., 1, :], c[..., 2, :]
    ri, rj, rl = r[..., 0], r[..., 1], r[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.linalg.norm(cj - p, axis=-1)
        ex = (cj - p) / d[..., None]
        i_ = ((cl - p) * ex).sum(-1)
        ey = cl - p - i_[..., None] * ex
        j_ = np.linalg.norm(ey, axis=-1)
        ey = ey / j_[..., None]
        ez = np.cross(ex, ey)
        xx = (ri * ri - rj * rj + d * d) / (2.0 * d)
        yy = (ri * ri - rl * rl + i_ * i_ + j_ * j_) / (2.0 * j_) - i_ * xx / j_
        zz = np.sqrt(ri * ri - xx * xx - yy * yy)  # nan when the spheres share no point
    mid = p + xx[..., None] * ex + yy[..., None] * ey
    return np.stack([mid + zz[..., None] * ez, mid - zz[..., None] * ez], axis=-2)


def _margin(size: FloatArray, reach: FloatArray) -> FloatArray:
    """Rounding margin of a certificate with total multiplier ``size`` on balls within ``reach``."""
    return 64.0 * _EPS * (1.0 + size) * reach


def _dot3(a: tuple[FloatArray, ...], b: tuple[FloatArray, ...]) -> FloatArray:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _norm3(a: tuple[FloatArray, ...]) -> FloatArray:
    return np.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def _pair_bound(
    ca: FloatArray,
    ra: FloatArray,
    cb: FloatArray,
    rb: FloatArray,
    u: tuple[FloatArray, ...],
    planar: bool,
) -> FloatArray:
    """Certificates of the lenses ``B(ca, ra) ∩ B(cb, rb)`` (n, 3) in directions u (n, m) each.

    Returns (n, m); ``inf`` where the lens has no proper rim or the certificate overflows.
    """
    a = tuple(ca[:, t, None] for t in range(3))
    b = tuple(cb[:, t, None] for t in range(3))
    ra, rb = ra[:, None], rb[:, None]
    dx, dy, dz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    d = np.sqrt(dx * dx + dy * dy + dz * dz)
    no_rim = ~(d > 0.0) | ~(ra > 0.0) | ~(rb > 0.0)
    ax, ay, az = dx / d, dy / d, dz / d
    x1 = (d * d + ra * ra - rb * rb) / (2.0 * d)
    rho2 = ra * ra - x1 * x1
    no_rim = no_rim | ~(rho2 > 0.0)  # one ball inside the other: its own certificate is tight
    if planar:  # the rim is two points: the one on u's side
        sign = np.where(u[0] * -ay + u[1] * ax < 0.0, -1.0, 1.0)
        ex, ey, ez = -ay * sign, ax * sign, np.zeros_like(sign)
    else:
        ua = u[0] * ax + u[1] * ay + u[2] * az
        ex, ey, ez = u[0] - ua * ax, u[1] - ua * ay, u[2] - ua * az
        en = _norm3((ex, ey, ez))
        along = en <= 1e-12  # u along the axis: every rim point is a maximiser; take one
        if along.any():
            pick_y = (np.abs(ay) < np.abs(ax)) & (np.abs(ay) <= np.abs(az))
            pick_z = ~pick_y & (np.abs(az) < np.abs(ax))
            hx = np.where(pick_y | pick_z, 0.0, 1.0)
            hy, hz = np.where(pick_y, 1.0, 0.0), np.where(pick_z, 1.0, 0.0)
            fx, fy, fz = ay * hz - az * hy, az * hx - ax * hz, ax * hy - ay * hx
            ex = np.where(along, np.broadcast_to(fx, ex.shape), ex)
            ey = np.where(along, np.broadcast_to(fy, ey.shape), ey)
            ez = np.where(along, np.broadcast_to(fz, ez.shape), ez)
            en = np.where(along, _norm3((ex, ey, ez)), en)
        ex, ey, ez = ex / en, ey / en, ez / en
    rho = np.sqrt(rho2)
    px, py, pz = a[0] + x1 * ax + rho * ex, a[1] + x1 * ay + rho * ey, a[2] + x1 * az + rho * ez
    na = ((px - a[0]) / ra, (py - a[1]) / ra, (pz - a[2]) / ra)
    nb = ((px - b[0]) / rb, (py - b[1]) / rb, (pz - b[2]) / rb)
    # Least squares in span(na, nb), which holds u (exact solve when planar).
    g00, g01, g11 = _dot3(na, na), _dot3(na, nb), _dot3(nb, nb)
    ua_n, ub_n = _dot3(u, na), _dot3(u, nb)
    lam = (g11 * ua_n - g01 * ub_n) / (g00 * g11 - g01 * g01)
    mu_a = (lam * na[0], lam * na[1], lam * na[2])
    mu_b = (u[0] - mu_a[0], u[1] - mu_a[1], u[2] - mu_a[2])
    sa, sb = _norm3(mu_a), _norm3(mu_b)
    reach = np.maximum(_norm3(a) + ra, _norm3(b) + rb)
    val = mu_a[0] * a[0] + mu_a[1] * a[1] + mu_a[2] * a[2]
    val = val + mu_b[0] * b[0] + mu_b[1] * b[1] + mu_b[2] * b[2]
    val += ra * sa + rb * sb + _margin(sa + sb, reach)
    return np.where(no_rim | ~np.isfinite(val), np.inf, val)


def _smallest_certificates(
    c: FloatArray,
    r: FloatArray,
    core: IntArray,
    tri_ball: IntArray,
    tri_n: FloatArray,
    tri_w: FloatArray,
    u: FloatArray,
    planar: bool,
) -> FloatArray:
    """Smallest certificate per region and direction, (n, m); ``c`` is already shifted to 0.

    Points and directions are 3-vectors (zero third coordinate when ``planar``). tri_ball
    (n, P, 3), tri_n and tri_w (n, P, 2, 3) give, per triple point, its balls, the normals of
    the first two, and vectors with ``lam_k = u·w_k`` solving ``u = sum_k lam_k n_k`` (the
    third ``mu`` takes the rest). ``best`` is replaced only where a certificate is strictly
    smaller, so that a nan never displaces a finite bound.

    Examples
    --------
    >>> c = np.array([[[-0.5, 0.0, 0.0], [0.5, 0.0, 0.0]]])  # two unit discs, shifted to 0
    >>> h = _smallest_certificates(c, np.ones((1, 2)), np.array([[0, 1]]), np.zeros((1, 0, 3), int),
    ...                   np.zeros((1, 0, 2, 3)), np.zeros((1, 0, 2, 3)),
    ...                   np.array([[[0.0, 1.0, 0.0]]]), True)
    >>> round(float(h[0, 0]), 9)  # the lens tip at height sqrt(3)/2
    0.866025404
    """
    n, k_max, _ = c.shape
    rows = np.arange(n)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        uc = tuple(u[..., t] for t in range(3))
        reach = np.zeros((n, 1))
        for b in range(k_max):
            rb = _norm3(tuple(c[:, b, t, None] for t in range(3))) + r[:, b, None]
            reach = np.where(rb > reach, rb, reach)
        un = _norm3(uc)
        best = np.full(u.shape[:2], np.inf)
        for b in range(k_max):  # one ball: mu = u
            cb = tuple(c[:, b, t, None] for t in range(3))
            val = _dot3(uc, cb) + r[:, b, None] * un + _margin(un, reach)
            best = np.where(val < best, val, best)
        q = core.shape[1]
        for a in range(q):
            for b in range(a + 1, q):
                ka, kb = core[:, a], core[:, b]
                val = _pair_bound(c[rows, ka], r[rows, ka], c[rows, kb], r[rows, kb], uc, planar)
                best = np.where(val < best, val, best)
        for t in range(tri_ball.shape[1]):
            w0 = tuple(tri_w[:, t, 0, s, None] for s in range(3))
            w1 = tuple(tri_w[:, t, 1, s, None] for s in range(3))
            n0 = tuple(tri_n[:, t, 0, s, None] for s in range(3))
            n1 = tuple(tri_n[:, t, 1, s, None] for s in range(3))
            la, lb = _dot3(uc, w0), _dot3(uc, w1)
            mus = (
                (la * n0[0], la * n0[1], la * n0[2]),
                (lb * n1[0], lb * n1[1], lb * n1[2]),
                # the rest, so that the multipliers sum to u
                tuple(uc[s] - la * n0[s] - lb * n1[s] for s in range(3)),
            )
            val = np.zeros(u.shape[:2])
            size = np.zeros(u.shape[:2])
            for k in range(3):
                kk = tri_ball[:, t, k]
                ck = tuple(c[rows, kk, s, None] for s in range(3))
                sk = _norm3(mus[k])
                val += _dot3(mus[k], ck) + r[rows, kk, None] * sk
                size += sk
            val += _margin(size, reach)
            best = np.where(np.isfinite(val) & (val < best), val, best)
    return best


def support_bounds(
    centres: FloatArray,
    radii: FloatArray,
    n_balls: IntArray,
    origin: FloatArray,
    u: FloatArray,
) -> FloatArray:
    """Upper bounds on ``max_{x in K} u·(x - origin)`` for every region and direction.

    Parameters
    ----------
    centres, radii, n_balls : arrays (n, K, dim), (n, K), (n,)
        Packed regions (see :class:`~solvers.geometry.PackedRegions`).
    origin : array (n, dim)
    u : array (n, m, dim)
        Directions (any length; the bound scales with it).

    Returns
    -------
    array (n, m)
        Certified upper bounds (valid for any number of balls), equal to the support
        function up to rounding when the region has at most four balls.

    Examples
    --------
    >>> c = np.array([[[0.0, 0.0], [1.0, 0.0]]])
    >>> h = support_bounds(c, np.ones((1, 2)), np.array([2]), np.zeros((1, 2)),
    ...                    np.array([[[0.0, 1.0], [1.0, 0.0]]]))
    >>> np.round(h, 9).tolist()  # the lens tip at (0.5, sqrt(3)/2), its right end at x = 1
    [[0.866025404, 1.0]]
    """
    c = np.asarray(centres, dtype=np.float64) - np.asarray(origin, dtype=np.float64)[:, None]
    r = np.asarray(radii, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    core = _core_balls(c, r, np.asarray(n_balls, dtype=np.int64))
    n, _, dim = c.shape
    if dim == 3 and core.shape[1] >= 3:
        trip = np.array(list(combinations(range(core.shape[1]), 3)))
        balls = core[:, trip]  # (n, T, 3)
        rows = np.arange(n)[:, None, None]
        tc, tr = c[rows, balls], r[rows, balls]
        x = _triple_points(tc, tr)  # (n, T, 2, 3)
        with np.errstate(divide="ignore", invalid="ignore"):
            nrm = (x[:, :, :, None, :] - tc[:, :, None]) / tr[:, :, None, :, None]
            na, nb, nc = nrm[..., 0, :], nrm[..., 1, :], nrm[..., 2, :]
            bxc, cxa = np.cross(nb, nc), np.cross(nc, na)
            det = np.sum(na * bxc, axis=-1, keepdims=True)
            w = np.stack([bxc / det, cxa / det], axis=-2)  # Cramer's rule for the multipliers
        tri_ball = np.repeat(balls, 2, axis=1)
        tri_n = nrm[..., :2, :].reshape(n, -1, 2, 3)
        tri_w = w.reshape(n, -1, 2, 3)
    else:
        tri_ball = np.zeros((n, 0, 3), dtype=np.int64)
        tri_n = tri_w = np.zeros((n, 0, 2, dim))
    if dim == 2:  # the certificates work on 3-vectors
        c = np.concatenate([c, np.zeros((*c.shape[:-1], 1))], axis=-1)
        u = np.concatenate([u, np.zeros((*u.shape[:-1], 1))], axis=-1)
        tri_n = tri_w = np.zeros((n, 0, 2, 3))
    return _smallest_certificates(c, r, core, tri_ball, tri_n, tri_w, u, dim == 2)


def box_proposals(centres: FloatArray, radii: FloatArray, n_balls: IntArray) -> BoxProposals:
    """The smallest of the candidate oriented boxes containing each region.

    Examples
    --------
    >>> s = np.sqrt(3.0) * (1 - 1e-4)  # three unit balls meeting in a thin needle
    >>> c = np.array([[[0.0, 0, 0], [s, 0, 0], [s / 2, s * np.sqrt(3) / 2, 0]]])
    >>> box = box_proposals(c, np.ones((1, 3)), np.array([3]))
    >>> np.sort(np.round(box.hi[0] - box.lo[0], 4)).tolist()  # two across, one along it
    [0.0003, 0.0003, 0.0283]
    """
    c = np.asarray(centres, dtype=np.float64)
    r = np.asarray(radii, dtype=np.float64)
    nb = np.asarray(n_balls, dtype=np.int64)
    n, k_max, dim = c.shape
    real = np.arange(k_max)[None, :] < nb[:, None]
    origin = (c * real[..., None]).sum(1) / nb[:, None]
    frames = _candidate_frames(c, _core_balls(c, r, nb))
    n_frames = frames.shape[1]
    dirs = np.concatenate([frames, -frames], axis=2).reshape(n, -1, dim)
    h = support_bounds(c, r, nb, origin, dirs).reshape(n, n_frames, 2, dim)
    hi, lo = h[:, :, 0], -h[:, :, 1]
    width = hi - lo
    usable = np.all(np.isfinite(width) & (width > 0), axis=-1)
    pad = 1e-12 * width + 64.0 * _EPS * (np.abs(origin).max(-1) + (r.max(-1)))[:, None, None]
    hi, lo = hi + pad, lo - pad
    vol = np.where(usable, np.prod(np.where(usable[..., None], hi - lo, 1.0), axis=-1), np.inf)
    best = np.argmin(vol, axis=1)
    rows = np.arange(n)
    return BoxProposals(origin, frames[rows, best], lo[rows, best], hi[rows, best], vol[rows, best])
