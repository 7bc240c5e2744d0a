"""The hop-indexed (layered) formulation of the decision: the model and its size.

For a source ``s``, ``y[s, v, k]`` (``k = 0 .. tau_D``) says that ``v`` lies within ``k`` hops
of ``s`` in the kept graph, and the arc variable ``f[s, u->v, k]`` says that ``v`` is reached
at layer ``k`` through the kept link ``{u, v}`` from a node ``u`` reached before::

    y[s, s, 0] = 1,  y[s, v, 0] = 0 (v != s),  y[s, v, tau_D] = 1 for every v,  f >= 0,
    cumulative:  y[s, v, k] <= y[s, v, k-1] + sum_u f[s, u->v, k],
                 f[s, u->v, k] <= y[s, u, k-1],
    strict:      y[s, v, k]  = y[s, v, k-1] + sum_u f[s, u->v, k],
                 f[s, u->v, k] <= y[s, u, k-1] - y[s, u, k-2]   (u's arrival at layer k-1),
    plain:       f[s, u->v, k] <= x_e                          for every k,
    aggregated:  sum_k (f[s, u->v, k] + f[s, v->u, k]) <= x_e    per source and link.

"strict" (the default) is the exact-layer version: ``y`` is the cumulative arrival, every
node arrives once in total, and an arc leaves ``u`` only at the layer after ``u`` arrives.

Why continuous ``y`` and ``f`` are exact once ``x`` is binary (all four variants):

* *Soundness.* Take any feasible point and show by induction on ``k`` that ``y[s, v, k] > 0``
  implies ``d(s, v) <= k`` in the kept graph. For ``k = 0`` only ``y[s, s, 0]`` is positive.
  If ``y[s, v, k] > 0`` then ``y[s, v, k-1] > 0`` (done by induction) or some
  ``f[s, u->v, k] > 0``; then ``x_e > 0`` (in the aggregated rows too, as ``f >= 0``), so
  ``x_e = 1`` and the link is kept, and ``y[s, u, k-1] > 0`` (in strict mode
  ``y[s, u, k-1] > y[s, u, k-2]``, so again ``y[s, u, k-1] > 0``) gives ``d(s, u) <= k - 1``,
  hence ``d(s, v) <= k``. With ``y[s, v, tau_D] = 1`` every node is within ``tau_D`` hops.
* *Completeness.* If the kept graph has eccentricity ``<= tau_D`` at ``s``, fix a BFS tree
  of it rooted at ``s`` with parent ``p(v)``; set ``y[s, v, k] = [d(s, v) <= k]`` and
  ``f[s, p(v)->v, d(s, v)] = 1``, every other ``f = 0``. The reach rows hold with equality
  (for ``k = d(s, v)`` the tree arc supplies the 1, for larger ``k`` the previous layer
  does), ``p(v)`` arrives exactly at layer ``d(s, v) - 1`` (both support rows hold), and a
  link carries at most one tree arc (only the child end has it as its parent link), so
  even the aggregated row holds.

The same certificate justifies the pruning: kept-graph distances are at least the base
graph's ``d0``, so ``y[s, v, k] = 0`` for ``k < d0(s, v)``, ``f[s, u->v, k]`` exists only for
``v != s`` and ``k >= max(d0(s, u) + 1, d0(s, v))`` (strict: ``k = 1`` when ``u = s``), and
``y[s, s, k] = 1``, ``y[s, v, tau_D] = 1`` are constants. No bounds are put on ``y`` and
no upper bound on ``f``: ``f <= x_e <= 1`` already (the aggregated rows also imply the plain
ones), strict rows force ``0 <= y <= 1``, and in cumulative mode clipping ``y`` to
``[0, 1]`` keeps every row satisfied. So the box ``[0, 1]`` on ``(y, f)`` changes no optimum,
which the relaxation's Lagrangian bound relies on, and the interior-point systems stay small.

Each node needs one unit of arrival over all layers, so summing the aggregated rows gives
``sum_e x_e >= n - 1`` for every source: that is why the aggregated LP bound is so much
stronger than the plain one. The source-generation loop that solves the model exactly is
in :mod:`solvers.methods.layered_solve`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidProblemError
from ..graph import hop_distances
from ..parameters import budget_slack

__all__ = ["LayeredModel", "build_layered", "source_sizes"]

OBJECTIVES = ("cost", "keep_most")


@dataclass
class LayeredModel:
    """A built layered model: the CVXPY problem and the matrices behind it.

    The problem is ``min c_x . x`` subject to ``a_x x + a_w w (== or <=) b``, equalities on
    the first ``n_eq`` rows (the constraint ``equalities``, None when ``n_eq == 0``) and
    inequalities on the others (``rows``), the optional ``sum(x) == n - 1``
    (``tree_row``), ``x`` in ``[x_lo, 1]`` and ``w = (y, f)`` with ``f >= 0``. ``c_x`` is
    ``cost`` for objective "cost" and ``-1`` for "keep_most" (minus the kept links).
    """

    n: int
    problem: Any
    x: Any
    w: Any
    equalities: Any | None
    rows: Any
    tree_row: Any | None
    a_x: sp.csr_array
    a_w: sp.csr_array
    b: NDArray[np.float64]
    n_eq: int
    c_x: NDArray[np.float64]
    x_lo: NDArray[np.float64]
    sources: NDArray[np.int64]
    n_y: int
    n_f: int


def build_layered(
    n: int,
    links: ArrayLike,
    cost: ArrayLike,
    diameter_bound: int,
    sources: ArrayLike,
    fixed: ArrayLike,
    budget_limit: float,
    objective: str = "cost",
    tree: bool = False,
    aggregated: bool = True,
    integer: bool = True,
    strict: bool = True,
) -> LayeredModel:
    """Build the layered model for the given sources, vectorised with sparse matrices.

    Parameters
    ----------
    n : int
        Number of nodes (>= 2).
    links : array_like of int, shape (m, 2)
        Base links; ``x`` is indexed like them.
    cost : array_like of float, shape (m,)
        Estimated cost of each link.
    diameter_bound : int
        tau_D; every source must have base eccentricity ``<= tau_D``.
    sources : array_like of int
        Nodes whose eccentricity the model bounds.
    fixed : array_like of bool, shape (m,)
        Links forced to be kept (``x = 1``).
    budget_limit : float
        ``budget - budget_margin``; no row when infinite.
    objective : {"cost", "keep_most"}
        Minimise the kept cost, or maximise the number of kept links.
    tree : bool
        Require exactly ``n - 1`` kept links.
    aggregated : bool
        Use the aggregated linking rows (stronger) instead of the plain ones.
    integer : bool
        Binary ``x`` (MILP) or ``x`` in ``[0, 1]`` (LP relaxation).
    strict : bool
        Exact layers (stronger): the reach rows are equalities, so ``y[s, v, k] -
        y[s, v, k-1]`` is the arrival at ``v`` at layer ``k``, and an arc leaves ``u`` only
        at the layer after ``u``'s arrival. False gives the cumulative rows of the
        module docstring.

    Returns
    -------
    LayeredModel

    Examples
    --------
    >>> import numpy as np
    >>> links = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    >>> model = build_layered(4, links, np.ones(4), 3, [0, 2], np.zeros(4, bool), np.inf)
    >>> _ = model.problem.solve(solver="HIGHS", threads=1, output_flag=False)
    >>> round(float(model.problem.value), 6), int(model.x.value.round().sum())
    (3.0, 3)
    """
    import cvxpy as cp

    if objective not in OBJECTIVES:
        raise InvalidProblemError("objective", f"expected one of {OBJECTIVES}, got {objective!r}")
    lk = np.asarray(links, dtype=np.int64).reshape(-1, 2)
    m, tau = lk.shape[0], int(diameter_bound)
    src = np.unique(np.asarray(sources, dtype=np.int64))
    dist = hop_distances(n, lk, src).astype(np.int64)
    if n < 2 or m == 0 or src.size == 0:
        raise InvalidProblemError("links", "the layered model needs n >= 2, links and sources")
    if dist.max() > tau:
        raise InvalidProblemError(
            "diameter_bound", f"a source is farther than diameter_bound {tau} in the base graph"
        )
    n_src = src.size
    outer = np.ones((n_src, n), dtype=bool)
    outer[np.arange(n_src), src] = False
    layer = np.arange(tau + 1)
    reached = outer[:, :, None] & (layer >= dist[:, :, None])  # k >= d0(s, v), v != s
    # y variables: v != s and d0 <= k <= tau - 1; the rest are constants 0 or 1
    y_var = reached & (layer < tau)
    n_y = int(y_var.sum())
    y_id = np.full(y_var.shape, -1, dtype=np.int64)
    y_id[y_var] = np.arange(n_y)
    # arcs u -> v in both orientations of every link
    tails = np.concatenate([lk[:, 0], lk[:, 1]])
    heads = np.concatenate([lk[:, 1], lk[:, 0]])
    arc_link = np.concatenate([np.arange(m), np.arange(m)])
    k_min = np.maximum(dist[:, tails] + 1, dist[:, heads])
    f_var = outer[:, heads][:, :, None] & (layer[1:] >= k_min[:, :, None])
    if strict:
        # the source is reached at layer 0 only, so its arcs serve layer 1 only
        f_var[:, :, 1:] &= outer[:, tails][:, :, None]
    fs, fa, fk = np.nonzero(f_var)
    fk = fk + 1
    n_f = fs.size
    f_col = n_y + np.arange(n_f)
    # reach rows, one per (s, v, k) with v != s and k >= d0(s, v) (so k >= 1)
    rs, rv, rk = np.nonzero(reached)
    n_r = rs.size
    r_id = np.full(reached.shape, -1, dtype=np.int64)
    r_id[reached] = np.arange(n_r)
    y_now, y_prev = y_id[rs, rv, rk], y_id[rs, rv, rk - 1]
    rows_w = [np.arange(n_r)[y_now >= 0], np.arange(n_r)[y_prev >= 0], r_id[fs, heads[fa], fk]]
    cols_w = [y_now[y_now >= 0], y_prev[y_prev >= 0], f_col]
    vals_w = [np.ones(rows_w[0].size), -np.ones(rows_w[1].size), -np.ones(n_f)]
    b_parts = [np.where(rk == tau, -1.0, 0.0)]
    # support rows f[s, u->v, k] <= y[s, u, k-1] (a constant 1 when u = s), and in strict
    # mode <= y[s, u, k-1] - y[s, u, k-2], the arrival at u at layer k - 1
    sup = outer[fs, tails[fa]]
    su, tu, ku = fs[sup], tails[fa[sup]], fk[sup]
    n_sup = su.size
    sup_rows = n_r + np.arange(n_sup)
    rows_w += [sup_rows, sup_rows]
    cols_w += [f_col[sup], y_id[su, tu, ku - 1]]
    vals_w += [np.ones(n_sup), -np.ones(n_sup)]
    if strict:
        before = np.where(ku >= 2, y_id[su, tu, np.maximum(ku - 2, 0)], -1)
        rows_w.append(sup_rows[before >= 0])
        cols_w.append(before[before >= 0])
        vals_w.append(np.ones(int((before >= 0).sum())))
    b_parts.append(np.zeros(n_sup))
    start = n_r + n_sup
    # linking rows with x
    if aggregated:
        keys, group = np.unique(fs * m + arc_link[fa], return_inverse=True)
        x_cols = keys % m
    else:
        group, x_cols = np.arange(n_f), arc_link[fa]
    n_link = x_cols.size
    rows_w.append(start + group)
    cols_w.append(f_col)
    vals_w.append(np.ones(n_f))
    rows_x, cols_x = [start + np.arange(n_link)], [x_cols]
    vals_x = [-np.ones(n_link)]
    b_parts.append(np.zeros(n_link))
    n_rows = start + n_link
    cost_arr = np.asarray(cost, dtype=np.float64)
    if math.isfinite(budget_limit):
        rows_x.append(np.full(m, n_rows))
        cols_x.append(np.arange(m))
        vals_x.append(cost_arr)
        # the rounding slack decide() allows (a graph it calls within budget is feasible here)
        b_parts.append(np.array([float(budget_limit) + budget_slack(cost_arr)]))
        n_rows += 1
    shape_w, shape_x = (n_rows, n_y + n_f), (n_rows, m)
    a_w = sp.csr_array(
        (np.concatenate(vals_w), (np.concatenate(rows_w), np.concatenate(cols_w))), shape=shape_w
    )
    a_x = sp.csr_array(
        (np.concatenate(vals_x), (np.concatenate(rows_x), np.concatenate(cols_x))), shape=shape_x
    )
    b = np.concatenate(b_parts)
    x_lo = np.asarray(fixed, dtype=bool).astype(np.float64)
    x = cp.Variable(m, integer=integer, bounds=[x_lo, np.ones(m)])
    # no bounds on y and no upper bound on f: implied or harmless (module docstring)
    w_lo = np.concatenate([np.full(n_y, -np.inf), np.zeros(n_f)])
    w = cp.Variable(n_y + n_f, bounds=[w_lo, np.full(n_y + n_f, np.inf)])
    # strict mode: the reach rows (the first n_r) are equalities, y[k] - y[k-1] = arrivals
    n_eq = n_r if strict else 0
    equalities = a_w[:n_eq] @ w == b[:n_eq] if n_eq else None
    rows = a_x[n_eq:] @ x + a_w[n_eq:] @ w <= b[n_eq:]
    constraints = [rows] if equalities is None else [equalities, rows]
    tree_row = None
    if tree:
        tree_row = cp.sum(x) == n - 1
        constraints.append(tree_row)
    c_x = cost_arr.copy() if objective == "cost" else -np.ones(m)
    problem = cp.Problem(cp.Minimize(c_x @ x), constraints)
    return LayeredModel(
        n, problem, x, w, equalities, rows, tree_row, a_x, a_w, b, n_eq, c_x, x_lo, src, n_y, n_f
    )


def source_sizes(
    links: NDArray[np.int64], diameter_bound: int, dist: NDArray[np.integer], strict: bool = True
) -> NDArray[np.int64]:
    """Number of (y, f) variables :func:`build_layered` makes for each row of ``dist``.

    ``dist`` holds the base-graph hop distances from the sources (one row per source), so
    the size of a model can be known before it is built.

    Examples
    --------
    >>> links = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    >>> source_sizes(links, 3, hop_distances(4, links, [0])).tolist()
    [13]
    """
    tau = int(diameter_bound)
    # a distance beyond tau gives no variable either way, so clipping to tau + 1 changes no
    # count and lets the (sources x arcs) arrays be int16: less memory traffic at large N
    small = np.int16 if tau + 2 <= np.iinfo(np.int16).max else np.int32
    d = np.minimum(np.asarray(dist), tau + 1).astype(small)
    tails = np.concatenate([links[:, 0], links[:, 1]])
    heads = np.concatenate([links[:, 1], links[:, 0]])
    out = np.zeros(d.shape[0], dtype=np.int64)
    step = max(1, _SIZE_CELLS // max(tails.size, 1))  # rows per block, a few MB at most
    for lo in range(0, d.shape[0], step):
        block = d[lo : lo + step]
        is_src = block == 0
        n_y = np.where(is_src, 0, np.maximum(tau - block, 0)).sum(axis=1, dtype=np.int64)
        k_min = np.maximum(block[:, tails] + 1, block[:, heads])
        layers = np.maximum(tau + 1 - k_min, 0).astype(small)
        if strict:
            layers = np.where(is_src[:, tails], np.minimum(layers, 1), layers)
        n_f = np.where(is_src[:, heads], 0, layers).sum(axis=1, dtype=np.int64)
        out[lo : lo + step] = n_y + n_f
    return out


# cells of a (sources x arcs) block in source_sizes
_SIZE_CELLS = 1 << 20
