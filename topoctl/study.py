"""``topoctl study``: the paper's Section V experiments, rerun and extended.

=========  ============================================================================
table1     N = 20, tau_D = 8, methods A-D: cumulative cost and time per run
table2     tau_D = 8, N = 20..60, methods A and B: time per run (100 decisions a run)
table3     N = 50, tau_D = 5, 10, 15, methods A and C: time and cost (100 decisions a run)
figure2    one run per method: the final graph and the links over time, as PNGs
=========  ============================================================================

Every default is the paper's setup (runs, N, tau_D, methods, run length); the constants
the paper does not give are :class:`sim.config.SimConfig`'s (change any with ``--set
name=value``). Methods ``milp`` and ``relaxation`` decide in Method A's place. The runs go
to local worker processes, or to a Dask cluster with ``--scheduler``; ``--via`` sends
every decision through the HTTP service. Neither changes a result: see :mod:`topoctl.study_exec`.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from topoctl.arguments import (
    Accumulate,
    UsageError,
    int_at_least,
    int_list,
    name_list,
    name_value,
)
from topoctl.output_files import unwritable_folder
from topoctl.run_record import run_record
from topoctl.study_exec import RunJob, execute, run_job
from topoctl.study_report import markdown_table, summarise, write_study

__all__ = ["METHODS", "STUDIES", "StudyOutcome", "StudySpec", "add_parser", "run", "run_study"]

#: Simulator methods a study can run.
METHODS = ("A", "B", "C", "D", "milp", "relaxation")


@dataclasses.dataclass(frozen=True)
class StudySpec:
    """A study's defaults: team sizes, diameter bounds, methods, runs and run length.

    ``decisions`` sets the run length to that many decision periods; ``None`` keeps the
    configuration's ``steps`` (3000, the paper's Table 1 and Figure 2 runs).
    """

    sizes: tuple[int, ...]
    taus: tuple[int, ...]
    methods: tuple[str, ...]
    runs: int
    decisions: int | None
    summary: str


STUDIES: dict[str, StudySpec] = {
    "table1": StudySpec((20,), (8,), ("A", "B", "C", "D"), 1000, None, "cost and time, N = 20"),
    "table2": StudySpec((20, 30, 40, 50, 60), (8,), ("A", "B"), 100, 100, "time against N"),
    "table3": StudySpec((50,), (5, 10, 15), ("A", "C"), 10, 100, "cost and time against tau_D"),
    "figure2": StudySpec((20,), (8,), ("A", "B", "C", "D"), 1, None, "one run per method"),
}


@dataclasses.dataclass
class StudyOutcome:
    """What :func:`run_study` produced.

    Attributes
    ----------
    records : list of dict
        One per run, sorted by (N, tau_D, method, run).
    summary : list of dict
        Means and medians per (N, tau_D, method).
    table : str
        The markdown table.
    files : list of Path
        Every file written.
    seconds : float
        Wall time of the whole study.
    """

    records: list[dict[str, Any]]
    summary: list[dict[str, Any]]
    table: str
    files: list[Path]
    seconds: float


def _config_dicts(
    base: Mapping[str, Any], sizes: Sequence[int], taus: Sequence[int], steps: int | None,
    decisions: int | None,
) -> dict[tuple[int, int], dict[str, Any]]:  # fmt: skip
    from sim.config import SimConfig

    out = {}
    for n in sizes:
        for tau in taus:
            values = {**base, "n_robots": int(n), "diameter_bound": int(tau)}
            if steps is not None:
                values["steps"] = int(steps)
            elif decisions is not None:
                values["steps"] = int(decisions) * int(values["decision_period"])
            # validate now, in this process, rather than in every worker
            out[(n, tau)] = SimConfig.from_dict(values).to_dict()
    return out


def _check_scheduler(address: str) -> None:
    """Refuse a Dask scheduler address Dask cannot parse, before any work (it raised a
    ValueError with a traceback once the runs were built)."""
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(address)
        if scheme in ("tcp", "tls"):
            parse_host_port(location)
    except ValueError as exc:
        raise UsageError(
            f"--scheduler: {address!r} is not a Dask scheduler address ({exc}); expected"
            " tcp://host:port"
        ) from None


def run_study(
    study: str,
    *,
    runs: int | None = None,
    sizes: Sequence[int] | None = None,
    taus: Sequence[int] | None = None,
    methods: Sequence[str] | None = None,
    steps: int | None = None,
    seed: int = 0,
    workers: int = 1,
    scheduler: str | None = None,
    via: str | None = None,
    overrides: Mapping[str, Any] | None = None,
    out: Path | None = None,
    progress: bool = True,
) -> StudyOutcome:
    """Run a study and (if ``out`` is given) write its files there.

    Parameters
    ----------
    study : str
        A key of :data:`STUDIES`.
    runs, sizes, taus, methods, steps
        Override the study's defaults (``steps`` overrides its run length).
    seed : int
        Run ``r`` is seeded from ``(seed, r)``, the same for every method.
    workers, scheduler
        Local worker processes, or a Dask scheduler address (see :func:`execute`).
    via : str or None
        Base URL of a loopback ``topoctl serve`` to take every decision through.
    overrides : mapping
        Simulation constants replacing :class:`sim.config.SimConfig`'s defaults.

    Examples
    --------
    >>> outcome = run_study("table1", runs=1, sizes=[6], methods=["B"], steps=80,
    ...                     progress=False)
    >>> [(r["method"], r["n"], r["run"]) for r in outcome.records]
    [('B', 6, 0)]
    """
    from sim.config import SimConfig

    spec = STUDIES[study]
    chosen = tuple(methods or spec.methods)
    unknown = [m for m in chosen if m not in METHODS]
    if unknown:
        raise UsageError(f"unknown method(s) {unknown}; known: {list(METHODS)}")
    if via is not None:
        from topoctl.study_http import check_loopback_url

        via = check_loopback_url(via)
    if scheduler is not None:
        _check_scheduler(scheduler)
    # the study sets these itself (per run group); an override would be silently lost
    for name, flag in (("n_robots", "--n"), ("diameter_bound", "--tau"), ("steps", "--steps")):
        if name in (overrides or {}):
            raise UsageError(f"--set {name}: the study sets it; use {flag} instead")
    base = {**SimConfig().to_dict(), **dict(overrides or {})}
    configs = _config_dicts(base, sizes or spec.sizes, taus or spec.taus, steps, spec.decisions)
    n_runs = spec.runs if runs is None else runs
    figure = study == "figure2"
    if figure and (n_runs != 1 or len(configs) != 1):
        raise UsageError("figure2 draws one run per method: one N, one tau_D and --runs 1")
    jobs = [
        RunJob(config, method, run, seed, via, keep_result=figure)
        for (_, _), config in sorted(configs.items())
        for method in chosen
        for run in range(n_runs)
    ]
    start = time.perf_counter()
    # every file is written at the end: a folder that cannot take them is refused first
    problem = None if out is None else unwritable_folder(out)
    if problem:
        raise UsageError(f"--out: {problem}")
    step_counts = [int(j.config["steps"]) for j in jobs]  # the progress bar's units
    outputs = execute(run_job, jobs, workers, scheduler, progress, step_counts, study, "step")
    seconds = time.perf_counter() - start
    order = {m: k for k, m in enumerate(METHODS)}
    records = sorted(
        (o["record"] for o in outputs),
        key=lambda r: (r["n"], r["tau_D"], order[r["method"]], r["run"]),
    )
    summary = summarise(records)
    table = markdown_table(study, summary, records)
    if steps is not None:  # the paper's columns are for its full runs, not these
        table += (
            f"\n\nThese runs have {steps} steps each: the paper's values beside them are for"
            " the paper's full runs."
        )
    files: list[Path] = []
    if out is not None:
        setup = {
            "study": study,
            "runs": n_runs,
            "sizes": sorted({n for n, _ in configs}),
            "taus": sorted({t for _, t in configs}),
            "methods": list(chosen),
            "seed": seed,
            "workers": workers,
            "scheduler": scheduler,
            "via": via,
            "seconds": seconds,
            "configs": [configs[k] for k in sorted(configs)],
        }  # fmt: skip  (python, machine and cpus: in the run record)
        setup["run"] = run_record(
            f"topoctl study {study}",
            {"runs": runs, "sizes": sizes, "taus": taus, "methods": methods, "steps": steps,
             "seed": seed, "workers": workers, "scheduler": scheduler, "via": via,
             "overrides": dict(overrides or {})},
        )  # fmt: skip
        files = write_study(out, study, setup, records, summary, table)
        if figure:
            from topoctl.study_figure import write_figures

            results = [o["result"] for o in outputs]
            files += write_figures(out, [j.method for j in jobs], results, configs)
    return StudyOutcome(records, summary, table, files, seconds)


#: The largest team a study simulates (as ``compare --sizes``).
MAX_TEAM = 2000


def _shown(value: Any) -> str:
    return ",".join(map(str, value)) if isinstance(value, tuple) else str(value)


def _folder(text: str) -> Path:
    if not text.strip():  # Path("") is the current folder: say so rather than write there
        raise argparse.ArgumentTypeError("an empty folder name; give '.' for this folder")
    return Path(text)


def add_parser(sub: Any) -> None:
    """Add the ``study`` subcommand to an argparse subparsers object."""
    p = sub.add_parser(
        "study",
        help="rerun the paper's Section V experiments (tables 1-3, figure 2)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )

    def each(field: Callable[[StudySpec], Any]) -> str:
        """The experiments' defaults of one flag, for its help."""
        return "; ".join(f"{name} {_shown(field(spec))}" for name, spec in STUDIES.items())

    p.add_argument("name", choices=sorted(STUDIES), help="which experiment")
    runs = each(lambda s: s.runs)
    p.add_argument("--runs", type=int_at_least(1), default=None,
                   help=f"runs per (N, tau, method) (default: {runs})")  # fmt: skip
    # repeated list flags join (argparse would keep the last one only); the simulator's
    # team of N robots grows as N^2 per step: capped as compare's --sizes
    p.add_argument("--n", type=int_list(2, MAX_TEAM), default=None, action=Accumulate,
                   help=f"comma-separated team sizes 2 <= N <= {MAX_TEAM} (default:"
                   f" {each(lambda s: s.sizes)})")  # fmt: skip
    taus = each(lambda s: s.taus)
    p.add_argument("--tau", type=int_list(1), default=None, action=Accumulate,
                   help=f"comma-separated bounds tau_D (default: {taus})")  # fmt: skip
    p.add_argument(
        "--methods",
        type=name_list(METHODS, "method"),
        action=Accumulate,
        default=None,
        help=f"comma-separated, from {','.join(METHODS)} (default: {each(lambda s: s.methods)})",
    )
    p.add_argument(
        "--steps",
        type=int_at_least(1),
        default=None,
        help="steps per run (default: the configuration's 3000 steps, or 100 decision periods"
        f" for {', '.join(n for n, s in STUDIES.items() if s.decisions)})",
    )
    p.add_argument(
        "--seed", type=int_at_least(0), default=0, help="seed of the study (run r: (seed, r))"
    )
    p.add_argument(
        "--workers",
        type=int_at_least(1),
        default=os.cpu_count() or 1,
        help="worker processes (default: the CPU count, %(default)s here)",
    )
    p.add_argument("--scheduler", default=None, help="Dask scheduler address, tcp://host:port")
    p.add_argument(
        "--via",
        default=None,
        help="decide through the service at http://127.0.0.1:PORT (methods B and C reuse a"
        " repeated problem's decision without asking; --set reuse_decisions=false asks every"
        " time)",
    )
    p.add_argument(
        "--set", dest="overrides", action="append", type=name_value, metavar="NAME=VALUE",
        help="a simulation constant of sim.config.SimConfig (repeatable)",
    )  # fmt: skip
    p.add_argument("--out", type=_folder, default=None, help="folder (default study-results/NAME)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    """Run the study the parsed ``args`` describe; print its table and files."""
    out = args.out if args.out is not None else Path("study-results") / args.name
    names = [name for name, _ in args.overrides or []]
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:  # the last value would win without a word
        print(f"topoctl: error: argument --set: {twice[0]} given more than once", file=sys.stderr)
        return 2
    try:
        outcome = run_study(
            args.name, runs=args.runs, sizes=args.n, taus=args.tau, methods=args.methods,
            steps=args.steps, seed=args.seed, workers=args.workers, scheduler=args.scheduler,
            via=args.via, overrides=dict(args.overrides or []), out=out,
            progress=not args.no_progress,
        )  # fmt: skip
    except UsageError as exc:
        print(f"topoctl: error: {exc}", file=sys.stderr)
        return 2
    print(outcome.table)
    print(f"\n{len(outcome.records)} runs in {outcome.seconds:.1f} s")
    for path in outcome.files:
        print(f"wrote {path}")
    return 0
