"""The paper's plain Monte Carlo estimate of the distance distribution (reference method).

For every pair, ``n_samples`` independent pairs of points, each uniform in its region
(pseudo-random, :func:`~.sampling.sample_regions` with ``qmc=False``), and the fraction of
them within distance ``r``. Pairs that share a region share that region's points, so the
estimates of different pairs are correlated; each one on its own is plain Monte Carlo with
standard error ``sqrt(F (1 - F) / n_samples)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidProblemError
from ..geometry import PackedRegions
from .intersections import _check_pairs
from .sampling import sample_regions

__all__ = ["montecarlo_distance_cdf"]

FloatArray = NDArray[np.float64]

#: Distances held in memory at once (pairs are processed in chunks of this many).
_CHUNK = 4_000_000


def montecarlo_distance_cdf(
    regions: PackedRegions,
    pairs: ArrayLike,
    radii: ArrayLike,
    n_samples: int = 1000,
    seed: int = 0,
) -> FloatArray:
    """Plain Monte Carlo estimate of ``F_ij(r) = P(|X_i - X_j| <= r)``, shape (m, q).

    Parameters
    ----------
    regions : PackedRegions
    pairs : int array (m, 2)
    radii : float array (q,) or (m, q)
    n_samples : int
        Independent point pairs per pair of regions.
    seed : int
        Seed of the pseudo-random points.

    Examples
    --------
    >>> from solvers.geometry import Region, pack_regions
    >>> regs = pack_regions([Region.ball([0.0, 0, 0], 0.5), Region.ball([3.0, 0, 0], 0.5)])
    >>> montecarlo_distance_cdf(regs, np.array([[0, 1]]), np.array([1.9, 4.1])).tolist()
    [[0.0, 1.0]]
    """
    pairs_arr = _check_pairs(regions, pairs)
    m = len(pairs_arr)
    r = np.asarray(radii, dtype=np.float64)
    if r.ndim == 1:
        r = np.broadcast_to(r, (m, r.shape[0]))
    if r.ndim != 2 or r.shape[0] != m:
        raise InvalidProblemError("radii", f"must have shape (q,) or ({m}, q), got {r.shape}")
    if int(n_samples) < 1:
        raise InvalidProblemError("n_samples", f"must be a positive integer, got {n_samples}")
    out = np.zeros((m, r.shape[1]))
    if m == 0:
        return out
    # Sample only the regions that take part in a pair.
    used, local = np.unique(pairs_arr, return_inverse=True)
    local = local.reshape(-1, 2)
    k = int(regions.n_balls[used].max())
    sub = PackedRegions(regions.centres[used, :k], regions.radii[used, :k], regions.n_balls[used])
    pts = sample_regions(sub, int(n_samples), seed=seed, qmc=False)
    q = max(r.shape[1], 1)
    chunk = max(1, _CHUNK // (int(n_samples) * q))
    for start in range(0, m, chunk):
        rows = slice(start, min(start + chunk, m))
        dist = np.linalg.norm(pts[local[rows, 0]] - pts[local[rows, 1]], axis=-1)
        out[rows] = np.mean(dist[:, :, None] <= r[rows][:, None, :], axis=1)
    return out
