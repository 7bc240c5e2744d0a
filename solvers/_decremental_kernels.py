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


# marks relative to a per-source base: below base+1 unseen, then
_OUT = 1  # judged: keeps its distance
_IN = 2  # in A, new distance not yet known (grows by 2 or more)
_ONE = 3  # in A, new distance = old + 1 (final)
_DONE = 4  # in A, settled by the BFS
_STEP = 8


@njit(cache=True)
def _closure(
    nbr: Any,
    deg: Any,
    row: Any,
    far: int,
    mark: Any,
    base: int,
    members: Any,
    rest: Any,
    bound: int,
    cand: Any,
    other: int,
) -> tuple[int, int]:
    """Find A (nodes whose distance grows) in level order; flag the ones that grow by one.

    FIFO order finishes a level before its children are judged, so "all parents in A" is
    decided on complete information, and when a node is popped its level is final and its
    children are judged. A node of A grows by exactly one iff it has a same-level
    neighbour outside A or a parent that grows by one (both final at pop time); the
    others go to ``rest`` (level order). Every node of A grows by at least one, so a node
    at level ``bound`` fails the bound at once: returns (-1, 0). Else (|A|, |rest|).
    Only nodes of the other side (``cand == other``) can join A, which spares judging
    the rest: A(s) lies within A(near endpoint), and that set is the other side.
    """
    in_a = base + _IN
    one = base + _ONE
    members[0] = far
    mark[far] = in_a
    size = 1
    head = 0
    nrest = 0
    while head < size:
        x = members[head]
        head += 1
        dx = row[x]
        if dx >= bound:
            return -1, 0
        grows_one = False
        for k in range(deg[x]):
            y = nbr[x, k]
            ry = row[y]
            if ry == dx + 1:
                if mark[y] < base and cand[y] == other:
                    mark[y] = in_a
                    for q in range(deg[y]):
                        z = nbr[y, q]
                        if row[z] == dx and mark[z] < in_a:
                            mark[y] = base + _OUT
                            break
                    if mark[y] == in_a:
                        members[size] = y
                        size += 1
            elif ry == dx:
                if mark[y] < in_a:
                    grows_one = True
            elif ry == dx - 1 and mark[y] == one:
                grows_one = True
        if grows_one:
            mark[x] = one
        else:
            rest[nrest] = x
            nrest += 1
    return size, nrest


@njit(cache=True)
def _resettle(
    nbr: Any,
    deg: Any,
    row: Any,
    mark: Any,
    base: int,
    rest: Any,
    nrest: int,
    newd: Any,
    lists: Any,
    bound: int,
) -> tuple[int, int]:
    """New distances of the nodes of A that grow by 2 or more; (settled, largest).

    Their entries from the fixed part (outside A, or grown by one) can only be d + 2 or
    d + 3, so two level-ordered lists replace a sort; they are merged with the BFS queue
    (``lists[2]``), always settling the smallest tentative distance, and the sweep stops
    before anything beyond ``bound``. Settled nodes get mark ``base + _DONE``.
    """
    in_a = base + _IN
    one = base + _ONE
    done = base + _DONE
    n1 = 0
    n2 = 0
    for i in range(nrest):
        x = rest[i]
        best = UNREACHABLE
        for k in range(deg[x]):
            z = nbr[x, k]
            mz = mark[z]
            if mz < in_a:
                cand = row[z] + 1
            elif mz == one:
                cand = row[z] + 2
            else:
                continue
            if cand < best:
                best = cand
        newd[x] = best
        if best == row[x] + 2:
            lists[0, n1] = x
            n1 += 1
        elif best == row[x] + 3:
            lists[1, n2] = x
            n2 += 1
    i1 = 0
    i2 = 0
    qh = 0
    qt = 0
    settled = 0
    last = 0
    while True:
        while i1 < n1 and mark[lists[0, i1]] == done:
            i1 += 1
        while i2 < n2 and mark[lists[1, i2]] == done:
            i2 += 1
        while qh < qt and mark[lists[2, qh]] == done:
            qh += 1
        x = -1
        d = UNREACHABLE
        if i1 < n1:
            x = lists[0, i1]
            d = newd[x]
        if i2 < n2 and newd[lists[1, i2]] < d:
            x = lists[1, i2]
            d = newd[x]
        if qh < qt and newd[lists[2, qh]] < d:
            x = lists[2, qh]
            d = newd[x]
        if d >= UNREACHABLE or d > bound:
            break
        mark[x] = done
        settled += 1
        last = d
        for k in range(deg[x]):
            z = nbr[x, k]
            if mark[z] == in_a and newd[z] > d + 1:
                newd[z] = d + 1
                lists[2, qt] = z
                qt += 1
    return settled, last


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
        base += _STEP
        row = dist[s]
        size, nrest = _closure(nbr, deg, row, far, mark, base, members, rest, limit, cand, 3 - side)
        if size < 0:
            ok = False
            break
        last = row[members[size - 1]] + 1 if nrest < size else 0
        if nrest > 0:
            settled, far_rest = _resettle(
                nbr, deg, row, mark, base, rest, nrest, newd, lists, limit
            )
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
            nd = row[x] + 1 if mx == _ONE else (newd[x] if mx == _DONE else UNREACHABLE)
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
