"""Benchmark: time per greedy decision (exact scores included) against the networkx +
Monte Carlo reference, on 3-D random geometric teams.

    python benchmarks/bench_greedy.py --regions ball --out benchmarks/results/greedy_ball.json
    python benchmarks/bench_greedy.py --regions paper --out benchmarks/results/greedy_paper.json

Prints a table and writes JSON. Times are medians over instances and repeats measured in
the same run; the ratio compares the two implementations on the same instances.
"""

from __future__ import annotations

import argparse
import platform
import resource
import statistics
import subprocess
import sys
import time
import tracemalloc
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.reference_greedy import montecarlo_scores, reference_greedy
from solvers import Problem, decide
from solvers.examples import estimator_problem, random_problem
from solvers.scores import link_scores
from topoctl.arguments import Accumulate, int_at_least, int_list, results_file
from topoctl.run_record import run_record, write_strict_json

SIZES = (20, 30, 40, 50, 60, 100, 200, 500, 1000)


def make_problem(n: int, seed: int, regions: str) -> Problem:
    if regions == "ball":
        return random_problem(n, seed=seed)[0]
    return estimator_problem(n, seed=seed)[0]


def time_decisions(problem: Problem, repeats: int) -> list[float]:
    """Wall time of whole decisions, each on a fresh copy (nothing cached between them)."""
    decide(replace(problem), "greedy")  # warm-up: load the compiled kernels
    out = []
    for _ in range(repeats):
        fresh = replace(problem)
        t0 = time.perf_counter()
        decide(fresh, "greedy")
        out.append(time.perf_counter() - t0)
    return out


def peak_memory(problem: Problem) -> float:
    """Peak allocation (MB) of one decision traced by tracemalloc (numpy-side only)."""
    fresh = replace(problem)
    tracemalloc.start()
    decide(fresh, "greedy")
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 2**20


_RSS_PROBE = """
import resource, sys
sys.path.insert(0, {root!r})
from benchmarks.bench_greedy import make_problem
from solvers import decide
problem = make_problem({n}, 0, {regions!r})
decide(problem, "greedy")
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(base / 1024)
"""


def peak_rss(n: int, regions: str) -> float:
    """Peak resident memory (MB) of a fresh process that builds and decides one problem.

    This counts everything (interpreter, numpy, scipy, numba, the problem itself), so it
    bounds the decision's own memory from above; tracemalloc would miss the kernels'
    allocations.
    """
    code = _RSS_PROBE.format(root=str(Path(__file__).resolve().parents[1]), n=n, regions=regions)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def score_errors(problem: Problem, reference_samples: int) -> dict[str, float]:
    """Errors of the exact scores and of 1000-sample Monte Carlo against a large MC run."""
    idx = problem.indexed()
    par = problem.parameters
    pairs = np.concatenate([idx.links, idx.candidate_links])
    labels = problem.link_labels(pairs)
    ref_cost, ref_conf = montecarlo_scores(problem, labels, reference_samples, seed=99)
    scale = par.c_max * par.communication_radius * (1 - par.rho_m)
    exact = link_scores(
        idx.regions, pairs, par.communication_radius, par.rho_m, par.alpha, par.c_max
    )
    mc = link_scores(
        idx.regions,
        pairs,
        par.communication_radius,
        par.rho_m,
        par.alpha,
        par.c_max,
        method="montecarlo",
        samples=1000,
        seed=5,
    )
    ref_risk = ref_cost / scale
    # The reference itself has sampling error ~ sqrt(p(1-p)/n); report it beside.
    ref_err = float(np.sqrt(np.mean(ref_risk * (1 - ref_risk)) / reference_samples))
    out: dict[str, float] = {"reference_samples": reference_samples, "reference_rms": ref_err}
    for name, s in (("exact", exact), ("mc1000", mc)):
        dr = s.risk_score - ref_risk
        dc = s.confidence_score - ref_conf
        out[f"{name}_risk_rms"] = float(np.sqrt(np.mean(dr**2)))
        out[f"{name}_risk_max"] = float(np.max(np.abs(dr)))
        out[f"{name}_conf_rms"] = float(np.sqrt(np.mean(dc**2)))
        out[f"{name}_conf_max"] = float(np.max(np.abs(dc)))
    return out


def main(argv: list[str] | None = None) -> int:
    """Parse the flags, time the sizes, check the score errors, print, write ``--out``."""
    ap = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    add = ap.add_argument
    add("--regions", choices=("ball", "paper"), default="ball", help="region model")
    add(
        "--sizes",
        type=int_list(2),
        action=Accumulate,
        default=list(SIZES),
        help="team sizes N, comma-separated",
    )
    add("--instances", type=int_at_least(1), default=3, help="instances per size")
    add("--repeats", type=int_at_least(1), default=5, help="timed repeats per instance (median)")
    add("--reference-max", type=int_at_least(0), default=100, help="largest N timed, reference")
    add("--reference-samples", type=int_at_least(1), default=1000, help="MC samples, reference")
    add("--error-size", type=int_at_least(2), default=60, help="N of the score-error check")
    add("--error-samples", type=int_at_least(1), default=200_000, help="MC samples, error check")
    add("--out", type=results_file, default=None, help="write the rows as JSON here")
    args = ap.parse_args(argv)
    run = run_record("benchmarks/bench_greedy.py", vars(args))

    rows: list[dict[str, Any]] = []
    header = (
        f"{'N':>5} {'links':>6} {'candidates':>10} {'decision ms':>11} {'scoring ms':>10} "
        f"{'reference ms':>12} {'ratio':>7} {'deleted':>8} {'RSS MB':>8}"
    )
    print(f"greedy decision time, {args.regions} regions (medians)")
    print(header)
    for n in args.sizes:
        fast, scoring, ref, deleted = [], [], [], []
        links = cands = 0
        for inst in range(args.instances):
            problem = make_problem(n, inst, args.regions)
            fast += time_decisions(problem, args.repeats)
            d = decide(problem, "greedy")
            scoring.append(d.timings.scoring)
            deleted.append(len(d.deleted_links))
            links, cands = len(problem.links), len(problem.indexed().candidate_links)
            if n <= args.reference_max:
                t0 = time.perf_counter()
                reference_greedy(problem, samples=args.reference_samples, seed=inst)
                ref.append(time.perf_counter() - t0)
        row: dict[str, Any] = {
            "n": n,
            "links": links,
            "candidates": cands,
            "fast_ms": 1e3 * statistics.median(fast),
            "scoring_ms": 1e3 * statistics.median(scoring),
            "reference_ms": 1e3 * statistics.median(ref) if ref else None,
            "deleted_median": statistics.median(deleted),
            "samples_fast": len(fast),
            "samples_reference": len(ref),
        }
        row["ratio"] = row["reference_ms"] / row["fast_ms"] if ref else None
        row["peak_traced_mb"] = peak_memory(problem) if n >= 500 else None
        row["peak_mb"] = peak_rss(n, args.regions) if n >= 500 else None
        rows.append(row)
        ref_txt = f"{row['reference_ms']:10.1f}" if ref else f"{'-':>10}"
        ratio_txt = f"{row['ratio']:7.0f}" if ref else f"{'-':>7}"
        peak_txt = f"{row['peak_mb']:8.1f}" if row["peak_mb"] is not None else f"{'-':>8}"
        print(
            f"{n:5d} {links:6d} {cands:10d} {row['fast_ms']:11.2f} {row['scoring_ms']:10.2f} "
            f"{ref_txt} {ratio_txt} {row['deleted_median']:8.0f} {peak_txt}",
            flush=True,
        )
    errors = score_errors(make_problem(args.error_size, 0, args.regions), args.error_samples)
    print(f"score error at N = {args.error_size} against {args.error_samples} MC samples/pair:")
    for key, value in errors.items():
        print(f"  {key:18s} {value:.2e}")
    result = {
        "benchmark": "greedy",
        "run": run,
        "regions": args.regions,
        "rows": rows,
        "score_errors": errors,
        "max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
        "when": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "instances": args.instances,
        "repeats": args.repeats,
    }
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        write_strict_json(args.out, result)
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
