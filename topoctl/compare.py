"""``topoctl compare``: every method on the same instances, side by side.

Instances are 3-D random geometric teams (:func:`solvers.examples.random_problem`) with a
fixed diameter bound (:func:`compare`), or problems of the caller's own
(:func:`compare_problems`, ``topoctl compare --problems FILE ...``); each instance runs in
its own worker process, all methods on it in turn, so a method's time is measured on an
otherwise identical load. The
gap of a method is ``(cost - best lower bound) / cost``, the best lower bound being the
largest bound proven for the unrestricted problem on that instance (from ``milp`` or
``relaxation``; the tree-mode bound is not one, since trees are a restriction).
"""

from __future__ import annotations

import csv
import multiprocessing
import statistics
import tempfile
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from solvers import METHODS, Parameters, Problem, decide
from solvers.errors import InvalidProblemError
from solvers.examples import random_problem
from solvers.graph import diameter, hop_distances
from solvers.interchange import problem_from_dict, problem_to_dict
from topoctl.run_record import write_strict_json

__all__ = [
    "VARIANTS",
    "compare",
    "compare_problems",
    "format_table",
    "summarise",
    "unwritable",
    "write_results",
]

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
                "base_diameter": base_diameter,
                "variant": name,
                "status": d.status.value,
                "limit": d.limit.value,
                "cost": d.cost_after_deletion,
                "bound": d.bound,
                "diameter": d.diameter_after_deletion,
                "deleted": len(d.deleted_links),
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


def _warm_up(variants: tuple[str, ...]) -> None:
    """Run every variant once on a tiny team, so no job pays the one-time loading.

    The first decision in a process loads numba's cached kernels and the solvers' modules
    (about 16 ms against 2 ms for a greedy decision at N = 20); unwarmed, each worker's first
    job carried it.
    """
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
        Diameter bounds tau_D.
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
    jobs = [
        Job(n, tau, seed, tuple(variants), time_limit)
        for n in sizes
        for tau in diameter_bounds
        for seed in seeds
    ]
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
    InvalidProblemError
        For the first problem that does not validate; the message starts with its name.

    Examples
    --------
    >>> from solvers.examples import example_problem
    >>> rows = compare_problems([("example", example_problem())], variants=("greedy_cost",),
    ...                         workers=1)  # doctest: +SKIP
    >>> [(r["instance"], r["n"], r["variant"], r["status"]) for r in rows]  # doctest: +SKIP
    [('example', 20, 'greedy_cost', 'FEASIBLE')]
    """
    jobs = []
    for name, problem in problems:
        try:
            problem.validate()
        except InvalidProblemError as exc:
            raise InvalidProblemError(f"{name}: {exc.field}", exc.message) from None
        n = len(problem.nodes)
        tau = min(int(problem.parameters.diameter_bound), max(n - 1, 1))
        data = problem_to_dict(problem)
        jobs.append(Job(n, tau, None, tuple(variants), time_limit, name, data))
    return _execute(jobs, variants, workers)


def _execute(jobs: Sequence[Job], variants: Sequence[str], workers: int) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    # forkserver, not fork: a forked child of a process that has run Clarabel (whose thread
    # pool does not survive fork) can deadlock.
    context = multiprocessing.get_context("forkserver")
    with ProcessPoolExecutor(
        max_workers=max(1, workers),
        mp_context=context,
        initializer=_warm_up,
        initargs=(tuple(variants),),
    ) as pool:
        for result in pool.map(_run, jobs):
            rows.extend(result)
    return rows


def summarise(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Medians per (N, tau_D, variant), with status counts.

    Cost, diameter and seconds are medians over every instance (an INFEASIBLE or
    NO_SOLUTION_FOUND row has the cost of what it returned); the gap is the median over the
    instances that have one (a feasible answer and a bound), counted in ``gap_instances``.

    Parameters
    ----------
    rows : sequence of dict
        Rows of :func:`compare` (at least ``n``, ``tau_D``, ``variant``, ``status``,
        ``cost``, ``gap``, ``diameter`` and ``seconds``).

    Returns
    -------
    list of dict
        One entry per (N, tau_D, variant), sorted by them.

    Examples
    --------
    >>> def row(seed, cost, gap, seconds):
    ...     return {"n": 8, "tau_D": 3, "seed": seed, "variant": "greedy_cost",
    ...             "status": "FEASIBLE", "cost": cost, "gap": gap, "diameter": 3,
    ...             "seconds": seconds}
    >>> rows = [row(0, 0.40, 0.10, 0.002), row(1, 0.60, None, 0.004), row(2, 0.50, 0.20, 0.003)]
    >>> s = summarise(rows)[0]
    >>> s["instances"], s["cost"], s["gap_instances"], round(s["gap"], 3), s["statuses"]
    (3, 0.5, 2, 0.15, 'FEASIBLE 3')
    """
    groups: dict[tuple[int, int, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["n"], r["tau_D"], r["variant"]), []).append(r)
    out = []
    for (n, tau, variant), items in sorted(groups.items(), key=lambda kv: kv[0]):
        gaps = [r["gap"] for r in items if r["gap"] is not None]
        statuses: dict[str, int] = {}
        for r in items:
            statuses[r["status"]] = statuses.get(r["status"], 0) + 1
        out.append(
            {
                "n": n,
                "tau_D": tau,
                "variant": variant,
                "instances": len(items),
                "cost": statistics.median(r["cost"] for r in items),
                "gap": statistics.median(gaps) if gaps else None,
                "gap_instances": len(gaps),
                "diameter": statistics.median(r["diameter"] for r in items),
                "seconds": statistics.median(r["seconds"] for r in items),
                "statuses": ", ".join(f"{k} {v}" for k, v in sorted(statuses.items())),
            }
        )
    return out


def format_table(summary: Sequence[dict[str, Any]]) -> str:
    """The summary as a markdown table.

    Parameters
    ----------
    summary : sequence of dict
        Entries of :func:`summarise`.

    Returns
    -------
    str
        A header, a rule and one line per entry; a gap over only some of the instances
        says over how many.

    Examples
    --------
    >>> def row(seed, cost, gap, seconds):
    ...     return {"n": 8, "tau_D": 3, "seed": seed, "variant": "greedy_cost",
    ...             "status": "FEASIBLE", "cost": cost, "gap": gap, "diameter": 3,
    ...             "seconds": seconds}
    >>> rows = [row(0, 0.40, 0.10, 0.002), row(1, 0.60, None, 0.004), row(2, 0.50, 0.20, 0.003)]
    >>> print(format_table(summarise(rows)))
    | N | tau_D | method | instances | cost | gap | diameter | seconds | statuses |
    |---:|---:|---|---:|---:|---:|---:|---:|---|
    | 8 | 3 | greedy_cost | 3 | 0.500 | 15.0% (2 of 3) | 3 | 0.003 | FEASIBLE 3 |
    """
    lines = [
        "| N | tau_D | method | instances | cost | gap | diameter | seconds | statuses |",
        "|---:|---:|---|---:|---:|---:|---:|---:|---|",
    ]
    for s in summary:
        gap = "-" if s["gap"] is None else f"{round(100 * s['gap'], 1) + 0.0:.1f}%"  # no -0.0
        if s["gap"] is not None and s["gap_instances"] < s["instances"]:
            gap += f" ({s['gap_instances']} of {s['instances']})"
        lines.append(
            f"| {s['n']} | {s['tau_D']} | {s['variant']} | {s['instances']} | {s['cost']:.3f} "
            f"| {gap} | {s['diameter']:g} | {s['seconds']:.3f} | {s['statuses']} |"
        )
    return "\n".join(lines)


def unwritable(out: Path) -> str | None:
    """Why ``out.csv`` and ``out.json`` could not be written, or None when they can.

    The folder is created if needed and a temporary file written into it (and removed), so
    that a run can be refused before it starts rather than fail at its end.

    Parameters
    ----------
    out : Path
        The output stem (as for :func:`write_results`).

    Returns
    -------
    str or None
        What went wrong, naming the folder.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     (Path(tmp) / "taken").touch()  # a file where the folder should be
    ...     fine = unwritable(Path(tmp) / "new" / "run")
    ...     refused = unwritable(Path(tmp) / "taken" / "run")
    >>> fine is None, refused.startswith("cannot write into"), refused.endswith("File exists")
    (True, True, True)
    """
    folder = out.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder):
            pass
    except OSError as exc:
        return f"cannot write into {folder}: {exc.strerror or exc}"
    return None


def write_results(
    rows: Sequence[dict[str, Any]], out: Path, run: dict[str, Any] | None = None
) -> tuple[Path, Path]:
    """Write the rows as ``out.csv`` and the run record, rows and summary as ``out.json``.

    ``.csv`` or ``.json`` at the end of ``out`` is dropped; any other dot is part of the name
    (``run.v1`` writes ``run.v1.csv``). The JSON is strict (no NaN or Infinity).

    Parameters
    ----------
    rows : sequence of dict
        Rows of :func:`compare`; the CSV columns are the first row's keys.
    out : Path
        The output stem; missing folders are created.
    run : dict, optional
        The run record (:func:`topoctl.run_record.run_record`), stored as ``"run"``.

    Returns
    -------
    csv_path, json_path : Path

    Raises
    ------
    ValueError
        When a row holds NaN or an infinity (the JSON would not be strict).

    Examples
    --------
    >>> import json
    >>> import tempfile
    >>> def row(seed, cost, gap, seconds):
    ...     return {"n": 8, "tau_D": 3, "seed": seed, "variant": "greedy_cost",
    ...             "status": "FEASIBLE", "cost": cost, "gap": gap, "diameter": 3,
    ...             "seconds": seconds}
    >>> rows = [row(0, 0.40, 0.10, 0.002), row(1, 0.60, None, 0.004), row(2, 0.50, 0.20, 0.003)]
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     csv_path, json_path = write_results(rows, Path(tmp) / "out" / "compare.json")
    ...     header = csv_path.read_text().splitlines()[0]
    ...     saved = json.loads(json_path.read_text())
    >>> csv_path.name, json_path.name, header.split(",")[:4]
    ('compare.csv', 'compare.json', ['n', 'tau_D', 'seed', 'variant'])
    >>> sorted(saved), len(saved["rows"]), saved["summary"][0]["cost"]
    (['rows', 'run', 'summary'], 3, 0.5)
    """
    out.parent.mkdir(parents=True, exist_ok=True)
    stem = out.with_suffix("") if out.suffix in (".csv", ".json") else out
    csv_path, json_path = (stem.with_name(f"{stem.name}{ext}") for ext in (".csv", ".json"))
    with csv_path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["n"])
        writer.writeheader()
        writer.writerows(rows)
    write_strict_json(json_path, {"run": run, "rows": list(rows), "summary": summarise(rows)})
    return csv_path, json_path
