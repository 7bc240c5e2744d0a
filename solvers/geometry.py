"""Position regions: intersections of closed balls.

Every region the central node works with is an intersection of one or more closed balls
``B(c_k, r_k)`` in 2-D or 3-D. A single ball is the case ``k = 1``. For vectorised work
over many regions at once, :func:`pack_regions` stacks them into dense arrays, padding a
region with fewer balls by repeating its first ball (which leaves the intersection
unchanged and keeps all arithmetic finite).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidProblemError

__all__ = ["PackedRegions", "Region", "pack_regions"]

FloatArray = NDArray[np.float64]

#: Relative tolerance under which two balls are considered to touch in a single point.
TOUCH_TOL = 1e-12
#: Relative slack with which balls count as meeting: the region estimator certifies
#: non-emptiness to it (a common point within it of every ball), and ``validate`` accepts
#: what the estimator certifies (scoring reads such a pair as touching: a point region).
MEET_TOL = 1e-10


@dataclass(frozen=True, eq=False)
class Region:
    """An intersection of closed balls, ``∩_k B(centres[k], radii[k])``.

    Parameters
    ----------
    centres : array_like, shape (k, dim)
        Ball centres; ``dim`` is 2 or 3.
    radii : array_like, shape (k,)
        Ball radii, finite and non-negative. A radius of 0 makes the region a point.

    Examples
    --------
    >>> r = Region.ball([0.0, 0.0, 0.0], 1.0)
    >>> r.kind, r.dim
    ('ball', 3)
    """

    centres: FloatArray
    radii: FloatArray

    def __post_init__(self) -> None:
        centres = np.array(self.centres, dtype=np.float64, ndmin=2)
        radii = np.array(self.radii, dtype=np.float64, ndmin=1)
        object.__setattr__(self, "centres", centres)
        object.__setattr__(self, "radii", radii)
        centres.flags.writeable = False
        radii.flags.writeable = False

    @classmethod
    def ball(cls, centre: ArrayLike, radius: float) -> Region:
        """The single ball ``B(centre, radius)``."""
        return cls(np.asarray(centre, dtype=np.float64)[None, :], np.array([radius], dtype=float))

    @property
    def dim(self) -> int:
        return int(self.centres.shape[1])

    @property
    def n_balls(self) -> int:
        return int(self.radii.shape[0])

    @property
    def kind(self) -> str:
        return "ball" if self.n_balls == 1 else "ball_intersection"

    def contains(self, points: ArrayLike, tol: float = 1e-9) -> NDArray[np.bool_]:
        """Whether each point (shape ``(..., dim)``) lies in the region, up to ``tol``."""
        pts = np.asarray(points, dtype=np.float64)
        d = np.linalg.norm(pts[..., None, :] - self.centres, axis=-1)
        return np.all(d <= self.radii + tol * (1.0 + self.radii), axis=-1)

    def validate(self, field_name: str = "region") -> None:
        """Raise :class:`InvalidProblemError` unless the region is a valid, non-empty set."""
        c, r = self.centres, self.radii
        if c.ndim != 2 or c.shape[1] not in (2, 3):
            raise InvalidProblemError(
                f"{field_name}.centres", f"must have shape (k, 2) or (k, 3), got {c.shape}"
            )
        if r.ndim != 1 or r.shape[0] != c.shape[0] or r.shape[0] == 0:
            raise InvalidProblemError(
                f"{field_name}.radii", f"must hold one radius per centre, got shape {r.shape}"
            )
        if not np.all(np.isfinite(c)):
            raise InvalidProblemError(f"{field_name}.centres", "must be finite numbers")
        if not np.all(np.isfinite(r)):
            raise InvalidProblemError(f"{field_name}.radii", "must be finite numbers")
        if np.any(r < 0):
            raise InvalidProblemError(f"{field_name}.radii", "must be non-negative")
        if self.n_balls > 1 and not _intersection_nonempty(c, r):
            raise InvalidProblemError(field_name, "the balls have an empty intersection")


def _intersection_nonempty(centres: FloatArray, radii: FloatArray) -> bool:
    """Whether ``∩ B(c_k, r_k)`` is non-empty.

    Pairwise overlap is necessary; for three or more balls it is not sufficient, so a
    point is searched for by projecting cyclically onto the balls (Dykstra's algorithm
    converges to the nearest point of the intersection when it is non-empty), and, when it
    does not converge, by the convex programme the estimator uses.
    """
    d = np.linalg.norm(centres[:, None, :] - centres[None, :, :], axis=-1)
    slack = radii[:, None] + radii[None, :] - d
    scale = 1.0 + radii[:, None] + radii[None, :]
    if np.any(slack < -MEET_TOL * scale):
        return False
    if len(radii) <= 2:
        return True
    x = centres[np.argmin(radii)].copy()
    k = len(radii)
    increments = np.zeros_like(centres)
    for _ in range(2000):
        for i in range(k):
            y = x + increments[i]
            off = y - centres[i]
            n = float(np.linalg.norm(off))
            proj = y if n <= radii[i] else centres[i] + off * (radii[i] / n)
            increments[i] = y - proj
            x = proj
        dist = np.linalg.norm(x - centres, axis=1) - radii
        if np.all(dist <= MEET_TOL * (1.0 + radii)):
            return True
    if np.all(np.linalg.norm(x - centres, axis=1) - radii <= 1e-7 * (1.0 + radii)):
        return True
    # Projections crawl between nearly tangent spheres (a thin lens cut by a third ball): a
    # region with an interior point was called empty. The estimator's own test decides.
    from .ballsets import _exact_point

    return _exact_point(centres, radii, x) is not None


@dataclass(frozen=True)
class PackedRegions:
    """Regions stacked into dense arrays for vectorised scoring.

    Attributes
    ----------
    centres : ndarray, shape (n, K, dim)
    radii : ndarray, shape (n, K)
    n_balls : ndarray of int, shape (n,)
        How many balls each region really has (the rest repeat ball 0).
    """

    centres: FloatArray
    radii: FloatArray
    n_balls: NDArray[np.int64]

    @property
    def dim(self) -> int:
        return int(self.centres.shape[2])

    @property
    def all_balls(self) -> bool:
        return bool(np.all(self.n_balls == 1))


def pack_regions(regions: Sequence[Region]) -> PackedRegions:
    """Stack regions into :class:`PackedRegions` (pad by repeating each region's first ball).

    Parameters
    ----------
    regions : sequence of Region
        At least one region, all of one dimension.

    Returns
    -------
    PackedRegions
        ``K`` is the largest ball count; a region with fewer balls repeats its first one,
        which leaves the intersection unchanged.

    Raises
    ------
    InvalidProblemError
        When ``regions`` is empty or mixes dimensions.

    Examples
    --------
    >>> lens = Region(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([0.8, 0.8]))
    >>> packed = pack_regions([Region.ball([5.0, 5.0], 0.5), lens])
    >>> packed.centres.shape, packed.n_balls.tolist(), packed.all_balls
    ((2, 2, 2), [1, 2], False)
    >>> packed.centres[0].tolist(), packed.radii.tolist()
    ([[5.0, 5.0], [5.0, 5.0]], [[0.5, 0.5], [0.8, 0.8]])
    """
    if not regions:
        raise InvalidProblemError("regions", "at least one region is required")
    dim = regions[0].dim
    other = next((i for i, r in enumerate(regions) if r.dim != dim), None)
    if other is not None:
        raise InvalidProblemError(
            f"regions[{other}]", f"has dimension {regions[other].dim}, regions[0] {dim}"
        )
    k_max = max(r.n_balls for r in regions)
    n = len(regions)
    centres = np.empty((n, k_max, dim))
    radii = np.empty((n, k_max))
    counts = np.empty(n, dtype=np.int64)
    for i, reg in enumerate(regions):
        k = reg.n_balls
        centres[i, :k] = reg.centres
        radii[i, :k] = reg.radii
        centres[i, k:] = reg.centres[0]
        radii[i, k:] = reg.radii[0]
        counts[i] = k
    return PackedRegions(centres, radii, counts)
