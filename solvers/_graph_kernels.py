"""Compiled kernels of the graph layer: all-pairs hop matrix and bridges.

:func:`all_pairs_hops` works on a *padded neighbour list*: ``nbr[i, :deg[i]]`` are the
neighbours of node ``i`` (``int32``, row width = the maximum degree), the layout that
``solvers.graph.neighbour_rows`` builds and that :mod:`solvers._decremental_kernels` keeps
mutating. :func:`bridge_mask` works on a CSR arc list carrying the link id of every arc.

All kernels use ``cache=True``: the compile cost (a second or two on this machine) is paid
once per machine, later processes load them in well under a second. When numba is not
importable the functions run as plain Python (correct, slow); :data:`NUMBA_AVAILABLE`
tells which, and then ``solvers.graph`` builds hop matrices with scipy, while
``solvers.decremental``, the scores (``solvers.scores``) and the cut shrinking
(``solvers.methods.cut_shrinking``) take their numpy twins, which the tests compare with
the kernels. :func:`njit` is the decorator of every kernel module of :mod:`solvers`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = [
    "NUMBA_AVAILABLE",
    "UNREACHABLE",
    "all_pairs_hops",
    "bridge_mask",
    "njit",
]

UNREACHABLE = int(np.iinfo(np.int32).max // 4)
"""Hop distance of a disconnected pair; small enough that ``UNREACHABLE + n`` fits int32."""

_numba: Any
try:
    import numba as _numba
except ImportError:  # pragma: no cover - numba is a declared dependency
    _numba = None

NUMBA_AVAILABLE = _numba is not None


def njit(*args: Any, **kwargs: Any) -> Any:
    """``numba.njit``, or a stand-in returning the Python function when numba is absent."""
    if _numba is not None:
        return _numba.njit(*args, **kwargs)
    if args and callable(args[0]):
        return args[0]

    def wrap(func: Callable[..., Any]) -> Callable[..., Any]:
        return func

    return wrap


# lowest set bit -> bit index: multiplying an isolated bit by a de Bruijn sequence puts a
# distinct 6-bit pattern in the top bits; the table inverts that map
_DEBRUIJN_INT = 0x03F79D71B4CB0A89
_DEBRUIJN = np.uint64(_DEBRUIJN_INT)
_DEBRUIJN_INDEX = np.zeros(64, dtype=np.int64)
for _bit in range(64):
    _DEBRUIJN_INDEX[((_DEBRUIJN_INT << _bit) & (2**64 - 1)) >> 58] = _bit


@njit(cache=True)
def all_pairs_hops(nbr: Any, deg: Any) -> Any:
    """Hop matrix by bit-parallel BFS: 64 sources advance together, one bit each.

    A level costs one OR over every link per batch of 64 sources, so the whole matrix
    takes about ``(n / 64) * diameter * 2m`` word operations plus one write per pair.
    """
    n = deg.shape[0]
    dist = np.full((n, n), UNREACHABLE, dtype=np.int32)
    seen = np.zeros(n, dtype=np.uint64)
    front = np.zeros(n, dtype=np.uint64)
    nxt = np.zeros(n, dtype=np.uint64)
    one = np.uint64(1)
    for b0 in range(0, n, 64):
        width = min(64, n - b0)
        seen[:] = 0
        front[:] = 0
        for j in range(width):
            bit = one << np.uint64(j)
            seen[b0 + j] = bit
            front[b0 + j] = bit
            dist[b0 + j, b0 + j] = 0
        level = 0
        while True:
            level += 1
            grew = np.uint64(0)
            for x in range(n):
                acc = np.uint64(0)
                for k in range(deg[x]):
                    acc |= front[nbr[x, k]]
                acc &= ~seen[x]
                nxt[x] = acc
                grew |= acc
            if grew == 0:
                break
            for x in range(n):
                w = nxt[x]
                seen[x] |= w
                row = dist[x]  # symmetric: row x, columns of this batch
                while w != 0:
                    low = w & (~w + one)
                    j = _DEBRUIJN_INDEX[(low * _DEBRUIJN) >> np.uint64(58)]
                    row[b0 + j] = level
                    w ^= low
            front, nxt = nxt, front
    return dist


@njit(cache=True)
def bridge_mask(indptr: Any, indices: Any, edge_id: Any, m: int) -> Any:
    """Tarjan's low-link bridge test with an explicit stack (CSR with per-arc link ids)."""
    n = indptr.shape[0] - 1
    tin = np.full(n, -1, dtype=np.int64)
    low = np.zeros(n, dtype=np.int64)
    cursor = np.zeros(n, dtype=np.int64)
    parent_link = np.full(n, -1, dtype=np.int64)
    stack = np.empty(n, dtype=np.int64)
    out = np.zeros(m, dtype=np.bool_)
    timer = 0
    for root in range(n):
        if tin[root] != -1:
            continue
        tin[root] = timer
        low[root] = timer
        timer += 1
        cursor[root] = indptr[root]
        stack[0] = root
        sp = 1
        while sp > 0:
            x = stack[sp - 1]
            if cursor[x] < indptr[x + 1]:
                k = cursor[x]
                cursor[x] += 1
                # skipping by link id (not by parent node) keeps the test right for any input
                if edge_id[k] == parent_link[x]:
                    continue
                y = indices[k]
                if tin[y] == -1:
                    tin[y] = timer
                    low[y] = timer
                    timer += 1
                    parent_link[y] = edge_id[k]
                    cursor[y] = indptr[y]
                    stack[sp] = y
                    sp += 1
                elif tin[y] < low[x]:
                    low[x] = tin[y]
            else:
                sp -= 1
                if sp > 0:
                    p = stack[sp - 1]
                    if low[x] < low[p]:
                        low[p] = low[x]
                    if low[x] > tin[p]:
                        out[parent_link[x]] = True
    return out
