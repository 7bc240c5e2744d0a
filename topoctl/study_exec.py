"""Running a study's simulations: one job per (N, tau_D, method, run), anywhere.

A :class:`RunJob` carries everything a run needs (the configuration as a plain dict, the
method, the run's own seed and, for ``--via``, the service URL), so the same
:func:`run_job` runs in this process, in a local process pool or on a Dask worker and
returns the same record. Run ``r`` is seeded with ``(seed, r)`` only, so every method
sees the same team, mission and currents in run ``r`` and no result depends on which worker ran
which job or in which order; :func:`execute` returns the results in job order.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from typing import Any, TypeVar

from tqdm import tqdm  # type: ignore[import-untyped]

from solvers.decision import Status
from topoctl.worker_watch import exit_with, forkserver_pool, stopped_on_error

__all__ = [
    "TIMING_FIELDS",
    "RunJob",
    "execute",
    "run_job",
    "summary_record",
]

#: Record fields that measure time: they vary from machine to machine and run to run;
#: every other field is a deterministic function of the job.
TIMING_FIELDS = ("decision_seconds", "mean_decision_seconds", "wall_seconds", "cpu_seconds")

T = TypeVar("T")
R = TypeVar("R")

#: ``progress(count)``: report that ``count`` more units of work are done.
Progress = Callable[[int], object]
#: ``fn(item, progress) -> result``: what :func:`execute` calls.
Task = Callable[[T, Progress | None], R]


@dataclasses.dataclass(frozen=True)
class RunJob:
    """One simulation of a study.

    Attributes
    ----------
    config : dict
        :meth:`sim.config.SimConfig.to_dict` of the run's configuration (N, tau_D and the
        number of steps already set).
    method : str
        "A", "B", "C", "D", "milp" or "relaxation".
    run : int
        Run index; the run is seeded with ``(seed, run)``.
    seed : int
        The study's seed.
    via : str or None
        Base URL of the service to take every decision through (loopback only).
    keep_result : bool
        Return the whole :class:`sim.engine.RunResult` dict too (for figures).
    """

    config: Mapping[str, Any]
    method: str
    run: int
    seed: int
    via: str | None = None
    keep_result: bool = False


#: The core's statuses, counted per run as ``<status>_decisions`` (lower case).
DECISION_STATUSES = tuple(status.value for status in Status)


def summary_record(job: RunJob, result: Any) -> dict[str, Any]:
    """The flat per-run record of a :class:`sim.result.RunResult` (one CSV row)."""
    config, metrics, summary = job.config, result.metrics, result.summary()
    excess = [d.region_excess for d in result.decisions if d.status != "SKIPPED"]
    # a region "misses" its robot beyond rounding (a run without disturbance has 4e-15 m)
    slack = 1e-9 * float(config["communication_radius"])
    return {
        "n": int(config["n_robots"]),
        "tau_D": int(config["diameter_bound"]),
        "method": job.method,
        "run": job.run,
        "seed": job.seed,
        "steps": int(config["steps"]),
        "cost": float(summary["cumulative_cost"]),
        "broken_links": int(summary["total_broken"]),
        "decisions": int(summary["decisions"]),
        "skipped_decisions": sum(d.status == "SKIPPED" for d in result.decisions),
        # what the decider answered: a study where every decision was INFEASIBLE (a tight
        # budget) or NO_SOLUTION_FOUND (a time limit) must not look like one that was not
        **{
            f"{status.lower()}_decisions": sum(d.status == status for d in result.decisions)
            for status in DECISION_STATUSES
        },
        "mean_links": float(summary["mean_links"]),
        "mean_stressed_links": float(summary["mean_stressed_links"]),
        "final_real_links": int(metrics.real_links[-1]),
        "final_central_links": int(metrics.central_links[-1]),
        "final_stressed_links": int(metrics.stressed_links[-1]),
        "max_diameter": int(summary["max_diameter"]),
        "final_diameter": int(metrics.diameter[-1]),
        "final_central_node": int(result.final.central_node),
        "region_excess_max": float(max(excess)) if excess else None,
        "regions_missed": sum(e > slack for e in excess),  # decisions with a region that missed
        "decision_seconds": float(summary["total_decision_time"]),
        "mean_decision_seconds": summary["mean_decision_time"],
        "wall_seconds": float(summary["wall_time"]),
        "cpu_seconds": float(summary["cpu_time"]),
    }


def run_job(job: RunJob, progress: Progress | None = None) -> dict[str, Any]:
    """Simulate ``job`` and return its record (and the whole result if asked).

    ``progress`` is called with the number of steps simulated after every decision
    period (only when the job runs in the calling process).

    Examples
    --------
    >>> from sim.config import SimConfig
    >>> config = dataclasses.replace(SimConfig(), n_robots=6, steps=80).to_dict()
    >>> record = run_job(RunJob(config, "A", run=0, seed=0))["record"]
    >>> record["method"], record["n"], record["cost"] >= 0
    ('A', 6, True)
    """
    from sim.config import SimConfig
    from sim.engine import simulate

    decider = None
    if job.via is not None:
        from topoctl.study_http import http_decider

        decider = http_decider(job.via)
    config = SimConfig.from_dict(dict(job.config))
    result = simulate(config, job.method, (job.seed, job.run), decider, progress)
    record = summary_record(job, result)
    out: dict[str, Any] = {"record": record}
    if job.keep_result:
        out["result"] = result.to_dict()
    return out


def _local(
    fn: Task[T, R], items: Sequence[T], sizes: Sequence[int], workers: int, bar: Any
) -> list[R]:
    results: list[Any] = [None] * len(items)
    # forkserver, not fork: a child forked from a process that has run Clarabel (whose
    # thread pool does not survive a fork) can deadlock.
    pool = forkserver_pool(workers, exit_with, (os.getpid(),))
    with stopped_on_error(pool):
        index = {pool.submit(fn, item, None): k for k, item in enumerate(items)}
        pending: set[Future[R]] = set(index)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                results[index[future]] = future.result()
                bar.update(sizes[index[future]])
    return results


def _dask(
    fn: Task[T, R], items: Sequence[T], sizes: Sequence[int], scheduler: str, bar: Any
) -> list[R]:
    from dask.distributed import Client, as_completed

    with Client(scheduler) as client:
        # pure=False: two identical jobs are still two runs, never one cached result
        futures = client.map(fn, list(items), [None] * len(items), pure=False)
        index = {f.key: k for k, f in enumerate(futures)}
        for future in as_completed(futures):
            bar.update(sizes[index[future.key]])
        return list(client.gather(futures))


def _here(fn: Task[T, R], items: Sequence[T], sizes: Sequence[int], bar: Any) -> list[R]:
    out = []
    for item, size in zip(items, sizes, strict=True):
        before = bar.n
        out.append(fn(item, bar.update))
        bar.update(max(0, before + size - bar.n))  # whatever ``fn`` did not report
    return out


def execute(
    fn: Task[T, R],
    items: Sequence[T],
    workers: int = 1,
    scheduler: str | None = None,
    progress: bool = True,
    sizes: Sequence[int] | None = None,
    label: str = "runs",
    unit: str = "run",
) -> list[R]:
    """``[fn(item, ...) for item in items]``, in order, run where asked.

    Parameters
    ----------
    fn : callable
        ``fn(item, progress)``, a module-level function (pickled by name for other
        processes); ``progress`` is a callable taking a count of work done, or None when
        the call runs in another process.
    items : sequence
        Its arguments, one call each.
    workers : int
        Local worker processes; 1 runs everything in this process.
    scheduler : str or None
        Address of a Dask distributed scheduler (``tcp://host:port``); when given, the
        calls run on that cluster and ``workers`` is ignored.
    progress : bool
        Show a tqdm bar (on standard error).
    sizes : sequence of int, optional
        The work of each call in the bar's unit (e.g. its steps); 1 each by default.

    Examples
    --------
    >>> def double(x, progress=None):
    ...     return 2 * x
    >>> execute(double, [1, 2, 3], progress=False)
    [2, 4, 6]
    """
    weights = list(sizes) if sizes is not None else [1] * len(items)
    bar = tqdm(total=sum(weights), desc=label, unit=unit, unit_scale=True,
               disable=not progress, dynamic_ncols=True)  # fmt: skip
    with bar:
        if scheduler is not None:
            return _dask(fn, items, weights, scheduler, bar)
        if workers <= 1 or len(items) <= 1:
            return _here(fn, items, weights, bar)
        return _local(fn, items, weights, min(workers, len(items)), bar)
