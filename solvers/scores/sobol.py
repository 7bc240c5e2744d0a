"""Randomised Sobol points: the quasi-random uniforms behind :func:`~.sampling.sample_regions`.

One Sobol sequence with ``dim`` coordinates per region, randomised by a linear matrix scramble
and a digital shift, so that every point is uniform in the unit cube and the ``k``-th points of
any two regions form a low-discrepancy design for that pair. Beyond the dimensions scipy's
Sobol generator supports, the remaining coordinates are independent pseudo-random numbers.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

__all__ = ["region_uniforms", "scrambled_sobol"]

FloatArray = NDArray[np.float64]

_BITS = 30
_MAX_SOBOL_DIM = 21201


@lru_cache(maxsize=32)
def _sobol_columns(n_dims: int, m: int) -> NDArray[np.uint64]:
    """Generator columns (m, n_dims) of the unscrambled Sobol net with 2^m points.

    scipy enumerates the net in Gray-code order, so its point 2^(c+1) - 1 is column c.
    """
    # imported here: scipy.stats costs about 0.3 s, a third of importing solvers, and only
    # the sampling of intersections of balls needs it
    from scipy.stats import qmc

    pts = qmc.Sobol(n_dims, scramble=False, bits=_BITS).random_base2(m)
    cols = (pts[(1 << np.arange(1, m + 1)) - 1] * (1 << _BITS)).astype(np.uint64)
    cols.flags.writeable = False
    return cols


_DIGIT_SHIFT = np.arange(_BITS - 1, -1, -1, dtype=np.uint64)  # digit h sits at bit 29 - h


def scrambled_sobol(n_points: int, n_dims: int, rng: np.random.Generator) -> FloatArray:
    """Sobol points randomised by a linear matrix scramble and a digital shift (n_points, n_dims).

    The scramble is linear over GF(2), so it is applied to the generator columns once; the
    points are then XOR combinations of the scrambled columns (binary order, built by doubling).

    Examples
    --------
    >>> u = scrambled_sobol(8, 2, np.random.default_rng(0))
    >>> u.shape, sorted(np.floor(8 * u[:, 1]).astype(int).tolist())  # one point per eighth
    ((8, 2), [0, 1, 2, 3, 4, 5, 6, 7])
    """
    m = max(int(np.ceil(np.log2(max(n_points, 2)))), 1)
    cols = _sobol_columns(n_dims, m)
    h = np.arange(_BITS, dtype=np.uint64)
    lower = (np.uint64(1) << (np.uint64(_BITS) - h)) - np.uint64(1)
    lms = rng.integers(0, 1 << _BITS, size=(n_dims, _BITS), dtype=np.uint64) & lower
    lms |= np.uint64(1) << _DIGIT_SHIFT  # unit diagonal
    digits = (cols[:, :, None] >> _DIGIT_SHIFT) & np.uint64(1)
    scrambled = np.bitwise_xor.reduce(digits * lms[None], axis=2)
    ints = np.zeros((1 << m, n_dims), dtype=np.uint64)
    for c in range(m):
        ints[1 << c : 2 << c] = ints[: 1 << c] ^ scrambled[c]
    ints = ints[:n_points] ^ rng.integers(0, 1 << _BITS, size=n_dims, dtype=np.uint64)
    return (ints.astype(np.float64) + 0.5) / float(1 << _BITS)


def region_uniforms(
    n_regions: int, n_points: int, dim: int, rng: np.random.Generator, qmc: bool
) -> FloatArray:
    """Uniform numbers of shape (n_regions, n_points, dim); Sobol dims per region if qmc.

    Examples
    --------
    >>> u = region_uniforms(3, 16, 2, np.random.default_rng(0), qmc=True)
    >>> u.shape, bool(np.all((0 < u) & (u < 1)))
    ((3, 16, 2), True)
    """
    total = n_regions * dim
    if not qmc:
        return rng.random((n_regions, n_points, dim))
    n_q = min(total, _MAX_SOBOL_DIM - _MAX_SOBOL_DIM % dim)
    u = scrambled_sobol(n_points, n_q, rng)
    if n_q < total:  # beyond Sobol's dimensions: independent pseudo-random points (unbiased)
        u = np.concatenate([u, rng.random((n_points, total - n_q))], axis=1)
    return np.ascontiguousarray(u.reshape(n_points, n_regions, dim).transpose(1, 0, 2))
