"""Study: how strong can a hop-constrained flow bound get at N = 50, tau_D = 8?

    python benchmarks/bound_study.py --seeds 0,4 --rounds 25 --out benchmarks/results/bounds.json

Not a benchmark of the product: it measures a relaxation the `milp` method does not use,
to tell whether a stronger family of rows could close the gap the covering model leaves.

For a pair (s, t) and lengths ``l >= 0`` on the links such that every walk of at most
``tau_D`` hops from s to t has length at least 1, every feasible keep-set x satisfies
``l @ x >= 1`` (it holds such a walk). These *hop-constrained metric inequalities* contain
the covering rows (0/1 lengths) and together describe the all-pairs hop-constrained flow
relaxation: x admits, for every pair, a unit flow on walks of at most tau_D hops with link
loads at most x. Separation is exact and polynomial: the maximum such flow under
capacities x is an LP on the hop-layered graph, and when it is below 1 the duals of its
capacity rows are a violated ``l``.

The study starts from the covering LP of :mod:`solvers.methods.covering` (its LP phase:
arborescence, directed cuts, heuristic diameter rows), then alternates: solve the LP with
the metric rows found so far, separate every pair exactly, add the violated rows. It prints
the bound after each round beside the optimal spanning tree (the best known decision on
these instances) and writes JSON.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linprog
from scipy.sparse import coo_array, csc_array, csr_array, eye, hstack, vstack

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.bench_milp import bench_instances, write_rows
from solvers import decide
from solvers.decide import resolve_options, scored_context
from solvers.methods.covering import _Search  # the study extends this very LP
from solvers.methods.mip import fixed_links
from topoctl.arguments import Accumulate, int_at_least, int_list, results_file
from topoctl.run_record import run_record

Vec = NDArray[np.float64]


class LayeredFlow:
    """Maximum s-t flow on walks of at most ``tau`` hops, link loads within capacities.

    Columns: one per arc (both orientations of each link) and layer 1..tau, one "wait"
    column per node and layer (a shorter walk idles), then the flow value. Rows: flow
    conservation at every (node, layer 0..tau); capacities: per link, the sum over layers
    and orientations.
    """

    def __init__(self, n: int, links: NDArray[np.int64], tau: int) -> None:
        self.n, self.tau = n, tau
        m = len(links)
        tails = np.concatenate([links[:, 0], links[:, 1]])
        heads = np.concatenate([links[:, 1], links[:, 0]])
        arcs, nodes = 2 * m, np.arange(n)
        self.width = arcs * tau + n * tau
        rows, cols, vals = [], [], []
        for layer in range(1, tau + 1):
            arc_col = np.arange(arcs) * tau + layer - 1
            wait_col = arcs * tau + nodes * tau + layer - 1
            for col, tail, head in ((arc_col, tails, heads), (wait_col, nodes, nodes)):
                rows += [layer * n + head, (layer - 1) * n + tail]
                cols += [col, col]
                vals += [np.ones(col.size), -np.ones(col.size)]
        shape = (n * (tau + 1), self.width)
        flat = (np.concatenate(rows), np.concatenate(cols))
        self.conservation: Any = coo_array((np.concatenate(vals), flat), shape=shape).tocsc()
        link_of_arc = np.repeat(np.concatenate([np.arange(m), np.arange(m)]), tau)
        capacity = coo_array(
            (np.ones(arcs * tau), (link_of_arc, np.arange(arcs * tau))), shape=(m, self.width)
        )
        capacity_rows: Any = hstack([capacity, csr_array((m, 1))])
        self.capacity = capacity_rows.tocsc()

    def solve(self, capacity: Vec, s: int, t: int) -> tuple[float, Vec]:
        """The maximum flow (at most 1) and the lengths ``l`` its capacity duals give."""
        value_col = np.zeros(self.n * (self.tau + 1))
        value_col[s] = 1.0  # leaves (s, 0)
        value_col[self.tau * self.n + t] = -1.0  # enters (t, tau)
        a_eq: Any = hstack([self.conservation, csc_array(value_col.reshape(-1, 1))]).tocsc()
        objective = np.zeros(self.width + 1)
        objective[-1] = -1.0
        res = linprog(
            objective,
            A_ub=self.capacity,
            b_ub=capacity,
            A_eq=a_eq,
            b_eq=np.zeros(a_eq.shape[0]),
            bounds=[(0, None)] * self.width + [(0, 1.0)],
            method="highs",
        )
        if res.status != 0 or res.fun is None:
            raise RuntimeError(f"flow LP of pair ({s}, {t}): {res.message}")
        return -float(res.fun), -np.asarray(res.ineqlin.marginals)


def master_lp(search: _Search, metric: list[Vec]) -> tuple[float, Vec]:
    """The covering LP (its generated rows) plus the metric rows; bound and full x."""
    inst = search.inst
    free, fixed, m = inst.free, inst.fixed, len(inst.links)
    k, arcs = free.size, 2 * m
    select = coo_array((np.ones(k), (free, np.arange(k))), shape=(m, k)).tocsr()
    blocks = [hstack([-select, eye(m), eye(m)])]  # y_uv + y_vu <= x_e
    rhs = [fixed.astype(np.float64)]
    ax, ay = search.rows.matrices()
    if ax.shape[0]:
        blocks.append(-hstack([ax, ay]))
        rhs.append(-np.ones(ax.shape[0]))
    count = np.concatenate([np.ones(k), np.zeros(arcs)])
    blocks.append(csr_array(-count.reshape(1, -1)))
    rhs.append(np.array([-(inst.n - 1 - fixed.sum())], dtype=np.float64))
    for length in metric:
        row = np.concatenate([length[free], np.zeros(arcs)])
        blocks.append(csr_array(-row.reshape(1, -1)))
        rhs.append(np.array([length[fixed].sum() - 1.0]))
    a_ub: Any = vstack(blocks)
    res = linprog(
        np.concatenate([inst.cost[free], np.zeros(arcs)]),
        A_ub=a_ub.tocsr(),
        b_ub=np.concatenate(rhs),
        bounds=[(0, 1)] * k + [(0, None)] * arcs,
        method="highs",
    )
    if res.status != 0 or res.x is None or res.fun is None:
        raise RuntimeError(f"master LP: {res.message}")
    x = np.ones(m)
    x[free] = res.x[:k]
    return float(res.fun) + float(inst.cost[fixed].sum()), x


def study(problem: Any, rounds: int) -> dict[str, Any]:
    ctx = scored_context(problem, resolve_options("milp", {}))
    pb = ctx.problem
    n, links, cost, par = pb.n, pb.links, ctx.link_cost, pb.parameters
    tau, budget_limit = int(par.diameter_bound), par.budget - par.budget_margin
    fixed = fixed_links(n, links, cost, keep_zero_cost=True)
    search = _Search(n, links, cost, tau, fixed, budget_limit, "cost", False)
    search.deadline, search.gap = time.perf_counter() + 120.0, 1e-6
    search.lp_phase()
    covering_bound = float(search.bound or 0.0)
    tree = decide(problem, "milp", tree=True, time_limit=60.0)
    flow = LayeredFlow(n, links, tau)
    metric: list[Vec] = []
    bound, x = master_lp(search, metric)
    history = []
    for rnd in range(rounds):
        t0 = time.perf_counter()
        found, weakest = 0, 1.0
        for s in range(n):
            for t in range(s + 1, n):
                value, length = flow.solve(x, s, t)
                weakest = min(weakest, value)
                if value < 1.0 - 1e-6:
                    metric.append(length)
                    found += 1
        bound, x = master_lp(search, metric)
        step = {"round": rnd, "violated_pairs": found, "weakest_flow": weakest, "bound": bound}
        step["seconds"] = time.perf_counter() - t0
        history.append(step)
        print(
            f"  round {rnd:2d}: {found:4d} violated pairs, weakest flow {weakest:.3f}, "
            f"bound {bound:.4f} ({step['seconds']:.1f} s)",
            flush=True,
        )
        if found == 0:
            break
    return {
        "covering_lp_bound": covering_bound,
        "flow_bound": bound,
        "optimal_tree": tree.objective,
        "tree_status": tree.status.value,
        "rounds": history,
    }


def main(argv: list[str] | None = None) -> int:
    """Parse the flags, run the study on the chosen instances, write ``--out``."""
    ap = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    ap.add_argument(
        "--seeds",
        type=int_list(0),
        action=Accumulate,
        default=[0, 4],
        help="indices among the benchmark's instances, comma-separated (default 0,4)",
    )
    ap.add_argument(
        "--rounds", type=int_at_least(0), default=25, help="separation rounds (default 25)"
    )
    ap.add_argument("--out", type=results_file, default=None, help="write the rows as JSON here")
    args = ap.parse_args(argv)
    run = run_record("benchmarks/bound_study.py", vars(args))
    wanted = sorted(set(args.seeds))
    rows = []
    for index, problem in enumerate(bench_instances(50, 8, max(wanted) + 1)):
        if index not in wanted:
            continue
        print(f"instance {index} (N = 50, tau_D = 8)", flush=True)
        row = {"instance": index, **study(problem, args.rounds)}
        rows.append(row)
        tree = "-" if row["optimal_tree"] is None else f"{row['optimal_tree']:.4f}"
        print(
            f"instance {index}: covering LP {row['covering_lp_bound']:.4f}, flow bound "
            f"{row['flow_bound']:.4f}, optimal tree {tree} ({row['tree_status']})",
            flush=True,
        )
    if args.out:
        write_rows(args.out, "study", "hop-constrained flow bound", rows, run)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
