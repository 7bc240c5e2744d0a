"""Benchmark: the exact MILP and the LP relaxation against the greedy, on 3-D random
geometric teams (communication degree 8, base degree 6).

    python benchmarks/bench_milp.py --out benchmarks/results/milp.json

Each instance set (N, tau_D) is the first ``--seeds`` seeds whose base graph meets the
bound; every method of the set runs on the same instances, and so does the greedy. Per
(N, tau_D, method) it reports medians over those instances of:

* ``wall_s`` - wall time of one ``decide`` call, compiling included; a call ends at a
  proven optimum or at ``--time-limit``, whichever comes first (the status counts tell
  which), so a timed-out run counts with the time limit. Each method first decides a small
  team once untimed, so that the process's one-time loading (CVXPY's import, the compiled
  kernels' caches) falls on no measured call;
* ``compile_share`` - the share of that wall time spent compiling the CVXPY model;
* ``gap_to_bound`` - the decision's relative gap to its own bound;
* ``greedy_gap_to_optimum`` - (greedy cost - optimum) / greedy cost on the instances where
  a method for the general problem (``milp`` without ``tree``, ``relaxation``) proved an
  optimum;
* ``greedy_gap_to_bound`` - the same against the best bound on the other instances: the
  largest lower bound that the general-problem methods run on the instance proved (milp's
  and the relaxation's where both ran);
* ``greedy_gap_to_optimal_tree`` - on the ``tree=True`` rows only, the same against the
  proven optimal spanning tree. The best tree is not the optimum (the general optimum can
  be cheaper), so these rows leave the two greedy gaps above null.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from solvers import Parameters, Problem, decide
from solvers.examples import random_problem
from solvers.graph import diameter, hop_distances
from topoctl.arguments import Accumulate, int_at_least, int_list, results_file, seconds
from topoctl.run_record import run_record, write_strict_json

__all__ = ["CASES", "Outcome", "bench_instances", "greedy_gaps", "run_case", "write_rows"]

#: Instance sets: (N, tau_D or None for base diameter + 2, rows as (label, method, options)).
CASES: tuple[tuple[int, int | None, tuple[tuple[str, str, dict[str, Any]], ...]], ...] = (
    (20, 8, (("milp", "milp", {}), ("milp_tree", "milp", {"tree": True}))),
    (
        50,
        8,
        (
            ("milp", "milp", {}),
            ("milp_tree", "milp", {"tree": True}),
            ("relaxation", "relaxation", {}),
        ),
    ),
    (200, None, (("relaxation", "relaxation", {}),)),
)

GAP_FIELDS = ("greedy_gap_to_optimum", "greedy_gap_to_bound", "greedy_gap_to_optimal_tree")


def bench_instances(n: int, tau: int | None, count: int) -> Iterator[Problem]:
    """The benchmark's instances: seeds 0, 1, ... whose base graph meets the bound.

    ``tau=None`` sets the bound to the base diameter + 2. At most ``10 * count`` seeds
    are tried.
    """
    used = 0
    for seed in range(10 * count):
        if used == count:
            return
        problem, team = random_problem(n, seed=seed, diameter_slack=None)
        base = diameter(hop_distances(n, team.links))
        bound = tau if tau is not None else base + 2
        if base > bound:
            continue
        used += 1
        yield replace(problem, parameters=Parameters(diameter_bound=bound, cost_threshold=0.02))


def write_rows(
    out: Path, kind: str, name: str, rows: list[dict[str, Any]], run: dict[str, Any]
) -> None:
    """Write ``{kind: name, "run": run, "rows": rows}`` as strict JSON to ``out``; say so."""
    out.parent.mkdir(parents=True, exist_ok=True)
    write_strict_json(out, {kind: name, "run": run, "rows": rows})
    print(f"wrote {out}")


@dataclass(frozen=True)
class Outcome:
    """What one exact method reported on one instance."""

    tree: bool  # solved the spanning-tree model (milp, tree=True), not the general problem
    status: str
    objective: float | None
    bound: float | None


def greedy_gaps(greedy_cost: float, outcomes: Sequence[Outcome]) -> dict[str, float | None]:
    """The greedy's relative gaps on one instance, from the exact methods run on it.

    Only a general-problem method's proven optimum is the optimum; without one the gap is
    to the largest general-problem bound. A tree model's optimum is only the best tree.

    Examples
    --------
    >>> general = Outcome(tree=False, status="FEASIBLE", objective=9.0, bound=7.0)
    >>> tree = Outcome(tree=True, status="OPTIMAL", objective=8.0, bound=8.0)
    >>> greedy_gaps(10.0, [general, tree])
    {'greedy_gap_to_optimum': None, 'greedy_gap_to_bound': 0.3, 'greedy_gap_to_optimal_tree': 0.2}
    """
    scale = max(greedy_cost, 1e-9)
    general = [o for o in outcomes if not o.tree]
    proven = [o.objective for o in general if o.status == "OPTIMAL" and o.objective is not None]
    bounds = [o.bound for o in general if o.bound is not None]
    trees = [o.objective for o in outcomes if o.tree and o.status == "OPTIMAL"]
    best_tree = min((t for t in trees if t is not None), default=None)
    optimum = min(proven, default=None)
    bound = max(bounds, default=None) if optimum is None else None
    return {
        "greedy_gap_to_optimum": None if optimum is None else (greedy_cost - optimum) / scale,
        "greedy_gap_to_bound": None if bound is None else (greedy_cost - bound) / scale,
        "greedy_gap_to_optimal_tree": (
            None if best_tree is None else (greedy_cost - best_tree) / scale
        ),
    }


def _median(values: Sequence[float | None]) -> float | None:
    known = [v for v in values if v is not None]
    return statistics.median(known) if known else None


def run_case(
    n: int,
    tau: int | None,
    methods: Sequence[tuple[str, str, dict[str, Any]]],
    seeds: int,
    time_limit: float,
) -> list[dict[str, Any]]:
    """Run every method of one instance set and the greedy on its instances; one row each."""
    runs: list[list[tuple[float, Any]]] = [[] for _ in methods]
    gaps: list[dict[str, float | None]] = []
    for problem in bench_instances(n, tau, seeds):
        outcomes = []
        for (_, method, options), timed in zip(methods, runs, strict=True):
            t0 = time.perf_counter()
            d = decide(problem, method, time_limit=time_limit, **options)
            timed.append((time.perf_counter() - t0, d))
            tree = bool(options.get("tree", False))
            outcomes.append(Outcome(tree, d.status.value, d.objective, d.bound))
        gaps.append(greedy_gaps(decide(problem, "greedy").cost_after_deletion, outcomes))
    rows = []
    for (label, _, options), timed in zip(methods, runs, strict=True):
        statuses: dict[str, int] = {}
        for _, d in timed:
            statuses[d.status.value] = statuses.get(d.status.value, 0) + 1
        tree = bool(options.get("tree", False))
        # a tree row reports only the gap to the best tree, a general row only the others
        shown = GAP_FIELDS[2:] if tree else GAP_FIELDS[:2]
        rows.append(
            {
                "n": n,
                "tau_D": tau if tau is not None else "base+2",
                "method": label,
                "instances": len(timed),
                "wall_s": _median([w for w, _ in timed]),
                "compile_share": _median([d.timings.build / w if w > 0 else 0.0 for w, d in timed]),
                "gap_to_bound": _median([d.gap for _, d in timed]),
                **{k: _median([g[k] for g in gaps]) if k in shown else None for k in GAP_FIELDS},
                "statuses": statuses,
            }
        )
    return rows


def warm_up() -> None:
    """Decide a small team with every benchmarked method, untimed (one-time loading)."""
    problem, _ = random_problem(12, seed=0)
    for _, _, methods in CASES:
        for _, method, options in methods:
            decide(problem, method, time_limit=5.0, **options)


def _pct(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.1f}%"


def _statuses(counts: dict[str, int]) -> str:
    """``{"FEASIBLE": 4, "OPTIMAL": 1}`` as the docs write it: ``FEASIBLE 4, OPTIMAL 1``."""
    return ", ".join(f"{status} {count}" for status, count in sorted(counts.items()))


def main(argv: Sequence[str] | None = None) -> int:
    """Parse the flags, run the chosen instance sets, print the table, write ``--out``."""
    ap = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    sizes = sorted({n for n, _, _ in CASES})
    ap.add_argument("--seeds", type=int_at_least(1), default=5, help="instances per case (5)")
    ap.add_argument(
        "--time-limit", type=seconds, default=30.0, help="seconds per exact solve (default 30)"
    )
    ap.add_argument(
        "--sizes",
        type=int_list(1),
        action=Accumulate,
        default=sizes,
        help=f"run only the instance sets of these N, comma-separated (of {sizes})",
    )
    ap.add_argument("--out", type=results_file, default=None, help="write the rows as JSON here")
    args = ap.parse_args(argv)
    if unknown := sorted(set(args.sizes) - set(sizes)):
        ap.error(f"argument --sizes: no case has N = {unknown}; the cases have N in {sizes}")
    run = run_record("benchmarks/bench_milp.py", vars(args))
    warm_up()
    rows = []
    print(
        f"{'N':>4} {'tau_D':>7} {'method':>11} {'inst':>4} {'wall s':>8} {'compile':>8} "
        f"{'gap':>8} {'greedy gap':>10} {'to bound':>9} {'greedy gap to tree':>18}  statuses"
    )
    for n, tau, methods in CASES:
        if n not in args.sizes:
            continue
        for row in run_case(n, tau, methods, args.seeds, args.time_limit):
            rows.append(row)
            wall = "-" if row["wall_s"] is None else f"{row['wall_s']:.3f}"
            print(
                f"{n:4d} {row['tau_D']!s:>7} {row['method']:>11} {row['instances']:4d} "
                f"{wall:>8} {_pct(row['compile_share']):>8} {_pct(row['gap_to_bound']):>8} "
                f"{_pct(row['greedy_gap_to_optimum']):>10} "
                f"{_pct(row['greedy_gap_to_bound']):>9} "
                f"{_pct(row['greedy_gap_to_optimal_tree']):>18}  {_statuses(row['statuses'])}",
                flush=True,
            )
    if args.out:
        write_rows(args.out, "benchmark", "milp", rows, run)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
