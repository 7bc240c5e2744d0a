"""Benchmark: every compiled (numba) kernel against its numpy twin, on the same inputs.

    python benchmarks/bench_kernels.py --out benchmarks/results/kernels.json

The house rule keeps a compiled kernel only where numpy cannot meet a target, with a numpy
path the tests hold it to; this measures what each kernel buys. Per kernel and size it
reports the median wall time of each backend over ``--repeats`` runs, the two backends
alternating in the same run (the machine is shared: only the ratio is comparable across
runs), after one untimed call of each (numba's compile or cache load is not counted).

The region sampler is not here: measured by this benchmark at 2.88 ms (numba) against
3.20 ms (numpy) at N = 50 and 68.6 against 84.1 ms at N = 1000, a ratio of 1.1-1.2 that no
target needs, its numba kernels were removed and :func:`solvers.scores.sampling.sample_regions`
is numpy only.

Inputs: 3-D teams from :func:`solvers.examples.estimator_problem` (the paper's regions,
intersections of balls) for the scoring kernels, over all base and candidate links with 512
samples per region; the N = 50, tau_D = 8 benchmark instances of ``bench_milp.py`` for the
minimal-cut shrink (keep-set: a minimum spanning tree); random teams for the all-pairs BFS
and the decremental eccentricities (Algorithm 1's deletion test, every link tried in cost
order).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.bench_milp import bench_instances
from solvers._graph_kernels import NUMBA_AVAILABLE
from solvers.decide import resolve_options, scored_context
from solvers.decremental import DecrementalEccentricity
from solvers.examples import estimator_problem, random_problem
from solvers.geometry import pack_regions
from solvers.graph import eccentricities, hop_distances
from solvers.methods.covering_cuts import violated_pairs
from solvers.methods.cut_shrinking import minimal_cuts
from solvers.methods.mst import spanning_tree_mask
from solvers.scores.bounds import distance_bounds
from solvers.scores.intersections import smoothed_distance_cdf
from solvers.scores.sampling import sample_regions
from topoctl.arguments import Accumulate, int_at_least, int_list, results_file
from topoctl.run_record import run_record, write_strict_json

__all__ = ["KERNELS", "time_pair"]

Call = Callable[[str], Any]  # runs the kernel once with the given backend


def time_pair(call: Call, repeats: int, backends: tuple[str, str]) -> dict[str, float]:
    """Median seconds of ``call(backend)`` per backend, alternating, after a warm-up each."""
    for backend in backends:
        call(backend)
    times: dict[str, list[float]] = {b: [] for b in backends}
    for _ in range(repeats):
        for backend in backends:
            t0 = time.perf_counter()
            call(backend)
            times[backend].append(time.perf_counter() - t0)
    return {b: statistics.median(ts) for b, ts in times.items()}


def _scoring_inputs(n: int) -> tuple[Any, np.ndarray, np.ndarray]:
    problem, _ = estimator_problem(n, seed=0)
    idx = problem.indexed()
    regions = pack_regions(list(problem.regions))
    pairs = np.concatenate([idx.links, idx.candidate_links])
    return regions, pairs, sample_regions(regions, 512, seed=0)


def _bounds(n: int) -> Call:
    regions, pairs, _ = _scoring_inputs(n)
    return lambda backend: distance_bounds(regions, pairs, backend=backend)


def _cdf(n: int) -> Call:
    problem, _ = estimator_problem(n, seed=0)
    regions, pairs, samples = _scoring_inputs(n)
    reach = problem.parameters.communication_radius
    radii = np.array([problem.parameters.rho_m, problem.parameters.alpha, 1.0]) * reach
    return lambda backend: smoothed_distance_cdf(regions, pairs, radii, samples, backend=backend)


def _cut_shrink(n: int) -> Call:
    # one separation round of the covering search per instance, on all five instances
    cases = []
    for problem in bench_instances(n, 8, 5):
        ctx = scored_context(problem, resolve_options("milp", {}))
        pb = ctx.problem
        keep = spanning_tree_mask(pb.n, pb.links, ctx.link_cost)
        pairs = violated_pairs(hop_distances(pb.n, pb.links[keep]), 8, 64)
        deleted = np.flatnonzero(~keep)
        order = deleted[np.argsort(-ctx.link_cost[deleted], kind="stable")]
        cases.append((pb.n, pb.links, keep, pairs, order))

    def call(backend: str) -> None:
        for size, links, keep, pairs, order in cases:
            minimal_cuts(size, links, keep, pairs, 8, order=order, backend=backend)

    return call


def _all_pairs_bfs(n: int) -> Call:
    problem, _ = random_problem(n, seed=0)
    links = problem.indexed().links
    method = {"numba": "kernel", "numpy": "csgraph"}
    return lambda backend: eccentricities(hop_distances(n, links, method=method[backend]))


def _decremental(n: int) -> Call:
    problem, _ = random_problem(n, seed=0)
    ctx = scored_context(problem, resolve_options("greedy", {}))
    links = ctx.problem.links
    order = links[np.argsort(-ctx.link_cost, kind="stable")]
    bound = int(problem.parameters.diameter_bound)

    def call(backend: str) -> None:
        DecrementalEccentricity(n, links, backend=backend).try_delete_many(order, bound)

    return call


#: kernel name -> (what it is, input builder by N, default sizes)
KERNELS: dict[str, tuple[str, Callable[[int], Call], tuple[int, ...]]] = {
    "distance_bounds": ("d_min, d_max of region pairs", _bounds, (50, 1000)),
    "smoothed_cdf": ("distance CDF of intersections", _cdf, (50, 1000)),
    "cut_shrink": ("minimal separating link sets", _cut_shrink, (50,)),
    "all_pairs_bfs": ("hop matrix (numpy: csgraph)", _all_pairs_bfs, (200, 1000)),
    "decremental": ("Algorithm 1's deletion test", _decremental, (50, 200)),
}


def main(argv: list[str] | None = None) -> int:
    """Parse the flags, time every kernel on both backends, print, write ``--out``."""
    ap = argparse.ArgumentParser(
        description=" ".join(__doc__.split("\n\n")[0].split()),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    add = ap.add_argument
    add("--kernels", default=",".join(KERNELS), help="comma-separated, from: " + ", ".join(KERNELS))
    add(
        "--sizes",
        type=int_list(2),
        action=Accumulate,
        default=None,
        help="team sizes N (default: per kernel)",
    )
    add("--repeats", type=int_at_least(1), default=5, help="timed runs per backend (median)")
    add("--out", type=results_file, default=None, help="write the rows as JSON here")
    args = ap.parse_args(argv)
    chosen = [k for k in args.kernels.split(",") if k]
    unknown = [k for k in chosen if k not in KERNELS]
    if unknown or not chosen:
        ap.error(f"--kernels: unknown {unknown}; choose from {list(KERNELS)}")
    if not NUMBA_AVAILABLE:  # the "numba" column would time plain Python
        ap.error("numba is not installed: there are no compiled kernels to time")
    run = run_record("benchmarks/bench_kernels.py", vars(args))
    print(f"{'kernel':15} {'N':>5} {'numba ms':>10} {'numpy ms':>10} {'numpy/numba':>12}  what")
    rows: list[dict[str, Any]] = []
    for name in chosen:
        what, build, sizes = KERNELS[name]
        for n in args.sizes or sizes:
            med = time_pair(build(n), args.repeats, ("numba", "numpy"))
            ratio = med["numpy"] / med["numba"]
            rows.append(
                {
                    "kernel": name,
                    "n": n,
                    "numba_ms": 1e3 * med["numba"],
                    "numpy_ms": 1e3 * med["numpy"],
                    "numpy_over_numba": ratio,
                    "repeats": args.repeats,
                }
            )
            print(
                f"{name:15} {n:5d} {1e3 * med['numba']:10.2f} {1e3 * med['numpy']:10.2f}"
                f" {ratio:12.1f}  {what}",
                flush=True,
            )
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        write_strict_json(args.out, {"benchmark": "kernels", "run": run, "rows": rows})
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
