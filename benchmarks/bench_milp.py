"""Benchmark: the exact MILP and the LP relaxation against the greedy, on 3-D random
geometric teams (communication degree 8, base degree 6).

    python benchmarks/bench_milp.py --out benchmarks/results/milp.json

For each (N, tau_D) it reports, as medians over the seeds whose base graph meets the bound:
wall time to a proven optimum, the share of it spent compiling the CVXPY model, the status
counts, the relaxation's time and bound, and the greedy's gap to the optimum.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from solvers import Parameters, Problem, decide
from solvers.examples import random_problem
from solvers.graph import diameter, hop_distances

#: (N, tau_D or None for base diameter + 2, label, method, options)
CASES: tuple[tuple[int, int | None, str, str, dict[str, Any]], ...] = (
    (20, 8, "milp", "milp", {}),
    (50, 8, "milp", "milp", {}),
    (20, 8, "milp_tree", "milp", {"tree": True}),
    (50, 8, "milp_tree", "milp", {"tree": True}),
    (200, None, "relaxation", "relaxation", {}),
    (50, 8, "relaxation", "relaxation", {}),
)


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


def write_rows(out: Path, kind: str, name: str, rows: list[dict[str, Any]]) -> None:
    """Write ``{kind: name, "rows": rows}`` as JSON to ``out`` (folders made) and say so."""
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({kind: name, "rows": rows}, indent=2))
    print(f"wrote {out}")


def run_case(
    n: int,
    tau: int | None,
    label: str,
    method: str,
    options: dict[str, Any],
    seeds: int,
    time_limit: float,
) -> dict[str, Any]:
    walls: list[float] = []
    compile_share: list[float] = []
    gaps: list[float] = []
    greedy_gaps: list[float] = []
    statuses: dict[str, int] = {}
    greedy_bound_gaps: list[float] = []
    used = 0
    for problem in bench_instances(n, tau, seeds):
        used += 1
        t0 = time.perf_counter()
        d = decide(problem, method, time_limit=time_limit, **options)
        wall = time.perf_counter() - t0
        walls.append(wall)
        compile_share.append(d.timings.build / wall if wall > 0 else 0.0)
        statuses[d.status.value] = statuses.get(d.status.value, 0) + 1
        if d.gap is not None:
            gaps.append(d.gap)
        g = decide(problem, "greedy")
        gc = max(g.cost_after_deletion, 1e-9)
        if d.status.value == "OPTIMAL" and d.objective is not None:
            greedy_gaps.append((g.cost_after_deletion - d.objective) / gc)
        elif d.bound is not None and label == "milp":
            # no proven optimum: greedy's gap to the best bound (an upper estimate)
            greedy_bound_gaps.append((g.cost_after_deletion - d.bound) / gc)
    return {
        "n": n,
        "tau_D": tau if tau is not None else "base+2",
        "method": label,
        "instances": used,
        "wall_s": statistics.median(walls) if walls else None,
        "compile_share": statistics.median(compile_share) if compile_share else None,
        "gap_to_bound": statistics.median(gaps) if gaps else None,
        "greedy_gap_to_optimum": statistics.median(greedy_gaps) if greedy_gaps else None,
        "greedy_gap_to_bound": statistics.median(greedy_bound_gaps) if greedy_bound_gaps else None,
        "statuses": statuses,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    ap.add_argument("--seeds", type=int, default=5, help="instances per case (default 5)")
    ap.add_argument(
        "--time-limit", type=float, default=30.0, help="seconds per exact solve (default 30)"
    )
    ap.add_argument("--out", type=Path, default=None, help="write the rows as JSON here")
    args = ap.parse_args()
    rows = []
    print(
        f"{'N':>4} {'tau_D':>7} {'method':>11} {'inst':>4} {'wall s':>8} {'compile':>8} "
        f"{'gap':>8} {'greedy gap':>10} {'to bound':>9}  statuses"
    )
    for n, tau, label, method, options in CASES:
        row = run_case(n, tau, label, method, options, args.seeds, args.time_limit)
        rows.append(row)

        def pct(v: float | None) -> str:
            return "-" if v is None else f"{100 * v:.1f}%"

        wall = "-" if row["wall_s"] is None else f"{row['wall_s']:.3f}"
        print(
            f"{n:4d} {row['tau_D']!s:>7} {label:>11} {row['instances']:4d} {wall:>8} "
            f"{pct(row['compile_share']):>8} {pct(row['gap_to_bound']):>8} "
            f"{pct(row['greedy_gap_to_optimum']):>10} {pct(row['greedy_gap_to_bound']):>9}  "
            f"{row['statuses']}",
            flush=True,
        )
    if args.out:
        write_rows(args.out, "benchmark", "milp", rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
