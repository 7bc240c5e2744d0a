"""Compiled kernels of the decremental distances: delete a link, repair the hop matrix.

The kernels work on the *padded neighbour list* of :mod:`solvers._graph_kernels`:
``nbr[i, :deg[i]]`` are the neighbours of node ``i`` (``int32``, row width = the initial
maximum degree). Deleting a link swaps the neighbour with the last one of the row and
shortens ``deg``, so deletions cost O(degree) and no allocation. :func:`delete_link`
relies on ``dist`` being the exact, symmetric hop-distance matrix of the graph stored in
``nbr``/``deg`` (as :func:`~solvers._graph_kernels.all_pairs_hops` builds it), and reuses a
scratch workspace of :data:`WORK_ROWS` rows owned by the caller so that a call allocates
(almost) nothing.

All kernels use ``cache=True``: the compile cost (about 10-20 s on this machine) is paid
once per machine. Without numba they run as plain Python (see
:data:`~solvers._graph_kernels.NUMBA_AVAILABLE`), and ``solvers.decremental`` then picks
its numpy backend.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._decremental_settle import DONE, ONE, STEP, closure, resettle
from ._graph_kernels import UNREACHABLE, njit

__all__ = [
    "WORK_ROWS",
    "delete_link",
    "delete_links",
]


@njit(cache=True)
def _unlink(nbr: Any, deg: Any, a: int, b: int) -> bool:
    """Remove ``b`` from the neighbour row of ``a``; False when absent."""
    d = deg[a]
    for k in range(d):
        if nbr[a, k] == b:
            nbr[a, k] = nbr[a, d - 1]
            nbr[a, d - 1] = b
            deg[a] = d - 1
            return True
    return False


@njit(cache=True)
def _affected_sources(nbr: Any, deg: Any, dist: Any, u: int, v: int, cand: Any) -> tuple[int, int]:
    """Sources whose distances change when link (u, v) (already unlinked) disappears.

    Fills ``cand``: 1 when ``v`` is the far endpoint and ``u`` was its only parent for
    that source, 2 for the mirror case, 0 when no distance from it changes; returns the
    two counts. Reads rows of ``dist`` only (symmetry turns column scans into row scans).
    """
    n = dist.shape[0]
    du = dist[u]
    dv = dist[v]
    # branch-free loops over rows so that they vectorise
    for s in range(n):
        cand[s] = np.int32(dv[s] == du[s] + 1) + 2 * np.int32(du[s] == dv[s] + 1)
    # any other neighbour one hop nearer to s keeps the far endpoint's distance
    for k in range(deg[v]):
        row = dist[nbr[v, k]]
        for s in range(n):
            cand[s] -= np.int32((row[s] == du[s]) & (cand[s] == 1))
    for k in range(deg[u]):
        row = dist[nbr[u, k]]
        for s in range(n):
            cand[s] -= 2 * np.int32((row[s] == dv[s]) & (cand[s] == 2))
    n1 = 0
    n2 = 0
    for s in range(n):
        n1 += cand[s] == 1
        n2 += cand[s] == 2
    return n1, n2


@njit(cache=True)
def _grow(log: Any, need: int) -> Any:
    """Return ``log`` or a copy with room for at least ``need`` columns."""
    if need <= log.shape[1]:
        return log
    bigger = np.empty((3, max(need, 2 * log.shape[1])), dtype=np.int32)
    bigger[:, : log.shape[1]] = log
    return bigger


@njit(cache=True)
def _relink(nbr: Any, deg: Any, u: int, v: int) -> None:
    """Put link (u, v) back at the end of both neighbour rows."""
    nbr[u, deg[u]] = v
    deg[u] += 1
    nbr[v, deg[v]] = u
    deg[v] += 1


@njit(cache=True)
def _is_bridge(
    nbr: Any, deg: Any, du: Any, cand: Any, sources: Any, n_sources: int, n_affected: int
) -> bool:
    """Whether the (unlinked) link was a bridge, given the affected sources of both sides.

    A bridge changes the distance of every pair across it, so both sides together fill
    the component; and then it was a bridge iff no other link joins the two sides.
    """
    size = 0
    for x in range(du.shape[0]):
        if du[x] < UNREACHABLE:
            size += 1
    if n_affected < size:
        return False
    side = cand[sources[0]]
    for i in range(n_sources):
        s = sources[i]
        for k in range(deg[s]):
            c = cand[nbr[s, k]]
            if c != 0 and c != side:
                return False
    return True


@njit(cache=True)
def _cut(dist: Any, ecc: Any, cand: Any) -> None:
    """Disconnect every pair across a deleted bridge (the two sides marked in ``cand``)."""
    side_a = np.flatnonzero(cand == 1)
    side_b = np.flatnonzero(cand == 2)
    for s in side_a:
        ecc[s] = UNREACHABLE
        for x in side_b:
            dist[s, x] = UNREACHABLE
            dist[x, s] = UNREACHABLE
    for x in side_b:
        ecc[x] = UNREACHABLE


# rows of the per-instance workspace passed to delete_link (int32, shape (WORK_ROWS, n))
_MARK, _MEMBERS, _REST, _NEWD, _LISTS, _SOURCES, _CAND = 0, 1, 2, 3, 4, 7, 8
WORK_ROWS = 9


@njit(cache=True)
def _order_sources(sources: Any, count: int, ecc: Any, far_row: Any) -> None:
    """Sort ``sources[:count]`` by decreasing (eccentricity, distance to the far end)."""
    scale = far_row.shape[0] + 1
    if count > 32:
        key = ecc[sources[:count]].astype(np.int64) * scale + far_row[sources[:count]]
        sources[:count] = sources[:count][np.argsort(-key)]
        return
    for i in range(1, count):  # insertion sort: no allocation for the usual few sources
        s = sources[i]
        key = ecc[s] * scale + far_row[s]
        j = i - 1
        while j >= 0 and ecc[sources[j]] * scale + far_row[sources[j]] < key:
            sources[j + 1] = sources[j]
            j -= 1
        sources[j + 1] = s


@njit(cache=True)
def delete_link(
    nbr: Any,
    deg: Any,
    dist: Any,
    ecc: Any,
    work: Any,
    log: Any,
    u: int,
    v: int,
    bound: int,
    strict: bool,
    commit: bool,
) -> int:
    """Delete link (u, v) and repair ``dist``/``ecc`` locally; see ``solvers.decremental``.

    ``strict``: fail (return -1 and leave everything as it was) as soon as a distance
    would exceed ``bound`` or become unreachable. ``commit=False``: only test, never write.
    ``work`` (``WORK_ROWS`` x n) and ``log`` (3 x k) are scratch space reused across calls.
    Returns the diameter of the graph without the link, -1 on failure, -2 when (u, v) is
    not a link.
    """
    n = dist.shape[0]
    diam = 0
    for e in ecc:
        if e > diam:
            diam = e
    if strict and diam > bound:
        return -1
    if not _unlink(nbr, deg, u, v):
        return -2
    _unlink(nbr, deg, v, u)

    cand = work[_CAND]
    n1, n2 = _affected_sources(nbr, deg, dist, u, v, cand)
    # a changed pair (s, x) has s on one side (far endpoint v) and x on the other (far
    # endpoint u), so sweeping the smaller side finds every change; the other side's
    # rows are written through symmetry and never read in this call
    side = 1 if n1 <= n2 else 2
    far = v if side == 1 else u
    sources = work[_SOURCES]
    count = 0
    for s in range(n):
        if cand[s] == side:
            sources[count] = s
            count += 1
    if _is_bridge(nbr, deg, dist[u], cand, sources, count, n1 + n2):
        if not strict and commit:
            _cut(dist, ecc, cand)
            return UNREACHABLE
        _relink(nbr, deg, u, v)
        return -1 if strict else UNREACHABLE
    if strict and count > 1:
        # sources of large eccentricity first: they are the ones that break the bound
        _order_sources(sources, count, ecc, dist[far])
    limit = bound if strict else UNREACHABLE - 1
    mark = work[_MARK]
    mark[:] = -1
    members = work[_MEMBERS]
    rest = work[_REST]
    newd = work[_NEWD]
    lists = work[_LISTS : _LISTS + 3]
    nlog = 0
    ok = True
    base = 0
    for i in range(count):
        s = sources[i]
        base += STEP
        row = dist[s]
        size, nrest = closure(nbr, deg, row, far, mark, base, members, rest, limit, cand, 3 - side)
        if size < 0:
            ok = False
            break
        last = row[members[size - 1]] + 1 if nrest < size else 0
        if nrest > 0:
            settled, far_rest = resettle(nbr, deg, row, mark, base, rest, nrest, newd, lists, limit)
            if settled < nrest:
                if strict:
                    ok = False
                    break
                far_rest = UNREACHABLE
            last = max(last, far_rest)
        if last > diam:
            diam = last
        if not commit:
            continue
        log = _grow(log, nlog + 2 * size + 1)
        for i in range(size):
            x = members[i]
            mx = mark[x] - base
            nd = row[x] + 1 if mx == ONE else (newd[x] if mx == DONE else UNREACHABLE)
            log[0, nlog] = s
            log[1, nlog] = x
            log[2, nlog] = row[x]
            nlog += 1
            row[x] = nd
            dist[x, s] = nd
            if nd > ecc[x]:
                log[0, nlog] = x
                log[1, nlog] = -1
                log[2, nlog] = ecc[x]
                nlog += 1
                ecc[x] = nd
        if last > ecc[s]:
            log[0, nlog] = s
            log[1, nlog] = -1
            log[2, nlog] = ecc[s]
            nlog += 1
            ecc[s] = last

    if ok and commit:
        return diam
    # undo, latest first; the link goes back at the end of both rows
    for i in range(nlog - 1, -1, -1):
        a = log[0, i]
        b = log[1, i]
        if b < 0:
            ecc[a] = log[2, i]
        else:
            dist[a, b] = log[2, i]
            dist[b, a] = log[2, i]
    _relink(nbr, deg, u, v)
    return diam if ok else -1


@njit(cache=True)
def delete_links(
    nbr: Any, deg: Any, dist: Any, ecc: Any, work: Any, log: Any, pairs: Any, bound: int
) -> Any:
    """Strict, committing :func:`delete_link` on each row of ``pairs``; mask of deletions."""
    out = np.zeros(pairs.shape[0], dtype=np.bool_)
    for i in range(pairs.shape[0]):
        out[i] = (
            delete_link(nbr, deg, dist, ecc, work, log, pairs[i, 0], pairs[i, 1], bound, True, True)
            >= 0
        )
    return out
