"""What ``topoctl compare`` prints and writes: the summary table, the CSV and the JSON.

Generated instances are summarised per (N, tau_D, variant), as medians over their seeds; a
caller's problems (rows whose ``seed`` is None) per problem, in the order given, since
two files of the same size may pose quite different problems (another budget, another
bound).
"""

from __future__ import annotations

import csv
import json
import os
import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from topoctl.output_files import staged, unwritable_folder
from topoctl.run_record import write_strict_json

__all__ = ["format_table", "output_paths", "summarise", "unwritable", "write_results"]


def summarise(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Medians per (N, tau_D, variant), or per (problem, variant), with status counts.

    Cost, diameter and seconds are medians over every instance (an INFEASIBLE or
    NO_SOLUTION_FOUND row has the cost of what it returned); the gap is the median over the
    instances that have one (a feasible answer and a bound), counted in ``gap_instances``.
    Rows of a caller's problems (``seed`` None) are not merged: each problem keeps its own
    entries, with its ``instance`` name and ``budget``, in the order of the rows.

    Parameters
    ----------
    rows : sequence of dict
        Rows of :func:`~topoctl.compare.compare` or :func:`~topoctl.compare.compare_problems`
        (at least ``n``, ``tau_D``, ``variant``, ``status``, ``cost``, ``gap``,
        ``diameter`` and ``seconds``).

    Returns
    -------
    list of dict
        One entry per group; ``instance`` and ``budget`` are None for generated instances.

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
    groups: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for r in rows:
        own = r.get("seed") is None and "instance" in r
        key = (r["instance"] if own else "", r["n"], r["tau_D"], r["variant"])
        groups.setdefault(key, []).append(r)
    keys = list(groups)
    if not any(k[0] for k in keys):  # generated instances: sorted by N, tau_D, variant
        keys.sort()
    out = []
    for key in keys:
        items = groups[key]
        instance, n, tau, variant = key
        gaps = [r["gap"] for r in items if r["gap"] is not None]
        statuses: dict[str, int] = {}
        for r in items:
            statuses[r["status"]] = statuses.get(r["status"], 0) + 1
        out.append(
            {
                "instance": instance or None,
                "budget": items[0].get("budget") if instance else None,
                "budget_margin": items[0].get("budget_margin") if instance else None,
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

    *cost* and *diameter* are those of the kept graph E - E_d (after deletion, before the
    additions). A caller's problems get two more columns, their name and budget.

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
    >>> rows = [{"n": 8, "tau_D": 3, "seed": seed, "variant": "greedy_cost", "status": "FEASIBLE",
    ...          "cost": cost, "gap": gap, "diameter": 3, "seconds": seconds}
    ...         for seed, cost, gap, seconds in
    ...         ((0, 0.40, 0.10, 0.002), (1, 0.60, None, 0.004), (2, 0.50, 0.20, 0.003))]
    >>> print(format_table(summarise(rows)))
    | N | tau_D | method | instances | cost | gap | diameter | seconds | statuses |
    |---:|---:|---|---:|---:|---:|---:|---:|---|
    | 8 | 3 | greedy_cost | 3 | 0.500 | 15.0% (2 of 3) | 3 | 0.003 | FEASIBLE 3 |
    >>> mine = dict(rows[0], seed=None, gap=None, instance="a.json", budget=None)
    >>> print(format_table(summarise([mine])).splitlines()[2])
    | a.json | - | 8 | 3 | greedy_cost | 1 | 0.400 | - | 3 | 0.002 | FEASIBLE 1 |
    """
    own = any(s.get("instance") for s in summary)
    head = "| N | tau_D | method | instances | cost | gap | diameter | seconds | statuses |"
    rule = "|---:|---:|---|---:|---:|---:|---:|---:|---|"
    lines = ["| instance | budget " + head, "|---|---:" + rule] if own else [head, rule]
    for s in summary:
        gap = "-" if s["gap"] is None else f"{round(100 * s['gap'], 1) + 0.0:.1f}%"  # no -0.0
        if s["gap"] is not None and s["gap_instances"] < s["instances"]:
            gap += f" ({s['gap_instances']} of {s['instances']})"
        first = ""
        if own:
            # a pipe in a file name would split the markdown cell
            name = str(s.get("instance") or "-").replace("|", "\\|")
            first = f"| {name} | {_budget(s)} "
        lines.append(
            f"{first}| {s['n']} | {s['tau_D']} | {s['variant']} | {s['instances']} "
            f"| {s['cost']:.3f} | {gap} | {s['diameter']:g} | {s['seconds']:.3f} "
            f"| {s['statuses']} |"
        )
    return "\n".join(lines)


def _budget(entry: dict[str, Any]) -> str:
    """The budget cell: ``C``, or ``C - delta`` when a margin is subtracted from it."""
    if entry.get("budget") is None:
        return "-"
    margin = entry.get("budget_margin") or 0.0
    return f"{entry['budget']:.10g}" + (f" - {margin:.10g}" if margin else "")


def output_paths(out: Path) -> tuple[Path, Path]:
    """``out.csv`` and ``out.json``; ``.csv`` or ``.json`` at the end of ``out`` is dropped.

    Any other dot is part of the name: ``run.v1`` gives ``run.v1.csv`` and ``run.v1.json``.

    >>> [p.name for p in output_paths(Path("res/run.v1"))]
    ['run.v1.csv', 'run.v1.json']
    >>> [p.name for p in output_paths(Path("res/run.json"))]
    ['run.csv', 'run.json']
    """
    stem = out.with_suffix("") if out.suffix in (".csv", ".json") else out
    csv_path, json_path = (stem.with_name(f"{stem.name}{ext}") for ext in (".csv", ".json"))
    return csv_path, json_path


def unwritable(out: Path) -> str | None:
    """Why ``out.csv`` and ``out.json`` could not be written, or None when they can.

    A temporary file is written (and removed) in the folder, or in its nearest existing
    ancestor when the folder is still to be made (nothing is created: a refused run leaves
    no empty folders behind), and either file that exists already must be a writable file,
    so that a run can be refused before it starts rather than fail at its end.

    Parameters
    ----------
    out : Path
        The output stem (as for :func:`write_results`).

    Returns
    -------
    str or None
        What went wrong, naming the folder or the file.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     (Path(tmp) / "taken").touch()  # a file where the folder should be
    ...     (Path(tmp) / "run.json").mkdir()  # a folder where the JSON should be
    ...     fine = unwritable(Path(tmp) / "new" / "run")
    ...     refused = unwritable(Path(tmp) / "taken" / "run")
    ...     folder = unwritable(Path(tmp) / "run")
    >>> fine is None, refused.startswith("cannot write into"), refused.endswith("not a folder")
    (True, True, True)
    >>> folder.endswith("run.json: it is a directory")
    True
    """
    problem = unwritable_folder(out.parent)
    if problem:
        return problem
    for path in output_paths(out):
        if path.is_dir():
            return f"cannot write {path}: it is a directory"
        if path.exists() and not os.access(path, os.W_OK):
            return f"cannot write {path}: not writable"
    return None


def write_results(
    rows: Sequence[dict[str, Any]], out: Path, run: dict[str, Any] | None = None
) -> tuple[Path, Path]:
    """Write the rows as ``out.csv`` and the run record, rows and summary as ``out.json``.

    The names are :func:`output_paths`'s. The JSON is strict (no NaN or Infinity).

    Parameters
    ----------
    rows : sequence of dict
        Rows of :func:`~topoctl.compare.compare`; the CSV columns are the first row's keys.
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
    >>> rows = [{"n": 8, "tau_D": 3, "seed": seed, "variant": "greedy_cost", "status": "FEASIBLE",
    ...          "cost": cost, "gap": gap, "diameter": 3, "seconds": seconds}
    ...         for seed, cost, gap, seconds in
    ...         ((0, 0.40, 0.10, 0.002), (1, 0.60, None, 0.004), (2, 0.50, 0.20, 0.003))]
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
    csv_path, json_path = output_paths(out)
    # written beside their names, then moved into place together: a failure leaves the
    # previous run's pair as it was, neither half-written files nor one file of each run
    with staged([csv_path, json_path]) as (csv_tmp, json_tmp):
        with csv_tmp.open("w", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["n"])
            writer.writeheader()
            # list cells (the deleted and added links) as JSON text, not Python's repr
            writer.writerows(
                {k: json.dumps(v) if isinstance(v, list) else v for k, v in row.items()}
                for row in rows
            )
        write_strict_json(json_tmp, {"run": run, "rows": list(rows), "summary": summarise(rows)})
    return csv_path, json_path
