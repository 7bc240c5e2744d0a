"""Compiled kernels of the decremental distances: settle one source's affected nodes.

After a link is deleted, :func:`~solvers._decremental_kernels.delete_link` repairs the
distances from each affected source in two steps kept here: :func:`closure` collects the
set ``A`` of nodes whose distance from the source grows (a node joins when every neighbour
one hop nearer is in ``A``), and :func:`resettle` runs the bounded BFS that gives the
members of ``A`` their new distances. Marks are relative to a per-source ``base`` so that
one mark row serves every source without clearing. Same conventions as
:mod:`solvers._decremental_kernels` (padded neighbour rows, ``int32``, ``cache=True``).
"""

from __future__ import annotations

from typing import Any

from ._graph_kernels import UNREACHABLE, njit

__all__ = ["DONE", "ONE", "STEP", "closure", "resettle"]


# marks relative to a per-source base: below base+1 unseen, then
_OUT = 1  # judged: keeps its distance
_IN = 2  # in A, new distance not yet known (grows by 2 or more)
ONE = 3  # in A, new distance = old + 1 (final)
DONE = 4  # in A, settled by the BFS
STEP = 8


@njit(cache=True)
def closure(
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
    one = base + ONE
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
def resettle(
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
    before anything beyond ``bound``. Settled nodes get mark ``base + DONE``.
    """
    in_a = base + _IN
    one = base + ONE
    done = base + DONE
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
