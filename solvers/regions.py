"""Position regions of the central node (Section "Position estimation").

The central node ``v_c`` knows its own position exactly and, for every other node ``i``,
the latest timestamped report ``(p_i, t_i)`` its table holds (broadcast protocol). From a
report of age ``dt = now - t_i`` it bounds where node ``i`` is *now* by an intersection of
closed balls (:class:`~solvers.geometry.Region`):

- Theorem 1: ``||p_i(now) - phat_i|| <= eps(dt)``, ``phat_i`` the nominal trajectory
  propagated from the report (``predict``; "hold position" by default).
- Hops: along the shortest path ``v_c = n_1, ..., n_m = i`` over the base links, each node is
  within ``r_hop`` of the previous one. The paper takes ``r = v dt`` (signal speed times the
  hop delay; the age of the report for the first hop). A kept link also implies a distance
  ``<= R``, so ``r_hop = min(v dt, R)`` is used, which is never looser.

The multi-hop region is ``P_m = (P_{m-1} ⊕ B(r_hop)) ∩ B(phat_m, eps_m)``. A Minkowski sum of
an intersection of balls is not an intersection of balls, so each ball of ``P_{m-1}`` is
dilated instead: ``(∩_k B_k) ⊕ B(r) ⊆ ∩_k (B_k ⊕ B(r))`` because a point within ``r`` of a
point lying in every ``B_k`` is within ``r`` of each ``B_k``. The result is an outer (sound)
approximation; unrolled, ``P_m = ∩_j B(phat_j, eps_j + r_{j+1} + ... + r_m)`` over the path.

Soundness rests on the paper's premises: Assumption 1 with ``||d|| <= d_M``, reports that
are exact states at their timestamps, kept links still within ``R``, and neighbours within
``v dt`` of each other (the paper applies the signal-travel bound to current positions,
which is accurate when robots are slow next to the signal). If reports contradict them,
a region can come out empty; the estimator then keeps the Theorem 1 ball alone (or raises
with ``on_inconsistent="raise"``). Optional link shrinking (:func:`shrink_regions`)
intersects each region with its neighbours' regions dilated by ``R``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import LinearConstraint, minimize
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import shortest_path

from .errors import InvalidProblemError
from .geometry import Region, pack_regions
from .model import error_bound

__all__ = [
    "EstimatorParameters",
    "Predictor",
    "Report",
    "ReportTable",
    "estimate_regions",
    "multi_hop_regions",
    "one_hop_region",
    "prune_redundant_balls",
    "shrink_regions",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
#: ``predict(node, position, t_from, t_to) -> position``: nominal-trajectory propagation.
Predictor = Callable[[int, FloatArray, float, float], ArrayLike]
OnInconsistent = Literal["fallback", "raise"]

#: Relative slack with which a point counts as inside a ball when certifying non-emptiness.
_TOL = 1e-10


def _finite(field: str, value: float) -> float:
    x = float(value)
    if not math.isfinite(x):
        raise InvalidProblemError(field, f"must be a finite number, got {value!r}")
    return x


def _position(field: str, value: ArrayLike, dim: int | None = None) -> FloatArray:
    p = np.array(value, dtype=np.float64)
    if p.ndim != 1 or p.shape[0] not in (2, 3):
        raise InvalidProblemError(field, f"must be a 2-D or 3-D point, got shape {p.shape}")
    if dim is not None and p.shape[0] != dim:
        raise InvalidProblemError(field, f"must have dimension {dim}, got {p.shape[0]}")
    if not np.all(np.isfinite(p)):
        raise InvalidProblemError(field, "must be finite numbers")
    return p


@dataclass(frozen=True)
class EstimatorParameters:
    """Constants of the estimator.

    Attributes
    ----------
    gain : float
        ``lambda > 1/2`` of Assumption 1.
    disturbance_bound : float
        ``d_M >= 0``.
    signal_speed : float
        ``v > 0``, speed of the communication medium.
    communication_radius : float
        ``R > 0``.

    Examples
    --------
    >>> EstimatorParameters(1.0, 0.1, 50.0, 10.0).validate()
    """

    gain: float
    disturbance_bound: float
    signal_speed: float
    communication_radius: float

    def validate(self) -> None:
        """Raise :class:`InvalidProblemError` naming the first bad field."""
        error_bound(0.0, self.gain, self.disturbance_bound)  # checks lambda and d_M
        for name in ("signal_speed", "communication_radius"):
            x = float(getattr(self, name))
            if not math.isfinite(x) or x <= 0.0:
                raise InvalidProblemError(name, f"must be a finite number > 0, got {x!r}")

    def eps(self, dt: ArrayLike) -> FloatArray:
        """Theorem 1 bound ``eps(dt)`` for these constants."""
        return error_bound(dt, self.gain, self.disturbance_bound)


@dataclass(frozen=True, eq=False)
class Report:
    """One entry of a node's table: where a node was (``position``) at ``timestamp``."""

    position: FloatArray
    timestamp: float

    def __post_init__(self) -> None:
        p = _position("report.position", self.position)
        p.flags.writeable = False
        object.__setattr__(self, "position", p)
        object.__setattr__(self, "timestamp", _finite("report.timestamp", self.timestamp))


class ReportTable(Mapping[int, Report]):
    """Node ``owner``'s table ``{i: Report}`` (the message ``M^l`` it broadcasts).

    :meth:`receive` merges a neighbour's table with the protocol's rule: for each node, keep
    the report with the latest timestamp (``t_i^l = max_k t_i^k``, ``p_i^l`` the matching
    position); on a tie the report already held is kept.

    Examples
    --------
    >>> a, b = ReportTable(0), ReportTable(1)
    >>> a.record(0, [0.0, 0.0], 1.0); b.record(1, [5.0, 0.0], 1.0)
    >>> a.receive(b)
    1
    >>> a[1].timestamp, sorted(a)
    (1.0, [0, 1])
    """

    def __init__(self, owner: int, reports: Mapping[int, Report] | None = None) -> None:
        if int(owner) != owner or owner < 0:
            raise InvalidProblemError("owner", f"must be a node index >= 0, got {owner!r}")
        self._owner = int(owner)
        self._reports: dict[int, Report] = {}
        if reports is not None:
            self.receive(reports)

    @property
    def owner(self) -> int:
        return self._owner

    def __getitem__(self, node: int) -> Report:
        return self._reports[node]

    def __iter__(self) -> Iterator[int]:
        return iter(self._reports)

    def __len__(self) -> int:
        return len(self._reports)

    def _offer(self, node: int, report: Report) -> bool:
        if not isinstance(report, Report):
            raise InvalidProblemError(f"table[{node}]", "must be a Report")
        if int(node) != node or node < 0:
            raise InvalidProblemError("table", f"node index must be an int >= 0, got {node!r}")
        held = self._reports.get(int(node))
        if held is not None and report.timestamp <= held.timestamp:
            return False
        self._reports[int(node)] = report
        return True

    def record(self, node: int, position: ArrayLike, timestamp: float) -> None:
        """Store a direct observation (typically the owner's own state), same rule."""
        self._offer(node, Report(np.asarray(position, dtype=np.float64), timestamp))

    def receive(self, other: Mapping[int, Report]) -> int:
        """Merge another table; return how many entries were replaced or added."""
        return sum(self._offer(node, rep) for node, rep in other.items())

    def copy(self) -> ReportTable:
        """A snapshot (reports are immutable, so a shallow copy suffices)."""
        out = ReportTable(self._owner)
        out._reports = dict(self._reports)
        return out


# --- intersections of balls: certifying non-emptiness and dropping redundant balls ---------


def _feasible_points(
    centres: FloatArray, radii: FloatArray, start: FloatArray, iters: int = 200
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Cyclic projections onto the balls, batched over regions (shapes (n,K,dim), (n,K)).

    Converges to a common point when the intersection is non-empty; ``ok`` flags the regions
    for which a point inside every ball (to ``_TOL``) was found.
    """
    x = start.copy()
    tol = _TOL * (1.0 + radii)
    ok = np.zeros(len(x), dtype=bool)
    for _ in range(iters):
        ok = np.all(np.linalg.norm(x[:, None] - centres, axis=-1) - radii <= tol, axis=1)
        if ok.all():
            break
        for k in range(centres.shape[1]):
            g = x - centres[:, k]
            ng = np.linalg.norm(g, axis=1)
            scale = np.where(ng > radii[:, k], radii[:, k] / np.where(ng > 0, ng, 1.0), 1.0)
            x = np.where(ok[:, None], x, centres[:, k] + g * scale[:, None])
    return x, ok


def _exact_point(centres: FloatArray, radii: FloatArray, start: FloatArray) -> FloatArray | None:
    """A point of ``∩ B(c_k, r_k)``, or ``None`` if it is empty (to tolerance).

    ``x`` is in every ball iff ``max_k ||x - c_k||^2 - r_k^2 <= 0``; minimising that maximum
    is the convex QP ``min |x|^2 + s`` s.t. ``s >= b_k - 2 c_k.x`` (SLSQP, after centring
    and scaling), polished by cyclic projections.
    """
    shift = centres.mean(axis=0)
    scale = max(float(np.max(radii)), float(np.ptp(centres, axis=0).max()), 1e-300)
    c = (centres - shift) / scale
    r = radii / scale
    b = np.einsum("kd,kd->k", c, c) - r * r
    dim = c.shape[1]
    x0 = (start - shift) / scale
    z0 = np.append(x0, np.max(b - 2.0 * c @ x0))
    # s + 2 c_k.x >= b_k, linear in z = (x, s)
    cons = LinearConstraint(np.hstack([2.0 * c, np.ones((len(r), 1))]), b, np.inf)

    def objective(z: FloatArray) -> float:
        return float(z[:dim] @ z[:dim] + z[dim])

    def gradient(z: FloatArray) -> FloatArray:
        return np.append(2.0 * z[:dim], 1.0)

    res = minimize(
        objective,
        z0.astype(np.float64),
        jac=gradient,
        constraints=cons,
        method="SLSQP",
        options={"ftol": 1e-15, "maxiter": 500},
    )
    x, ok = _feasible_points(c[None], r[None], res.x[None, :dim], iters=100)
    return x[0] * scale + shift if ok[0] else None


def _lens_farthest(
    ci: FloatArray, ri: FloatArray, cj: FloatArray, rj: FloatArray, q: FloatArray
) -> FloatArray:
    """Largest distance from ``q`` to the lens ``B_i ∩ B_j`` (broadcast); inf if not a lens.

    The maximum of a convex function over the lens is on its boundary: either the farthest
    point of one sphere from ``q`` when it lies in the other ball, or a point of the rim
    (circle in 3-D, two points in 2-D) where ``z^2 + (w + h)^2`` is exact.
    """
    u = cj - ci
    d = np.linalg.norm(u, axis=-1)
    proper = (d > np.abs(ri - rj)) & (d < ri + rj)
    with np.errstate(divide="ignore", invalid="ignore"):
        uh = u / d[..., None]
        a = (d * d + ri * ri - rj * rj) / (2.0 * d)
        h = np.sqrt(np.maximum(ri * ri - a * a, 0.0))
        v = q - (ci + a[..., None] * uh)
        z = np.sum(v * uh, axis=-1)
        w = np.sqrt(np.maximum(np.sum(v * v, axis=-1) - z * z, 0.0))
        far = np.sqrt(z * z + (w + h) ** 2)
        for c, r, co, ro in ((ci, ri, cj, rj), (cj, rj, ci, ri)):
            g = c - q
            ng = np.linalg.norm(g, axis=-1)
            tip = c + g * (r / ng)[..., None]
            valid = (ng == 0.0) | (np.linalg.norm(tip - co, axis=-1) <= ro)
            far = np.where(valid, np.maximum(far, ng + r), far)
    return np.where(proper, far, np.inf)


def _drop_redundant(
    centres: FloatArray, radii: FloatArray, keep: NDArray[np.bool_], lenses: bool
) -> NDArray[np.bool_]:
    """One sequential pass, largest ball first, over the balls still flagged in ``keep``.

    A ball is dropped when a kept other ball lies inside it or (``lenses``) the lens of two
    kept others does: it then contains the intersection of the balls that stay, so the set
    is unchanged (of two identical balls, one goes).
    """
    n, k, _ = centres.shape
    keep = keep.copy()
    dist = np.linalg.norm(centres[:, :, None] - centres[:, None, :], axis=-1)
    inside = dist + radii[:, :, None] <= radii[:, None, :]  # [n, a, b]: B_a ⊆ B_b
    iu, ju = np.triu_indices(k, 1)
    if lenses:
        far = _lens_farthest(
            centres[:, None, iu],
            radii[:, None, iu],
            centres[:, None, ju],
            radii[:, None, ju],
            centres[:, :, None],
        )
        lens_inside = far <= radii[:, :, None]  # [n, q, pair]
    order = np.argsort(-radii, axis=1, kind="stable")
    rows = np.arange(n)
    for s in range(k):
        q = order[:, s]
        others = keep.copy()
        others[rows, q] = False
        redundant = np.any(inside[rows, :, q] & others, axis=1)
        if lenses:
            redundant |= np.any(lens_inside[rows, q] & others[:, iu] & others[:, ju], axis=1)
        keep[rows, q] &= ~redundant
    return keep


def _prune_mask(centres: FloatArray, radii: FloatArray) -> NDArray[np.bool_]:
    """Which balls to keep, batched over regions (shapes (n,K,dim), (n,K)); same sets.

    Ball-in-ball tests run first; the costlier lens tests (cubic in the ball count) then
    run only on the survivors, compacted to the front of the arrays.
    """
    n, k, _ = centres.shape
    keep = _drop_redundant(centres, radii, np.ones((n, k), dtype=bool), lenses=False)
    counts = keep.sum(axis=1)
    sub = np.flatnonzero(counts >= 3)
    if sub.size == 0:
        return keep
    order = np.argsort(~keep[sub], axis=1, kind="stable")[:, : int(counts.max())]
    c2 = np.take_along_axis(centres[sub], order[..., None], axis=1)
    r2 = np.take_along_axis(radii[sub], order, axis=1)
    k2 = _drop_redundant(c2, r2, np.take_along_axis(keep[sub], order, axis=1), lenses=True)
    kept = keep[sub]
    np.put_along_axis(kept, order, k2, axis=1)
    keep[sub] = kept
    return keep


def _pruned_regions(centres: FloatArray, radii: FloatArray, counts: IntArray) -> list[Region]:
    """Regions from padded ball arrays, pruning each group of equal ball count at once."""
    out: list[Region | None] = [None] * len(counts)
    for k in np.unique(counts):
        idx = np.flatnonzero(counts == k)
        c, r = centres[idx, :k], radii[idx, :k]
        keep = _prune_mask(c, r)
        for row, i in enumerate(idx):
            out[i] = Region(c[row, keep[row]], r[row, keep[row]])
    return out  # type: ignore[return-value]


def prune_redundant_balls(region: Region) -> Region:
    """Drop balls that contain the intersection of the others (same set, fewer balls).

    Examples
    --------
    >>> reg = Region([[0.0, 0.0], [0.5, 0.0], [0.0, 0.1]], [1.0, 3.0, 2.0])
    >>> prune_redundant_balls(reg).n_balls
    1
    """
    keep = _prune_mask(region.centres[None], region.radii[None])[0]
    return Region(region.centres[keep], region.radii[keep])


# --- validation helpers ----------------------------------------------------------------------


def _links(links: ArrayLike, n: int | None = None) -> IntArray:
    arr = np.asarray(links)
    if arr.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != 2 or not np.issubdtype(arr.dtype, np.integer):
        raise InvalidProblemError("links", f"must be an (m, 2) array of node indices, got {arr!r}")
    out = arr.astype(np.int64)
    if np.any(out < 0) or (n is not None and np.any(out >= n)):
        raise InvalidProblemError("links", f"node indices must lie in [0, {n})")
    if np.any(out[:, 0] == out[:, 1]):
        raise InvalidProblemError("links", "a link must join two different nodes")
    return out


def _delay(field: str, value: ArrayLike) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if not np.all(np.isfinite(arr)) or np.any(arr < 0.0):
        raise InvalidProblemError(field, "delays must be finite numbers >= 0")
    return arr


def _shortest_path_tree(central: int, links: IntArray, n: int) -> tuple[IntArray, IntArray]:
    """BFS depths from the central node and, for each node, its lowest-index parent."""
    a = np.concatenate([links[:, 0], links[:, 1]])
    b = np.concatenate([links[:, 1], links[:, 0]])
    adj = coo_matrix((np.ones(len(a)), (a, b)), shape=(n, n)).tocsr()
    dist = shortest_path(adj, method="D", unweighted=True, indices=central)
    depth = np.where(np.isfinite(dist), dist, -1).astype(np.int64)
    step = (depth[a] >= 0) & (depth[b] == depth[a] + 1)
    parents = np.full(n, n, dtype=np.int64)
    np.minimum.at(parents, b[step], a[step])
    parents[parents == n] = -1
    return parents, depth


def _tree_hop_delays(
    hop_delay: float | Mapping[tuple[int, int], float] | ArrayLike,
    links: IntArray,
    parents: IntArray,
) -> FloatArray:
    """Delay of the hop ``parents[i] -> i`` for every node (0 where there is none)."""
    n = len(parents)
    child = np.flatnonzero(parents >= 0)
    tree_key = np.minimum(child, parents[child]) * n + np.maximum(child, parents[child])
    link_key = np.minimum(links[:, 0], links[:, 1]) * n + np.maximum(links[:, 0], links[:, 1])
    out = np.zeros(n)
    if isinstance(hop_delay, Mapping):
        known = set(link_key.tolist())
        by_key: dict[int, float] = {}
        for key, value in hop_delay.items():
            i, j = (int(x) for x in key)
            k = min(i, j) * n + max(i, j)
            if k not in known:
                raise InvalidProblemError(f"hop_delay[{key}]", "is not a base link")
            by_key[k] = max(by_key.get(k, 0.0), float(_delay(f"hop_delay[{key}]", value)))
        for c, k in zip(child, tree_key.tolist(), strict=True):
            if k not in by_key:
                raise InvalidProblemError(f"hop_delay[({parents[c]}, {c})]", "missing delay")
            out[c] = by_key[k]
        return out
    arr = _delay("hop_delay", hop_delay)
    if arr.ndim == 0:
        out[child] = float(arr)
        return out
    if arr.shape != (len(links),):
        raise InvalidProblemError(
            "hop_delay", f"must be a number, a mapping or shape ({len(links)},)"
        )
    # Duplicate links may carry different delays: the largest one is the safe choice.
    uniq, inverse = np.unique(link_key, return_inverse=True)
    worst = np.zeros(len(uniq))
    np.maximum.at(worst, inverse, arr)
    out[child] = worst[np.searchsorted(uniq, tree_key)]
    return out


# --- the estimator ---------------------------------------------------------------------------


def _centres(
    predict: Predictor | None,
    positions: FloatArray,
    timestamps: FloatArray,
    now: float,
    central: int,
) -> FloatArray:
    if predict is None:
        return positions.copy()
    out = positions.copy()
    for i in range(len(positions)):
        if i != central:
            got = predict(i, positions[i].copy(), float(timestamps[i]), now)
            out[i] = _position(f"predict({i})", got, positions.shape[1])
    return out


def _path_balls(
    central: int,
    phat: FloatArray,
    eps: FloatArray,
    first_r: FloatArray,
    hop_r: FloatArray,
    parents: IntArray,
    depth: IntArray,
    on_inconsistent: OnInconsistent,
) -> tuple[FloatArray, FloatArray, IntArray]:
    """Padded balls of every node's region, one BFS level at a time.

    A node at depth k has slots 0..k: the dilated balls of its parent then its own
    Theorem 1 ball; later slots repeat the own ball. A witness point is carried along the
    tree to certify non-emptiness cheaply: the parent's witness moved towards ``phat`` by at
    most ``r_hop`` stays in every dilated ball, so it suffices to check the new ball.
    """
    n_depth = max(int(depth.max()), 0)
    balls_c = np.repeat(phat[:, None], n_depth + 1, axis=1)
    balls_r = np.repeat(eps[:, None], n_depth + 1, axis=1)
    counts = np.where(depth >= 0, depth + 1, 1)
    witness = phat.copy()
    for k in range(1, n_depth + 1):
        idx = np.flatnonzero(depth == k)
        par = parents[idx]
        r = first_r[idx] if k == 1 else hop_r[idx]
        balls_c[idx, :k] = balls_c[par, :k]
        balls_r[idx, :k] = balls_r[par, :k] + r[:, None]
        g = phat[idx] - witness[par]
        ng = np.linalg.norm(g, axis=1)
        step = np.where(ng > r, r / np.where(ng > 0, ng, 1.0), 1.0)
        witness[idx] = witness[par] + g * step[:, None]
        ok = np.maximum(ng - r, 0.0) <= eps[idx] + _TOL * (1.0 + eps[idx])
        for i in idx[~ok]:
            point = _exact_point(balls_c[i, : k + 1], balls_r[i, : k + 1], witness[i])
            if point is not None:
                witness[i] = point
                continue
            if on_inconsistent == "raise":
                raise InvalidProblemError(
                    f"table[{i}]", "the report contradicts the path constraints (empty region)"
                )
            balls_c[i], balls_r[i], counts[i], witness[i] = phat[i], eps[i], 1, phat[i]
    return balls_c, balls_r, counts


def _tree_regions(
    central: int,
    positions: FloatArray,
    timestamps: FloatArray,
    parents: IntArray,
    depth: IntArray,
    hop_delays: FloatArray,
    now: float,
    params: EstimatorParameters,
    predict: Predictor | None,
    kept_links: bool,
    on_inconsistent: OnInconsistent,
    prune: bool,
) -> list[Region]:
    ages = now - timestamps
    ages[central] = 0.0
    phat = _centres(predict, positions, timestamps, now, central)
    phat[central] = positions[central]
    eps = params.eps(ages)
    eps[central] = 0.0
    v, big_r = float(params.signal_speed), float(params.communication_radius)
    first_r, hop_r = v * ages, v * hop_delays
    if kept_links:
        first_r, hop_r = np.minimum(first_r, big_r), np.minimum(hop_r, big_r)
    balls_c, balls_r, counts = _path_balls(
        central, phat, eps, first_r, hop_r, parents, depth, on_inconsistent
    )
    if prune:
        return _pruned_regions(balls_c, balls_r, counts)
    return [Region(balls_c[i, :k], balls_r[i, :k]) for i, k in enumerate(counts)]


def one_hop_region(
    receiver_position: ArrayLike,
    report: Report,
    now: float,
    params: EstimatorParameters,
    predict: Predictor | None = None,
    *,
    node: int | None = None,
    kept_link: bool = False,
    on_inconsistent: OnInconsistent = "fallback",
) -> Region:
    """Region of a one-hop neighbour (eq. "pos est 1 hop").

    ``B(receiver, r) ∩ B(phat, eps(dt))`` with ``dt = now - report.timestamp``,
    ``r = v dt`` (``min(v dt, R)`` when ``kept_link``: the pair shares a kept link) and
    ``phat = predict(node, report.position, report.timestamp, now)`` (the reported position
    by default). ``node`` is required when ``predict`` is given. If the two balls miss each
    other the premises are violated: the Theorem 1 ball is returned alone ("fallback").

    Examples
    --------
    >>> params = EstimatorParameters(1.0, 0.5, 2.0, 10.0)
    >>> reg = one_hop_region([0.0, 0.0], Report([1.0, 0.0], 1.5), 2.0, params)
    >>> reg.radii.round(4).tolist()
    [1.0, 0.3326]
    """
    params.validate()
    recv = _position("receiver_position", receiver_position)
    if report.position.shape[0] != recv.shape[0]:
        raise InvalidProblemError("report.position", "must have the receiver's dimension")
    t_now = _finite("now", now)
    age = t_now - report.timestamp
    if age < 0:
        raise InvalidProblemError("report.timestamp", "lies in the future of now")
    if predict is not None and node is None:
        raise InvalidProblemError("node", "is required when predict is given")
    centre = report.position.copy()
    if predict is not None and node is not None:
        centre = _position(f"predict({node})", predict(node, centre, report.timestamp, t_now))
    eps = float(params.eps(age))
    r = float(params.signal_speed) * age
    if kept_link:
        r = min(r, float(params.communication_radius))
    if np.linalg.norm(recv - centre) <= r + eps + _TOL * (1.0 + r + eps):
        return Region(np.stack([recv, centre]), np.array([r, eps]))
    if on_inconsistent == "raise":
        raise InvalidProblemError("report", "the two balls of the one-hop region do not meet")
    return Region.ball(centre, eps)


def multi_hop_regions(
    central_node: int,
    positions: ArrayLike,
    timestamps: ArrayLike,
    parents: ArrayLike,
    hop_delays: ArrayLike,
    now: float,
    params: EstimatorParameters,
    predict: Predictor | None = None,
    *,
    kept_links: bool = True,
    on_inconsistent: OnInconsistent = "fallback",
    prune: bool = True,
) -> list[Region]:
    """Regions of all nodes along a shortest-path tree (eq. "pos est multi hop").

    Parameters
    ----------
    central_node : int
        Root of the tree; its row of ``positions`` is its exact current position.
    positions, timestamps : array_like, shapes (n, dim), (n,)
        Latest report of every node (the central node's timestamp is ignored).
    parents : array_like of int, shape (n,)
        Parent of each node in the tree, ``-1`` for the root and for unreachable nodes
        (whose region is then the Theorem 1 ball alone).
    hop_delays : array_like, shape (n,)
        Delay of the hop ``parents[i] -> i``; used from depth 2 on (the first hop uses the
        age of the report, as in the one-hop equation).
    kept_links : bool
        Whether tree edges are kept base links, which caps every hop radius at ``R``.

    Examples
    --------
    >>> params = EstimatorParameters(1.0, 0.1, 4.0, 10.0)
    >>> regs = multi_hop_regions(0, [[0, 0], [1, 0], [2, 0]], [0.0, 1.5, 1.0], [-1, 0, 1],
    ...                          [0.0, 0.5, 0.5], 2.0, params, prune=False)
    >>> [r.n_balls for r in regs]
    [1, 2, 3]
    """
    params.validate()
    t_now = _finite("now", now)
    pos = np.array(positions, dtype=np.float64)
    if pos.ndim != 2 or pos.shape[1] not in (2, 3) or not np.all(np.isfinite(pos)):
        raise InvalidProblemError("positions", "must be a finite (n, 2) or (n, 3) array")
    n = len(pos)
    ts = np.array(timestamps, dtype=np.float64)
    if ts.shape != (n,) or not np.all(np.isfinite(ts)):
        raise InvalidProblemError("timestamps", f"must be {n} finite numbers")
    central = int(central_node)
    if not 0 <= central < n:
        raise InvalidProblemError("central_node", f"must lie in [0, {n})")
    ts[central] = t_now
    if np.any(ts > t_now):
        raise InvalidProblemError("timestamps", "a report lies in the future of now")
    par = np.asarray(parents)
    if par.shape != (n,) or not np.issubdtype(par.dtype, np.integer):
        raise InvalidProblemError("parents", f"must be {n} integers")
    par = par.astype(np.int64)
    if np.any(par < -1) or np.any(par >= n) or par[central] != -1:
        raise InvalidProblemError("parents", "must lie in [-1, n) with -1 at the central node")
    delays = _delay("hop_delays", hop_delays)
    if delays.shape != (n,):
        raise InvalidProblemError("hop_delays", f"must have shape ({n},)")
    depth = np.full(n, -1, dtype=np.int64)
    depth[central] = 0
    for k in range(1, n):
        new = (depth < 0) & (par >= 0) & (depth[np.maximum(par, 0)] == k - 1)
        if not new.any():
            break
        depth[new] = k
    if np.any((depth < 0) & (par >= 0)):
        raise InvalidProblemError("parents", "must form a tree rooted at the central node")
    return _tree_regions(
        central,
        pos,
        ts,
        par,
        depth,
        delays,
        t_now,
        params,
        predict,
        kept_links,
        on_inconsistent,
        prune,
    )


def estimate_regions(
    central_node: int,
    central_position: ArrayLike,
    table: Mapping[int, Report],
    links: ArrayLike,
    now: float,
    params: EstimatorParameters,
    hop_delay: float | Mapping[tuple[int, int], float] | ArrayLike,
    predict: Predictor | None = None,
    shrink: bool = False,
    *,
    n_nodes: int | None = None,
    shrink_rounds: int = 1,
    on_inconsistent: OnInconsistent = "fallback",
) -> list[Region]:
    """Position regions of every node ``0..n-1``, as the central node computes them.

    The shortest-path tree over the base ``links`` is grown by BFS from the central node
    (each node's parent is its lowest-index neighbour one level up). Depth-1 nodes get the
    one-hop region, deeper ones the multi-hop recursion, every hop along a kept link
    (radius ``min(v dt, R)``); nodes the base graph does not reach get the Theorem 1 ball.
    The central node's region is the point ball at ``central_position``. Redundant balls
    are pruned; ``shrink`` applies :func:`shrink_regions` afterwards.

    Parameters
    ----------
    table : ReportTable or mapping {node: Report}
        Latest report of every node other than the central node (its own entry is ignored).
    links : array_like of int, shape (m, 2)
        The base links.
    hop_delay : float, mapping {(i, j): delay} or array_like of shape (m,)
        One-hop communication delay, for all links or per link (unordered pairs).
    n_nodes : int, optional
        Number of nodes; by default one more than the largest index seen.

    Examples
    --------
    >>> params = EstimatorParameters(1.0, 0.1, 4.0, 3.0)
    >>> tab = ReportTable(0)
    >>> tab.record(1, [2.0, 0.0], 9.5); tab.record(2, [4.0, 0.0], 9.0)
    >>> regs = estimate_regions(0, [0.0, 0.0], tab, [[0, 1], [1, 2]], 10.0, params, 0.5)
    >>> [bool(r.contains([2.0 * i, 0.0])) for i, r in enumerate(regs)]
    [True, True, True]
    """
    params.validate()
    t_now = _finite("now", now)
    p_c = _position("central_position", central_position)
    central = int(central_node)
    if central != central_node or central < 0:
        raise InvalidProblemError("central_node", "must be a node index >= 0")
    keys = list(table.keys())
    for key in keys:
        if not isinstance(key, int | np.integer) or key < 0:
            raise InvalidProblemError("table", f"node index must be an int >= 0, got {key!r}")
    link_arr = _links(links)
    n = 1 + max([central, *keys, *link_arr.ravel().tolist()]) if n_nodes is None else n_nodes
    if central >= n:
        raise InvalidProblemError("central_node", f"must lie in [0, {n})")
    link_arr = _links(link_arr, n)
    if keys and max(keys) >= n:
        raise InvalidProblemError(f"table[{max(keys)}]", f"unknown node (n_nodes = {n})")
    positions = np.empty((n, p_c.shape[0]))
    timestamps = np.empty(n)
    for i in range(n):
        if i == central:
            positions[i], timestamps[i] = p_c, t_now
            continue
        rep = table.get(i)
        if rep is None:
            raise InvalidProblemError(f"table[{i}]", "missing report for this node")
        if not isinstance(rep, Report) or rep.position.shape != p_c.shape:
            raise InvalidProblemError(f"table[{i}]", "must be a Report of the central dimension")
        if rep.timestamp > t_now:
            raise InvalidProblemError(f"table[{i}].timestamp", "lies in the future of now")
        positions[i], timestamps[i] = rep.position, rep.timestamp
    parents, depth = _shortest_path_tree(central, link_arr, n)
    delays = _tree_hop_delays(hop_delay, link_arr, parents)
    regions = _tree_regions(
        central,
        positions,
        timestamps,
        parents,
        depth,
        delays,
        t_now,
        params,
        predict,
        True,
        on_inconsistent,
        True,
    )
    if shrink:
        regions = shrink_regions(regions, link_arr, params.communication_radius, shrink_rounds)
    return regions


def shrink_regions(
    regions: Sequence[Region], links: ArrayLike, R: float, rounds: int = 1
) -> list[Region]:
    """Tighten regions with the kept links: ``P_i <- P_i ∩ (P_j ⊕ B(R))`` for each link.

    A kept link keeps its nodes within ``R``, so the true position of ``i`` lies in the
    ``R``-dilation of ``P_j``; the intersection of ``P_j``'s balls grown by ``R`` contains
    that dilation (the same outer approximation as the multi-hop recursion). All links
    are applied at once per round from the previous round's regions. Balls already implied
    by a region are not added. If the links contradict the regions (the intersection would
    be empty), the grown balls are added one by one, smallest first, skipping any that
    would empty the region, so no region is ever emptied. The result is pruned; each output
    region is a subset of the input one.

    Examples
    --------
    >>> regs = [Region.ball([0.0, 0.0], 0.1), Region.ball([1.5, 0.0], 1.0)]
    >>> out = shrink_regions(regs, [[0, 1]], R=1.0)
    >>> out[1].n_balls, bool(out[1].contains([2.4, 0.0]))
    (2, False)
    """
    big_r = float(R)
    if not math.isfinite(big_r) or big_r <= 0:
        raise InvalidProblemError("R", f"must be a finite number > 0, got {R!r}")
    if int(rounds) != rounds or rounds < 0:
        raise InvalidProblemError("rounds", f"must be an integer >= 0, got {rounds!r}")
    current = list(regions)
    link_arr = _links(links, len(current))
    if not current or len(link_arr) == 0:
        return current
    for _ in range(int(rounds)):
        updated = _shrink_round(current, link_arr, big_r)
        if updated is None:
            break
        current = updated
    return current


def _shrink_round(regions: list[Region], links: IntArray, big_r: float) -> list[Region] | None:
    packed = pack_regions(regions)
    cen, rad, nb = packed.centres, packed.radii, packed.n_balls
    k, dim = cen.shape[1], cen.shape[2]
    recv = np.concatenate([links[:, 0], links[:, 1]])
    send = np.concatenate([links[:, 1], links[:, 0]])
    real = (np.arange(k)[None, :] < nb[send][:, None]).ravel()
    e_recv = np.repeat(recv, k)[real]
    e_c = cen[send].reshape(-1, dim)[real]
    e_r = (rad[send] + big_r).ravel()[real]
    # A grown ball that contains one ball or one lens of the receiver's region adds nothing.
    own_c, own_r = cen[e_recv], rad[e_recv]
    implied = np.any(np.linalg.norm(own_c - e_c[:, None], axis=-1) + own_r <= e_r[:, None], 1)
    if k > 1:
        iu, ju = np.triu_indices(k, 1)
        far = _lens_farthest(own_c[:, iu], own_r[:, iu], own_c[:, ju], own_r[:, ju], e_c[:, None])
        implied |= np.any(far <= e_r[:, None], axis=1)
    sel = np.flatnonzero(~implied)
    if sel.size == 0:
        return None
    sel = sel[np.argsort(e_recv[sel], kind="stable")]
    targets, first, cnt = np.unique(e_recv[sel], return_index=True, return_counts=True)
    slot = k + np.arange(sel.size) - np.repeat(first, cnt)
    row = np.repeat(np.arange(len(targets)), cnt)
    new_c = np.concatenate([cen[targets], np.repeat(cen[targets, :1], cnt.max(), axis=1)], 1)
    new_r = np.concatenate([rad[targets], np.repeat(rad[targets, :1], cnt.max(), axis=1)], 1)
    new_c[row, slot], new_r[row, slot] = e_c[sel], e_r[sel]
    smallest = np.argmin(new_r, axis=1)
    point, ok = _feasible_points(new_c, new_r, new_c[np.arange(len(targets)), smallest])
    for bad in np.flatnonzero(~ok):
        if _exact_point(new_c[bad], new_r[bad], point[bad]) is not None:
            ok[bad] = True
            continue
        # Some links contradict the regions: add the grown balls one at a time, smallest
        # first, skipping any that would empty the region (a subset of sound constraints).
        chosen = list(range(k))
        for slot_j in k + np.argsort(new_r[bad, k : k + cnt[bad]]):
            trial = [*chosen, int(slot_j)]
            if _exact_point(new_c[bad, trial], new_r[bad, trial], point[bad]) is not None:
                chosen = trial
        dropped = np.setdiff1d(np.arange(new_r.shape[1]), chosen)
        new_c[bad, dropped], new_r[bad, dropped] = new_c[bad, 0], new_r[bad, 0]
        ok[bad] = len(chosen) > k
    keep = _prune_mask(new_c, new_r)
    out = list(regions)
    for t, i in enumerate(targets):
        if ok[t]:  # else every grown ball contradicts region i: it stays as it was
            out[i] = Region(new_c[t, keep[t]], new_r[t, keep[t]])
    return out
