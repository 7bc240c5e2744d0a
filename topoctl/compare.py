"""``topoctl compare``: every method on the same instances, side by side.

Instances are 3-D random geometric teams (:func:`solvers.examples.random_problem`) with a
fixed diameter bound (:func:`compare`), or problems of the caller's own
(:func:`compare_problems`, ``topoctl compare --problems FILE ...``); each instance runs in
its own worker process, all methods on it in turn, so a method's time is measured on an
otherwise identical load. The gap of a method is ``(cost - best lower bound) / cost``, the
best lower bound being the largest bound proven for the unrestricted problem on that
instance (from ``milp`` or ``relaxation``; the tree-mode bound is not one, since trees are a
restriction).
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from solvers import METHODS, Parameters, Problem, decide
from solvers.errors import InvalidProblemError
from solvers.examples import random_problem
from solvers.graph import diameter, hop_distances
from solvers.interchange import problem_from_dict, problem_to_dict
from topoctl.worker_watch import exit_with, forkserver_pool, stopped_on_error

__all__ = ["VARIANTS", "InvalidInstanceError", "compare", "compare_problems"]

#: Variant name -> (registered method, options). Method B is ``mst``, Method C ``mst_diameter``.
VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    "greedy_cost": ("greedy", {"candidate_order": "cost"}),
    "greedy_paper": ("greedy", {"candidate_order": "paper"}),
    "milp": ("milp", {}),
    "relaxation": ("relaxation", {}),
    "mst_B": ("mst", {}),
    "mst_diameter_C": ("mst_diameter", {}),
    "milp_tree": ("milp", {"tree": True}),
}

#: Variants whose bound is a valid lower bound on the unrestricted problem.
_BOUNDING = ("milp", "relaxation")


class InvalidInstanceError(InvalidProblemError):
    """A caller's problem that does not validate; ``instance`` names it (its file, say).

    ``field`` and ``message`` are the problem's own error's; the text starts with the name.

    Examples
    --------
    >>> err = InvalidInstanceError("a.json", "links[3]", "unknown node 7")
    >>> str(err), err.field
    ('a.json: links[3]: unknown node 7', 'links[3]')
    """

    def __init__(self, instance: str, field: str, message: str) -> None:
        super().__init__(field, message)
        self.instance = instance
        self.args = (f"{instance}: {field}: {message}",)

    def __reduce__(self) -> tuple[Any, ...]:
        return type(self), (self.instance, self.field, self.message)


@dataclass(frozen=True)
class Job:
    n: int
    diameter_bound: int
    seed: int | None  # None for a caller's problem
    variants: tuple[str, ...]
    time_limit: float
    instance: str = ""  # the row's label: "seed 3", or the caller's name for its problem
    problem: dict[str, Any] | None = None  # a caller's problem in its dict form


def _instance(job: Job) -> tuple[Problem, int]:
    """The job's problem and the hop diameter of its base graph."""
    if job.problem is not None:
        problem = problem_from_dict(job.problem)
        idx = problem.indexed()
        return problem, diameter(hop_distances(idx.n, idx.links))
    assert job.seed is not None
    par = Parameters(diameter_bound=job.diameter_bound, cost_threshold=0.02)
    problem, team = random_problem(job.n, seed=job.seed, diameter_slack=None, parameters=par)
    return problem, diameter(hop_distances(job.n, team.links))


def _run(job: Job) -> list[dict[str, Any]]:
    problem, base_diameter = _instance(job)
    budget = float(problem.parameters.budget)
    margin = float(problem.parameters.budget_margin)
    rows: list[dict[str, Any]] = []
    for name in job.variants:
        method, options = VARIANTS[name]
        if method not in METHODS:
            continue
        opts = dict(options)
        if "time_limit" in METHODS[method].options:
            opts["time_limit"] = job.time_limit
        t0 = time.perf_counter()
        d = decide(problem, method, **opts)
        wall = time.perf_counter() - t0
        rows.append(
            {
                "n": job.n,
                "tau_D": job.diameter_bound,
                "seed": job.seed,
                "instance": job.instance or f"seed {job.seed}",
                "budget": None if math.isinf(budget) else budget,
                "budget_margin": margin,
                "base_diameter": base_diameter,
                "variant": name,
                "status": d.status.value,
                "limit": d.limit.value,
                "cost": d.cost_after_deletion,
                "bound": d.bound,
                "diameter": d.diameter_after_deletion,
                "deleted": len(d.deleted_links),
                # the decision itself, so that a row can be checked without solving again
                "deleted_links": [list(link) for link in d.deleted_links],
                "added_links": [list(link) for link in d.added_links],
                "seconds": wall,
                "build_seconds": d.timings.build,
                "solve_seconds": d.timings.solve,
            }
        )
    bounds = [r["bound"] for r in rows if r["variant"] in _BOUNDING and r["bound"] is not None]
    best = max(bounds) if bounds else None
    for r in rows:
        feasible = r["status"] in ("OPTIMAL", "FEASIBLE")
        r["best_bound"] = best
        r["gap"] = (
            (r["cost"] - best) / max(r["cost"], 1e-9) if best is not None and feasible else None
        )
    return rows


def _warm_up(main_pid: int, variants: tuple[str, ...]) -> None:
    """End with the main process; run every variant once on a tiny team, so no job pays
    the one-time loading.

    The first decision in a process loads numba's cached kernels and the solvers' modules
    (about 16 ms against 2 ms for a greedy decision at N = 20); unwarmed, each worker's first
    job carried it.
    """
    exit_with(main_pid)
    _run(Job(8, 3, 0, variants, 1.0))


def compare(
    sizes: Sequence[int],
    diameter_bounds: Sequence[int],
    seeds: Iterable[int],
    variants: Sequence[str] = tuple(VARIANTS),
    workers: int = 2,
    time_limit: float = 10.0,
) -> list[dict[str, Any]]:
    """Run every variant on every instance; one row per (instance, variant).

    Parameters
    ----------
    sizes : sequence of int
        Team sizes N.
    diameter_bounds : sequence of int
        Diameter bounds tau_D; one above N - 1 is N - 1 (and given twice so, run once).
    seeds : iterable of int
        Seeds of :func:`solvers.examples.random_problem`; one instance per
        (N, tau_D, seed).
    variants : sequence of str
        Names from :data:`VARIANTS` (a variant whose method is not registered is left out).
    workers : int
        Worker processes; each instance runs all its variants in one of them.
    time_limit : float
        Seconds given to each method that takes a ``time_limit``.

    Returns
    -------
    list of dict
        One row per (instance, variant): its status, limit, cost after deletion, bound,
        diameter, deletions and times, the instance's best lower bound and the gap to it
        (None without a bound or a feasible answer); see :func:`summarise`.

    Examples
    --------
    A variant is a registered method with options:

    >>> VARIANTS["greedy_paper"], VARIANTS["milp_tree"]
    (('greedy', {'candidate_order': 'paper'}), ('milp', {'tree': True}))

    Two variants on one instance of 6 robots (not run here: a worker process takes about a
    second to start, importing the solvers):

    >>> rows = compare([6], [3], [0], variants=("greedy_cost", "milp"), workers=1,
    ...                time_limit=1.0)  # doctest: +SKIP
    >>> [(r["variant"], r["status"], round(r["gap"], 3)) for r in rows]  # doctest: +SKIP
    [('greedy_cost', 'FEASIBLE', 0.109), ('milp', 'OPTIMAL', 0.0)]
    """
    # a bound above N - 1 constrains as N - 1 (as decide reads it, and as compare_problems
    # labels it): one cell per bound that differs, not two cells of the same problem
    cells = dict.fromkeys((n, min(tau, max(n - 1, 1))) for n in sizes for tau in diameter_bounds)
    jobs = [Job(n, tau, seed, tuple(variants), time_limit) for n, tau in cells for seed in seeds]
    return _execute(jobs, variants, workers)


def compare_problems(
    problems: Sequence[tuple[str, Problem]],
    variants: Sequence[str] = tuple(VARIANTS),
    workers: int = 2,
    time_limit: float = 10.0,
) -> list[dict[str, Any]]:
    """Run every variant on each of the caller's problems; one row per (problem, variant).

    Parameters
    ----------
    problems : sequence of (str, Problem)
        A name for each problem (its file, say: the rows' ``instance``) and the problem,
        with its own parameters (diameter bound, budget, ...). Each is validated here,
        before any worker starts.
    variants, workers, time_limit
        As for :func:`compare`.

    Returns
    -------
    list of dict
        As for :func:`compare`, with ``seed`` None, ``instance`` the problem's name, ``n``
        its number of nodes and ``tau_D`` its diameter bound (lowered to ``n - 1`` when
        larger, as :func:`solvers.decide` reads it).

    Raises
    ------
    InvalidInstanceError
        For the first problem that does not validate (an :class:`InvalidProblemError`
        whose ``instance`` is its name).
    ValueError
        When two problems have the same name (one would weigh twice in every median).

    Notes
    -----
    Workers start from multiprocessing's fork server, so a script that calls this (or
    :func:`compare`) must guard its entry point with ``if __name__ == "__main__":``.

    Examples
    --------
    >>> from solvers.examples import example_problem
    >>> rows = compare_problems([("example", example_problem())], variants=("greedy_cost",),
    ...                         workers=1)  # doctest: +SKIP
    >>> [(r["instance"], r["n"], r["variant"], r["status"]) for r in rows]  # doctest: +SKIP
    [('example', 20, 'greedy_cost', 'FEASIBLE')]
    """
    jobs = []
    names = [name for name, _ in problems]
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise ValueError(f"problem names must differ; given more than once: {twice}")
    for name, problem in problems:
        try:
            problem.validate()
        except InvalidProblemError as exc:
            raise InvalidInstanceError(name, exc.field, exc.message) from None
        n = len(problem.nodes)
        tau = min(int(problem.parameters.diameter_bound), max(n - 1, 1))
        data = problem_to_dict(problem)
        jobs.append(Job(n, tau, None, tuple(variants), time_limit, name, data))
    return _execute(jobs, variants, workers)


def _execute(jobs: Sequence[Job], variants: Sequence[str], workers: int) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    # forkserver, not fork: a forked child of a process that has run Clarabel (whose thread
    # pool does not survive fork) can deadlock.
    pool = forkserver_pool(workers, _warm_up, (os.getpid(), tuple(variants)))
    with stopped_on_error(pool):  # Ctrl-C or a failed job: the queue is dropped
        # submit, not map: map's iterator cancels the queued jobs when it is interrupted,
        # which races with the broken pool failing them (see stopped_on_error)
        futures = [pool.submit(_run, job) for job in jobs]
        for future in futures:
            rows.extend(future.result())
    return rows
