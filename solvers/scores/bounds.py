"""Distance bounds between intersections of balls: ``d_min`` and ``d_max`` of every pair.

Both bounds use exact face candidates of an intersection of balls (spherical patches, circles
where two spheres meet, vertices where three meet): the projection onto a region and its
support function are the best feasible candidate. ``d_min`` comes from alternating
projections, certified by the support-function bound
``d >= min_{y in B} u.y - max_{x in A} u.x``; ``d_max`` maximises the convex function
``h_A(u) + h_B(-u)`` over unit directions by monotone ascent (``u <- x - y``) from candidate
directions (centre lines, cap-to-circle and vertex lines) and a direction grid.

The searches are compiled with numba (in :mod:`.bounds_kernels`) and run over pairs without
Python loops; :mod:`._bounds_numpy` is their pure-numpy twin, the same algorithm step for step
vectorised over pairs (``backend="numpy"``, and the default when numba is not installed).
This module validates the input and seeds the direction grid.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..geometry import PackedRegions
from ._bounds_numpy import bounds_numpy, faces_numpy
from .bounds_kernels import _bounds_kernel, _faces
from .intersections import _check_pairs, _resolve_backend

__all__ = ["distance_bounds"]

FloatArray = NDArray[np.float64]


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
    regions: PackedRegions, pairs: ArrayLike, n_directions: int = 64, backend: str = "auto"
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Distance range of every pair of regions: ``(d_min, d_max, d_min_gap)``, each (m,).

    Parameters
    ----------
    regions : PackedRegions
    pairs : int array (m, 2)
    n_directions : int
        Size of the direction grid that seeds the ``d_max`` search (besides the exact
        candidate directions).
    backend : {"auto", "numba", "numpy"}
        Compiled kernels or their pure-numpy twin (the same algorithm with the same
        floating-point operations, so the same bounds); ``"auto"`` is numba when it is
        installed.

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
    >>> lo, hi, gap = distance_bounds(regs, np.array([[0, 1]]), backend="numpy")
    >>> [round(float(v), 9) for v in (lo[0], hi[0])], bool(gap[0] < 1e-9)
    ([1.5, 3.5], True)
    """
    use_numba = _resolve_backend(backend) == "numba"
    pairs_arr = _check_pairs(regions, pairs)
    if len(pairs_arr) == 0:
        empty = np.zeros(0)
        return empty, empty.copy(), empty.copy()
    centres = np.ascontiguousarray(regions.centres, dtype=np.float64)
    radii = np.ascontiguousarray(regions.radii, dtype=np.float64)
    n_balls = np.ascontiguousarray(regions.n_balls, dtype=np.int64)
    grid = _direction_grid(regions.dim, int(n_directions))
    if not use_numba:
        return bounds_numpy(faces_numpy(centres, radii, n_balls), pairs_arr, grid)
    geo = (centres, radii, n_balls, *_faces(centres, radii, n_balls))
    d_min, d_max, gap = _bounds_kernel(geo, pairs_arr, grid)
    return d_min, d_max, gap
