"""Pure-numpy twin of the support-function kernel of :mod:`.proposals`.

Same inputs and outputs as the compiled ``_support_kernel``: the smallest weak-duality
certificate per region and direction, vectorised over regions and directions, with Python
loops only over the (few) balls, core pairs and triple points of a region. Every arithmetic
expression keeps the operand order of the compiled kernel, and ``best`` is updated by the
same "replace when strictly smaller" rule, so that both backends round alike; the kernel
uses nothing but ``+ - * /`` and square roots, which makes them agree to the last bit.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["support_numpy"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_EPS = float(np.finfo(np.float64).eps)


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


def support_numpy(
    c: FloatArray,
    r: FloatArray,
    core: IntArray,
    tri_ball: IntArray,
    tri_n: FloatArray,
    tri_w: FloatArray,
    u: FloatArray,
    planar: bool,
) -> FloatArray:
    """Smallest certificate per region and direction, (n, m); arguments as the compiled kernel.

    Examples
    --------
    >>> c = np.array([[[-0.5, 0.0, 0.0], [0.5, 0.0, 0.0]]])  # two unit discs, shifted to 0
    >>> h = support_numpy(c, np.ones((1, 2)), np.array([[0, 1]]), np.zeros((1, 0, 3), int),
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
