"""From a keep-mask or an LP answer to certified decisions: restore, prune, round.

:func:`restore_keep` adds deleted links back until the kept graph is connected within the
diameter bound; :func:`prune_keep` then deletes kept links in a given order while that
holds (Part A of Algorithm 1 on the restored graph); :func:`repair_keep` does both and
turns any failing answer of a formulation into a certified incumbent.

:func:`round_lp` turns the answer ``x`` of the LP relaxation into decisions. A threshold
``t`` keeps the links with ``x >= t``; the restored graph is pruned in three orders: by
cost (the plain rule), by ``cost * (1 - x)`` (expensive links the LP barely keeps go
first) and by ``x`` alone (the least supported first). The LP does not say which of these
is best, and measured on the benchmark's teams no one of them wins everywhere (N = 20-200,
five seeds each: the cheapest of the 24 candidates of eight thresholds and three orders
was up to 11.6% cheaper than the cheapest of the plain rule's three, 0.5, 0.25 and 0.75 by
cost), so all are tried and the cheapest is kept. Restoring is the costly step (tens of
milliseconds at N = 200) and depends on the threshold only, so each distinct rounded graph
is restored once.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..decremental import DecrementalEccentricity
from ..graph import hop_distances

__all__ = [
    "BASIC_ROUNDING",
    "ROUNDING_ORDERS",
    "ROUNDING_THRESHOLDS",
    "Rounded",
    "prune_keep",
    "repair_keep",
    "restore_keep",
    "round_lp",
]

#: thresholds of :func:`round_lp`, the plain rule's three first
ROUNDING_THRESHOLDS = (0.5, 0.25, 0.75, 0.1, 0.4, 0.6, 0.9, 0.01)
#: deletion orders of :func:`round_lp`, the plain rule's first
ROUNDING_ORDERS = ("cost", "lp_weighted_cost", "lp_value")
#: the plain rule: thresholds 0.5, 0.25 and 0.75, deletions by cost
BASIC_ROUNDING = ((0.5, 0.25, 0.75), ("cost",))


def repair_keep(
    n: int,
    links: NDArray[np.int64],
    cost: NDArray[np.float64],
    keep: NDArray[np.bool_],
    fixed: NDArray[np.bool_],
    diameter_bound: int,
    max_pairs: int = 256,
    priority: NDArray[np.float64] | None = None,
    deadline: float | None = None,
) -> NDArray[np.bool_] | None:
    """Turn a keep-mask into a feasible one: add links back, then delete greedily.

    :func:`restore_keep`, then :func:`prune_keep` in descending ``priority`` (default: the
    cost). Returns None when the base graph itself violates the bound, or when the
    ``deadline`` (a :func:`time.perf_counter` value) passes before the graph is restored;
    a pruning it stops returns the graph as pruned so far (it meets the bound).

    Examples
    --------
    >>> import numpy as np
    >>> links = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    >>> keep = np.array([True, False, False, False])
    >>> repair_keep(4, links, np.array([1.0, 1, 1, 5]), keep, ~keep & False, 3).tolist()
    [True, True, True, False]
    """
    restored = restore_keep(n, links, cost, keep, fixed, diameter_bound, max_pairs, deadline)
    if restored is None:
        return None
    return prune_keep(n, links, cost, restored, fixed, diameter_bound, priority, deadline)


def restore_keep(
    n: int,
    links: NDArray[np.int64],
    cost: NDArray[np.float64],
    keep: NDArray[np.bool_],
    fixed: NDArray[np.bool_],
    diameter_bound: int,
    max_pairs: int = 256,
    deadline: float | None = None,
) -> NDArray[np.bool_] | None:
    """Add deleted links back until the kept graph is connected within ``diameter_bound``.

    While it is not, the deleted link with the largest shortening of the violating pairs
    (distances capped at ``n``; at most ``max_pairs`` of them, evenly spread) per unit cost
    is added back (all of them, in the rare case that no single one shortens a sampled
    pair). The fixed links are always kept; a bound above ``n - 1`` is read as ``n - 1``.
    Returns a new mask, or None when the base graph violates the bound or the ``deadline``
    passes (checked between additions).

    >>> links = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    >>> start = np.array([True, False, False, False])
    >>> restore_keep(4, links, np.ones(4), start, np.zeros(4, bool), 3).tolist()
    [True, True, True, False]
    >>> restore_keep(4, links, np.ones(4), start, np.zeros(4, bool), 2).tolist()  # all four
    [True, True, True, True]
    """
    # no connected graph is wider than n - 1 (decide() reads larger bounds so too); beyond
    # it, unreachable pairs, counted at distance n, would pass for short ones
    tau = min(int(diameter_bound), max(n - 1, 0))
    keep = keep | fixed
    eps = 1e-6 + 1e-3 * float(np.mean(cost)) if cost.size else 1.0
    # capped distances stay <= n and their pairwise sums <= 2n + 1: int16 when that fits
    # halves the memory traffic of the gain arrays; the values are the same exact integers
    small = np.int16 if 2 * n + 2 <= np.iinfo(np.int16).max else np.int32
    dist, pi, pj = _capped_distances(n, links[keep], tau, small)
    while pi.size:
        if deadline is not None and time.perf_counter() > deadline:
            return None
        cand = np.flatnonzero(~keep)
        if cand.size == 0:
            return None
        si, sj = pi, pj
        if si.size > max_pairs:
            pick = np.linspace(0, si.size - 1, max_pairs).astype(np.int64)
            si, sj = si[pick], sj[pick]
        a, b = links[cand, 0], links[cand, 1]
        di, dj = dist[si], dist[sj]
        via = np.minimum(di[:, a] + dj[:, b], di[:, b] + dj[:, a]) + 1
        gain = np.maximum(dist[si, sj][:, None] - via, 0).sum(axis=0, dtype=np.int64)
        if gain.max() > 0:
            e = int(cand[int(np.argmax(gain / (cost[cand] + eps)))])
            keep[e] = True
            # adding a link only shortens paths: exact update through its two ends, and
            # the violating pairs (still in row-major order) are a subset of the old ones
            u, v = links[e]
            through = np.minimum(dist[:, u, None] + dist[v], dist[:, v, None] + dist[u]) + 1
            np.minimum(dist, through, out=dist)
            still = dist[pi, pj] > tau
            pi, pj = pi[still], pj[still]
            continue
        # no single link shortens a sampled pair (rare): restore them all
        keep[:] = True
        dist, pi, pj = _capped_distances(n, links, tau, small)
    return keep


def prune_keep(
    n: int,
    links: NDArray[np.int64],
    cost: NDArray[np.float64],
    keep: NDArray[np.bool_],
    fixed: NDArray[np.bool_],
    diameter_bound: int,
    priority: NDArray[np.float64] | None = None,
    deadline: float | None = None,
) -> NDArray[np.bool_]:
    """Delete kept, non-fixed links in descending ``priority`` while the bound holds.

    ``keep`` must meet the bound (connected, diameter <= ``diameter_bound``); the answer
    does too. Each deletion is tested exactly on the graph the ones before left
    (:class:`~solvers.decremental.DecrementalEccentricity`); past the ``deadline``
    (checked between blocks of tests) the graph pruned so far is returned.

    >>> links = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    >>> prune_keep(4, links, np.array([1.0, 1, 1, 5]), np.ones(4, bool),
    ...            np.zeros(4, bool), 3).tolist()
    [True, True, True, False]
    """
    keep = keep.copy()
    de = DecrementalEccentricity(n, links[keep])
    order = np.flatnonzero(keep & ~fixed)
    weight = cost if priority is None else priority
    order = order[np.argsort(-weight[order], kind="stable")]
    # deleting in blocks makes the same decisions as one pass (each test sees the graph
    # left by the ones before) and lets the deadline be checked in between
    for start in range(0, order.size, _PRUNE_BLOCK):
        if deadline is not None and time.perf_counter() > deadline:
            break
        block = order[start : start + _PRUNE_BLOCK]
        keep[block[de.try_delete_many(links[block], int(diameter_bound))]] = False
    return keep


# links tested per compiled pruning call between two looks at the clock (about 10 ms of
# work at N = 1000)
_PRUNE_BLOCK = 128


def _capped_distances(
    n: int, kept: NDArray[np.int64], tau: int, dtype: type[np.signedinteger[Any]]
) -> tuple[NDArray[np.signedinteger[Any]], NDArray[np.intp], NDArray[np.intp]]:
    """Hop distances capped at ``n`` and the pairs ``i < j`` beyond ``tau``, row-major."""
    dist = np.minimum(hop_distances(n, kept), n).astype(dtype)
    pi, pj = np.nonzero(np.triu(dist > tau, 1))
    return dist, pi, pj


@dataclass(frozen=True)
class Rounded:
    """The cheapest decision :func:`round_lp` found, and how it was made."""

    keep: NDArray[np.bool_]
    value: float
    threshold: float
    order: str
    candidates: int


def round_lp(
    n: int,
    links: NDArray[np.int64],
    cost: NDArray[np.float64],
    x: NDArray[np.float64],
    fixed: NDArray[np.bool_],
    diameter_bound: int,
    thresholds: tuple[float, ...] = ROUNDING_THRESHOLDS,
    orders: tuple[str, ...] = ROUNDING_ORDERS,
    deadline: float | None = None,
) -> Rounded | None:
    """The cheapest certified decision from rounding ``x`` at each threshold, each order.

    Candidates are made threshold by threshold, each order in turn, and a later one
    replaces the best only when strictly cheaper (ties go to the plain rule, listed
    first). Past the ``deadline`` only the first threshold is tried, and pruned in its
    first order only. None when no candidate could be restored (the base graph violates
    the bound, or the deadline passed first).

    Examples
    --------
    >>> links = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    >>> x = np.array([1.0, 0.6, 0.3, 0.0])
    >>> r = round_lp(4, links, np.array([1.0, 1, 1, 5]), x, np.zeros(4, bool), 3)
    >>> r.keep.tolist(), r.value, r.threshold, r.order
    ([True, True, True, False], 3.0, 0.5, 'cost')
    """
    weights = {
        "cost": cost,
        # ties in the LP orders fall back on the cost
        "lp_weighted_cost": cost * (1.0 - x) + 1e-9 * cost,
        "lp_value": -x + 1e-9 * cost / max(float(cost.max(initial=0.0)), 1e-300),
    }
    best: Rounded | None = None
    seen: set[bytes] = set()
    made = 0
    for k, threshold in enumerate(thresholds):
        if k and _past(deadline):
            break
        rounded = (x >= threshold) | fixed
        if rounded.tobytes() in seen:
            continue
        seen.add(rounded.tobytes())
        restored = restore_keep(n, links, cost, rounded, fixed, diameter_bound, deadline=deadline)
        if restored is None:
            continue
        for j, order in enumerate(orders):
            if j and _past(deadline):
                break
            keep = prune_keep(
                n, links, cost, restored, fixed, diameter_bound, weights[order], deadline
            )
            made += 1
            value = float(cost[keep].sum())
            if best is None or value < best.value:
                best = Rounded(keep, value, float(threshold), order, made)
    if best is not None:
        best = Rounded(best.keep, best.value, best.threshold, best.order, made)
    return best


def _past(deadline: float | None) -> bool:
    return deadline is not None and time.perf_counter() > deadline
