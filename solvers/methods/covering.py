"""The covering formulation of the exact decision, solved by row generation.

Model. A binary ``x_e`` per base link (1 = keep) and, to state connectivity strongly, a
continuous ``y_a`` per arc (both orientations of every link) with ``y_uv + y_vu <= x_e``: a
fractional arborescence rooted at node 0, held by the directed cuts ``y(in(U)) >= 1`` for
every node set ``U`` without the root. These cuts describe the dominant of the arborescence
polytope (Edmonds), so the connectivity part of the relaxation is as tight as the minimum
spanning tree, where the undirected cuts ``x(delta(U)) >= 1`` lose up to a factor 2. The
diameter bound is the covering family ``x(S) >= 1`` over every link set ``S`` whose removal
from the base graph leaves some pair more than ``tau_D`` hops apart. Besides: fixed links
(presolve), the budget row when finite, ``sum x = n - 1`` in tree mode (``>=`` otherwise,
valid for every connected graph) and, once an incumbent exists, ``objective <= incumbent``.

Both families are exponential, so rows are generated (:mod:`solvers.methods.covering_cuts`
finds them). First the directed cuts of the components Kruskal's algorithm forms, so the
first relaxation already reaches the MST cost. LP phase: solve the relaxation, separate
directed cuts exactly by a maximum flow from the root to every node, and diameter cuts from
the graphs of links with ``x >= theta``. MIP phase: solve the MIP, certify its solution by
BFS, shrink the deleted links to minimal separating sets for the farthest violated pairs,
repeat until a solution certifies or the incumbent meets the bound.

Every generated row holds at every feasible decision (proof in
:mod:`~solvers.methods.covering_cuts`). So every round's model is a relaxation of the true
problem: its optimum and dual bound are lower bounds on every feasible decision, and a
certified optimal solution of it is optimal for the true problem (within the relative gap).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_array

from ..decision import Limit, Status
from ..graph import eccentricities, hop_distances, link_arcs
from ..parameters import budget_slack
from .base import base_graph_too_wide
from .covering_cuts import (
    _EPS,
    Int,
    Mask,
    _diameter_cuts,
    _directed_cuts,
    _Instance,
    _kruskal_cuts,
    _Rows,
    repair,
)
from .mip import FormulationResult, certify, highs_tolerance, solve_highs

__all__ = ["solve_covering"]

_THETAS = (0.5, _EPS)  # thresholds of the LP phase's rounded graphs
_LOOSE_GAP = 0.05  # MIP rounds before the first certified solution only feed separation
_LP_ROUNDS = 50


def _problem(
    inst: _Instance,
    rows: _Rows,
    weight: NDArray[np.float64],
    budget_rhs: float | None,
    tree: bool,
    integer: bool,
    upper: float | None,
) -> tuple[Any, Any, Any]:
    """The current model as a CVXPY problem, with its x (free links) and y (arcs)."""
    import cvxpy as cp

    k, m = inst.free.size, len(inst.links)
    x = cp.Variable(k, boolean=integer)
    y = cp.Variable(2 * m, nonneg=True)
    select = csr_array((np.ones(k), (inst.free, np.arange(k))), shape=(m, k))
    cons = [y[:m] + y[m:] <= select @ x + inst.fixed.astype(np.float64)]
    if not integer:
        cons += [x >= 0, x <= 1]
    if rows.entries:
        ax, ay = rows.matrices()
        cons.append(ax @ x + ay @ y >= 1)
    if budget_rhs is not None:
        cons.append(inst.cost[inst.free] @ x <= budget_rhs)
    target = inst.n - 1 - int(inst.fixed.sum())
    cons.append(cp.sum(x) == target if tree else cp.sum(x) >= target)
    if upper is not None:
        cons.append(weight @ x <= upper)
    return cp.Problem(cp.Minimize(weight @ x), cons), x, y


def solve_covering(
    n: int,
    links: Int,
    cost: NDArray[np.float64],
    diameter_bound: int,
    fixed: Mask,
    budget_limit: float,
    objective: str = "cost",
    tree: bool = False,
    time_limit: float = 10.0,
    mip_rel_gap: float = 1e-6,
    incumbent: Mask | None = None,
) -> FormulationResult:
    """Exact decision by row generation on the covering model, certified by BFS.

    Parameters
    ----------
    n, links, cost
        Nodes, base links (m, 2) and their estimated costs.
    diameter_bound : int
        tau_D.
    fixed : ndarray of bool, shape (m,)
        Links every optimum keeps (presolve, e.g. :func:`~solvers.methods.mip.fixed_links`).
    budget_limit : float
        ``budget - budget_margin`` (``inf``: no budget row).
    objective : {"cost", "keep_most"}
        Minimise the kept cost, or the number of deleted links.
    tree : bool
        Exactly ``n - 1`` kept links.
    time_limit, mip_rel_gap : float
        Wall-clock limit over all rounds, and the relative gap that proves optimality.
    incumbent : ndarray of bool, shape (m,), optional
        A known decision (e.g. the optimal tree); taken as the first incumbent if it
        certifies, so that every model carries its cut-off from the start.

    Returns
    -------
    FormulationResult
        ``keep`` certified (or None); ``objective``/``bound`` in the units of
        ``objective`` (kept cost, or deleted links); ``extra`` counts rounds and rows.

    Examples
    --------
    >>> links = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]])
    >>> cost = np.array([1.0, 1.0, 1.0, 1.0, 3.0])
    >>> r = solve_covering(4, links, cost, 2, np.zeros(5, bool), math.inf)
    >>> r.status.value, r.objective, r.keep.tolist()
    ('OPTIMAL', 4.0, [True, True, True, True, False])
    """
    search = _Search(n, links, cost, int(diameter_bound), fixed, budget_limit, objective, tree)
    search.deadline = search.t0 + float(time_limit)
    search.gap = float(mip_rel_gap)
    base_diameter = int(eccentricities(hop_distances(n, links)).max()) if n else 0
    if base_diameter > diameter_bound:
        search.status = Status.INFEASIBLE
        search.message = base_graph_too_wide(base_diameter, diameter_bound)
    elif search.inst.free.size == 0 or n < 2:
        search.offer(np.ones(len(links), dtype=bool))
        search.bound = search.best_value
        if search.best is None:
            search.infeasible()
    else:
        search.offer(incumbent)
        search.lp_phase()
        if search.status is not Status.INFEASIBLE:
            search.mip_phase()
    return search.result()


class _Search:
    """State of the row generation: rows, incumbent, best bound, timings."""

    def __init__(
        self,
        n: int,
        links: Int,
        cost: NDArray[np.float64],
        bound: int,
        fixed: Mask,
        budget_limit: float,
        objective: str,
        tree: bool,
    ) -> None:
        self.t0 = time.perf_counter()
        self.deadline, self.gap = math.inf, 0.0
        m = len(links)
        free = np.flatnonzero(~fixed)
        column = np.full(m, -1, dtype=np.int64)
        column[free] = np.arange(free.size)
        self.inst = _Instance(n, links, cost, bound, fixed, free, column, link_arcs(n, links))
        self.rows = _Rows(free.size, 2 * m)
        self.objective, self.tree, self.budget_limit = objective, tree, budget_limit
        fixed_cost = float(cost[fixed].sum())
        if objective == "cost":
            self.weight, self.base = cost[free], fixed_cost
        else:  # minimise the deletions k - sum(x) through -sum(x)
            self.weight, self.base = -np.ones(free.size), float(free.size)
        # with the rounding slack decide() allows: a graph it calls within budget is feasible
        rhs = budget_limit + budget_slack(cost) - fixed_cost
        self.budget_rhs = rhs if math.isfinite(budget_limit) else None
        self.build_s = self.solve_s = 0.0
        self.lp_rounds = self.mip_rounds = 0
        self.bound: float | None = None
        self.status, self.limit, self.message = Status.NO_SOLUTION_FOUND, Limit.NONE, ""
        self.best: Mask | None = None
        self.best_value = math.inf

    def value(self, keep: Mask) -> float:
        if self.objective == "cost":
            return float(self.inst.cost[keep].sum())
        return float((~keep).sum())

    def tolerance(self) -> float:
        """How much a better solution must beat the incumbent by to matter."""
        if self.objective == "cost":
            # above HiGHS's tolerances (costs come in units of the largest link cost), or
            # the cut-off row would hand the incumbent back as a "better" solution
            return highs_tolerance(self.gap, self.best_value)
        return 1.0 - _EPS  # deletions are integers

    def raise_bound(self, bound: float) -> None:
        if self.objective != "cost":
            bound = float(math.ceil(bound - _EPS))
        # under the cut-off row a bound speaks of better solutions only; none is below best
        bound = min(bound, self.best_value)
        self.bound = bound if self.bound is None else max(self.bound, bound)

    def cut_off_proven(self) -> None:
        """No solution under the cut-off row: none beats the incumbent by the tolerance."""
        if self.objective == "cost":
            self.raise_bound(self.best_value - self.tolerance())
        else:  # deletions are integers and the row excluded every count below the incumbent's
            self.raise_bound(self.best_value)

    def closed(self) -> bool:
        if self.best is None or self.bound is None:
            return False
        return self.best_value - self.bound <= self.tolerance() * (1 + 1e-9) + 1e-12

    def offer(self, keep: Mask | None) -> None:
        """Take ``keep`` as incumbent if it certifies and beats the current one."""
        inst = self.inst
        if keep is None or (self.tree and int(keep.sum()) != inst.n - 1):
            return
        cert = certify(inst.n, inst.links, keep, inst.cost, self.budget_limit)
        if cert.ok(inst.bound) and self.value(keep) < self.best_value:
            self.best, self.best_value = keep, self.value(keep)

    def infeasible(self) -> None:
        self.status = Status.INFEASIBLE
        what = "spanning tree" if self.tree else "kept graph"
        budget = ""
        if self.budget_rhs is not None:
            budget = " within the budget"  # its value is the caller's to state, in its units
        self.message = f"no {what} meets diameter_bound {self.inst.bound}{budget}"
        if budget:
            self.message += "; the budget is below the cheapest graph meeting the bound"

    def _solve(self, integer: bool, gap: float) -> tuple[Any, Any, Any, Any]:
        t = time.perf_counter()
        upper = None
        if self.best is not None:
            upper = self.best_value - self.base - self.tolerance()
        prob, x, y = _problem(
            self.inst, self.rows, self.weight, self.budget_rhs, self.tree, integer, upper
        )
        built = time.perf_counter() - t
        exact = []  # rows the certificate checks exactly: the budget and the cut-off
        if self.budget_rhs is not None:
            exact.append((self.inst.cost[self.inst.free], self.budget_rhs))
        if upper is not None:
            exact.append((self.weight, upper))
        out = solve_highs(prob, x, self.deadline - time.perf_counter(), gap, exact_rows=exact)
        self.build_s += built + out.compile_seconds
        self.solve_s += out.solve_seconds
        return prob, x, y, out

    def lp_phase(self) -> None:
        """Relaxation rounds with exact directed-cut and heuristic diameter separation."""
        inst = self.inst
        _kruskal_cuts(inst, self.rows)
        xfull = None
        while self.lp_rounds < _LP_ROUNDS and time.perf_counter() < self.deadline:
            prob, x, y, out = self._solve(False, self.gap)
            self.lp_rounds += 1
            if out.status is Status.INFEASIBLE:
                if self.best is None:
                    self.infeasible()
                else:  # under the cut-off: nothing beats the incumbent by the tolerance
                    self.cut_off_proven()
                return
            if out.status is not Status.OPTIMAL or x.value is None or y.value is None:
                return
            self.raise_bound(self.base + float(prob.value))
            xfull = np.ones(len(inst.links))
            xfull[inst.free] = np.clip(x.value, 0.0, 1.0)
            found = _directed_cuts(inst, np.asarray(y.value), self.rows, self.deadline)
            for theta in _THETAS:
                found += _diameter_cuts(
                    inst, xfull >= theta, xfull, self.rows, xfull, deadline=self.deadline
                )
            if found == 0:
                break
        if xfull is not None:
            self._repair(xfull >= 0.5)

    def _repair(self, keep: Mask) -> None:
        if not self.tree:
            inst = self.inst
            prune = self.objective == "cost"
            self.offer(
                repair(
                    inst.n,
                    inst.links,
                    inst.cost,
                    keep,
                    inst.bound,
                    inst.fixed,
                    prune,
                    deadline=self.deadline,
                )
            )

    def mip_phase(self) -> None:
        """MIP rounds: certify each solution, separate minimal diameter cuts, repeat."""
        inst = self.inst
        gap = max(self.gap, _LOOSE_GAP)
        while not self.closed():
            if time.perf_counter() >= self.deadline:
                self.limit = Limit.TIME
                return
            _, _, y, out = self._solve(True, gap)
            self.mip_rounds += 1
            if out.bound is not None:
                self.raise_bound(self.base + out.bound)
            if out.status is Status.INFEASIBLE:
                if self.best is None:
                    self.infeasible()
                else:  # nothing beats the incumbent by more than the tolerance
                    self.cut_off_proven()
                return
            if out.x is None:
                self.limit, self.message = out.limit, out.message
                if out.status is Status.NUMERICAL_ERROR:
                    self.status = out.status
                return
            keep = inst.fixed.copy()
            keep[inst.free] = out.x
            if eccentricities(hop_distances(inst.n, inst.links[keep])).max() <= inst.bound:
                before = self.best_value
                self.offer(keep)
                if self.best_value == before:
                    if gap > self.gap:
                        # a search stopped at the loose gap may hand back the incumbent,
                        # within HiGHS's tolerances of the cut-off: search at the target gap
                        gap = self.gap
                        continue
                    if self.closed():  # its bound, raised above, closes the gap
                        return
                    self.status = Status.NUMERICAL_ERROR
                    self.message = (
                        "HiGHS returned a solution that is over the budget or no better than "
                        "the incumbent (the cut-off) beyond its tolerances"
                    )
                    return
                gap = self.gap
                continue  # the next round, at the target gap, closes the gap or improves
            self._repair(keep)
            if out.status is not Status.OPTIMAL:
                self.limit, self.message = out.limit, out.message
                return
            found = _diameter_cuts(
                inst, keep, inst.cost, self.rows, seed=self.mip_rounds, deadline=self.deadline
            )
            if y.value is not None:
                found += _directed_cuts(inst, np.asarray(y.value), self.rows, self.deadline)
            if found == 0 and time.perf_counter() >= self.deadline:
                self.limit = Limit.TIME
                return
            if found == 0:
                self.status = Status.NUMERICAL_ERROR
                self.message = "no violated row found for an uncertified solution"
                return

    def result(self) -> FormulationResult:
        status, limit = self.status, self.limit
        if status is Status.NUMERICAL_ERROR and self.best is not None:
            status, limit = (
                (Status.OPTIMAL, Limit.NONE) if self.closed() else (Status.FEASIBLE, Limit.OTHER)
            )
        elif status is Status.NO_SOLUTION_FOUND and self.best is not None:
            status = Status.OPTIMAL if self.closed() else Status.FEASIBLE
        extra = {
            "lp_rounds": self.lp_rounds,
            "mip_rounds": self.mip_rounds,
            "diameter_cuts": self.rows.diameter_cuts,
            "directed_cuts": self.rows.directed_cuts,
        }
        return FormulationResult(
            None if status is Status.INFEASIBLE else self.best,
            status,
            limit if status is not Status.OPTIMAL else Limit.NONE,
            None if self.best is None else self.best_value,
            self.bound,
            self.build_s,
            self.solve_s,
            self.lp_rounds + self.mip_rounds,
            "" if status is Status.OPTIMAL else self.message,  # a proof ends every story
            extra,
        )
