"""A study's numbers: per-group summaries, the paper's tables beside ours, and the files.

Every study writes ``<name>_runs.csv`` (one row per run), ``<name>_summary.csv`` (one row
per (N, tau_D, method)), ``<name>.json`` (the setup, the summary and every run) and
``<name>.md`` (the paper-style table, with the paper's values where it gives them).

"Time" is the time a run spends deciding (the sum of its decision times), which is what
the paper's tables compare; the whole run's wall time (simulation included) is reported
beside it.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import statistics
from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from topoctl.output_files import staged

__all__ = [
    "PAPER",
    "cost_ordering",
    "markdown_table",
    "paired_costs",
    "summarise",
    "write_study",
]

#: The paper's Section V numbers: table1 method -> (cost, time per run [s]); table2 method
#: -> N -> time per run [s]; table3 method -> tau_D -> (time per run [s], cost).
PAPER: dict[str, dict[str, Any]] = {
    "table1": {"A": (2069.3, 0.4), "B": (1572.9, 0.1), "C": (2105.5, 1.4), "D": (2082.9, 0.4)},
    "table2": {
        "A": {20: 0.36, 30: 0.78, 40: 1.81, 50: 4.02, 60: 8.21},
        "B": {20: 0.06, 30: 0.09, 40: 0.14, 50: 0.21, 60: 0.32},
    },
    "table3": {
        "A": {5: (5.2, 5922.9), 10: (4.2, 4107.7), 15: (3.9, 3410.9)},
        "C": {5: (32.8, 6991.4), 10: (57.6, 4814.2), 15: (33.9, 4314.1)},
    },
}

_TABLE1_SETUP = (20, 8)
_TABLE2_TAU = 8  # the paper's Table 2 varies N at tau_D = 8
_TABLE3_N = 50  # and Table 3 varies tau_D at N = 50

#: Summarised record fields: (record field, summary prefix).
_SUMMARISED = (
    ("cost", "cost"),
    ("decision_seconds", "time"),
    ("wall_seconds", "wall"),
    ("broken_links", "broken"),
    ("decisions", "decisions"),
    ("final_real_links", "final_links"),
    ("final_stressed_links", "final_stressed"),
)


def _finite(values: Sequence[Any]) -> list[float]:
    return [float(v) for v in values if v is not None and math.isfinite(float(v))]


def summarise(records: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Mean and median of every summarised field per (N, tau_D, method), in that order.

    Examples
    --------
    >>> rows = [{"n": 8, "tau_D": 4, "method": "A", "cost": c} for c in (1.0, 2.0, 6.0)]
    >>> s = summarise(rows)[0]
    >>> s["runs"], s["cost_mean"], s["cost_median"]
    (3, 3.0, 2.0)
    """
    groups: dict[tuple[int, int, str], list[Mapping[str, Any]]] = {}
    for r in records:
        groups.setdefault((r["n"], r["tau_D"], r["method"]), []).append(r)
    out = []
    for (n, tau, method), items in sorted(groups.items(), key=lambda kv: kv[0]):
        row: dict[str, Any] = {"n": n, "tau_D": tau, "method": method, "runs": len(items)}
        for field, prefix in _SUMMARISED:
            values = _finite([r[field] for r in items if field in r])
            if not values:
                continue
            row[f"{prefix}_mean"] = statistics.fmean(values)
            row[f"{prefix}_median"] = statistics.median(values)
        out.append(row)
    return out


def cost_ordering(costs: Mapping[str, float]) -> str:
    """Methods from cheapest to dearest, e.g. ``"B < A < D < C"``.

    Examples
    --------
    >>> cost_ordering({m: cost for m, (cost, _) in PAPER["table1"].items()})
    'B < A < D < C'
    >>> cost_ordering({"A": 2.0, "B": 1.0, "C": 1.0})
    'B = C < A'
    """
    ranked = sorted(costs, key=lambda m: (costs[m], m))
    # exact ties (B and C often cost the same when the bound does not bind) are "="
    text = ranked[:1]
    for before, method in itertools.pairwise(ranked):
        text += [" = " if costs[method] == costs[before] else " < ", method]
    return "".join(text)


def paired_costs(
    records: Sequence[Mapping[str, Any]], reference: str = "A"
) -> list[dict[str, Any]]:
    """Each method's cost against ``reference`` run by run (run r: the same team for both).

    The runs of a study are paired (every method sees the same team, goals and currents in
    run r), so differences per run say more than differences of means. One row per
    (N, tau_D, method) with the reference present: the mean difference and its standard
    error, the median relative difference and in how many runs the method was cheaper.

    Examples
    --------
    >>> runs = {"A": (10.0, 20.0), "B": (9.0, 22.0)}
    >>> rows = [{"n": 8, "tau_D": 4, "method": m, "run": r, "cost": c}
    ...         for m, costs in runs.items() for r, c in enumerate(costs)]
    >>> p = paired_costs(rows)[0]
    >>> p["method"], p["runs"], p["diff_mean"], p["cheaper_runs"]
    ('B', 2, 0.5, 1)
    """
    costs: dict[tuple[int, int, str], dict[int, float]] = {}
    for r in records:
        costs.setdefault((r["n"], r["tau_D"], r["method"]), {})[int(r["run"])] = float(r["cost"])
    out = []
    for (n, tau, method), runs in sorted(costs.items(), key=lambda kv: kv[0]):
        base = costs.get((n, tau, reference))
        if method == reference or base is None:
            continue
        common = sorted(set(runs) & set(base))
        diff = [runs[k] - base[k] for k in common]
        if not diff:
            continue
        rel = [d / base[k] for d, k in zip(diff, common, strict=True) if base[k] > 0.0]
        se = statistics.stdev(diff) / math.sqrt(len(diff)) if len(diff) > 1 else math.nan
        out.append({
            "n": n, "tau_D": tau, "method": method, "reference": reference, "runs": len(diff),
            "diff_mean": statistics.fmean(diff), "diff_se": se,
            "rel_median": statistics.median(rel) if rel else math.nan,
            "cheaper_runs": sum(d < 0.0 for d in diff),
        })  # fmt: skip
    return out


def _paired_lines(records: Sequence[Mapping[str, Any]], reference: str) -> list[str]:
    rows = [
        [str(p["n"]), str(p["tau_D"]), f"{p['method']} - {reference}", str(p["runs"]),
         _mean_se(p["diff_mean"], p["diff_se"]), f"{100.0 * p['rel_median']:+.2f}%",
         f"{p['cheaper_runs']}/{p['runs']}"]
        for p in paired_costs(records, reference)
    ]  # fmt: skip
    if not rows:
        return []
    header = ["N", "tau_D", "pair", "runs", "mean cost difference ± s.e.", "median relative",
              "method cheaper in"]  # fmt: skip
    return ["", f"Paired against {reference} (same team in run r):", "", *_lines(header, rows)]


def _mean_se(mean: float, se: float) -> str:
    """``mean ± s.e.``; one run has no standard error ("n/a", not "nan")."""
    return f"{mean:+.1f} ± {se:.1f}" if math.isfinite(se) else f"{mean:+.1f} ± n/a (1 run)"


def _f(value: Any, digits: int = 1) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.{digits}f}" if isinstance(value, float) else str(value)


def _t(value: Any) -> str:
    return "-" if value is None else f"{value:.3g}"


def _lines(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out


def _table1(summary: Sequence[Mapping[str, Any]]) -> list[str]:
    paper = PAPER["table1"]
    header = ["Method", "runs", "cost mean", "cost median", "paper cost", "time/run mean [s]",
              "time/run median [s]", "paper time [s]", "wall/run [s]", "broken links"]  # fmt: skip
    groups = sorted({(s["n"], s["tau_D"]) for s in summary})
    several = len(groups) > 1  # then every row says which setup it is
    if several:
        header = ["N", "tau_D", *header]
    rows = []
    for s in summary:
        # The paper's Table 1 is N = 20, tau_D = 8: no paper value beside another setup.
        at_paper = (s["n"], s["tau_D"]) == _TABLE1_SETUP
        cost, time = paper.get(s["method"], (None, None)) if at_paper else (None, None)
        row = [
            s["method"], str(s["runs"]), _f(s.get("cost_mean")), _f(s.get("cost_median")),
            _f(cost), _t(s.get("time_mean")), _t(s.get("time_median")), _t(time),
            _t(s.get("wall_mean")), _f(s.get("broken_mean"), 2),
        ]  # fmt: skip
        rows.append([str(s["n"]), str(s["tau_D"]), *row] if several else row)
    out = [*_lines(header, rows), ""]
    for n, tau in groups:
        ours = {
            s["method"]: s["cost_mean"]
            for s in summary
            if (s["n"], s["tau_D"]) == (n, tau) and "cost_mean" in s
        }
        papers = {m: paper[m][0] for m in ours if m in paper and (n, tau) == _TABLE1_SETUP}
        where = f" at N = {n}, tau_D = {tau}" if several else ""
        line = f"Cost ordering (mean){where}: ours {cost_ordering(ours)}"
        if len(papers) > 1:
            line += f"; paper {cost_ordering(papers)}"
        out.append(line)
    return out


def _blocks(
    summary: Sequence[Mapping[str, Any]],
    key: str,
    label: str,
    block: Any,
    always_label: bool = False,
) -> list[str]:
    """One table per value of ``key`` (``block(value, rows)``), labelled when several."""
    out: list[str] = []
    values = sorted({s[key] for s in summary})
    for value in values:
        if always_label or len(values) > 1:
            out += [*([""] if out else []), f"{label} = {value}:", ""]
        out += block(value, [s for s in summary if s[key] == value])
    return out


def _table2(summary: Sequence[Mapping[str, Any]]) -> list[str]:
    """Time against N, one block per tau_D; the paper's values at its tau_D = 8 only."""
    return _blocks(summary, "tau_D", "tau_D", _table2_block)


def _table2_block(tau: int, part: Sequence[Mapping[str, Any]]) -> list[str]:
    sizes = sorted({s["n"] for s in part})
    by = {(s["method"], s["n"]): s for s in part}
    header = ["Method", *[f"N = {n}" for n in sizes]]
    rows = []
    for m in sorted({s["method"] for s in part}):
        cells = []
        for n in sizes:
            s = by.get((m, n))
            cells.append("-" if s is None else f"{_t(s['time_mean'])} ({_t(s['time_median'])})")
        rows.append([f"{m} (ours, mean (median) s/run)", *cells])
        given = PAPER["table2"].get(m, {}) if tau == _TABLE2_TAU else {}
        if any(n in given for n in sizes):
            rows.append([f"{m} (paper, s/run)", *[_t(given.get(n)) for n in sizes]])
    return _lines(header, rows)


def _table3(summary: Sequence[Mapping[str, Any]]) -> list[str]:
    """Cost and time against tau_D, one block per N; the paper's values at its N = 50 only."""
    return _blocks(summary, "n", "N", _table3_block, always_label=True)


def _table3_block(n: int, part: Sequence[Mapping[str, Any]]) -> list[str]:
    taus = sorted({s["tau_D"] for s in part})
    by = {(s["method"], s["tau_D"]): s for s in part}
    header = ["Method", *[f"tau_D = {t}: {w}" for t in taus for w in ("time [s]", "cost")]]
    rows = []
    for m in sorted({s["method"] for s in part}):
        cells = []
        for t in taus:
            s = by.get((m, t)) or {}
            cells += [_t(s.get("time_mean")), _f(s.get("cost_mean"))]
        rows.append([f"{m} (ours)", *cells])
        given = PAPER["table3"].get(m, {}) if n == _TABLE3_N else {}
        if any(t in given for t in taus):
            paper = [given.get(t, (None, None)) for t in taus]
            rows.append([f"{m} (paper)", *[c for tm, co in paper for c in (_t(tm), _f(co))]])
    return _lines(header, rows)


def _generic(summary: Sequence[Mapping[str, Any]]) -> list[str]:
    header = ["N", "tau_D", "Method", "runs", "cost", "time [s]", "wall [s]", "broken",
              "final links", "final stressed"]  # fmt: skip
    rows = [
        [str(s["n"]), str(s["tau_D"]), s["method"], str(s["runs"]), _f(s.get("cost_mean")),
         _t(s.get("time_mean")), _t(s.get("wall_mean")), _f(s.get("broken_mean"), 2),
         _f(s.get("final_links_mean")), _f(s.get("final_stressed_mean"))]
        for s in summary
    ]  # fmt: skip
    return _lines(header, rows)


def markdown_table(
    study: str,
    summary: Sequence[Mapping[str, Any]],
    records: Sequence[Mapping[str, Any]] = (),
    reference: str = "A",
) -> str:
    """The study's table in markdown, the paper's values beside ours where it gives them.

    With the run ``records``, a table of paired cost differences against ``reference``
    follows (:func:`paired_costs`); table2 compares times only and has none.

    Examples
    --------
    >>> print(markdown_table("table1", [{"n": 20, "tau_D": 8, "method": "B", "runs": 1,
    ...     "cost_mean": 1.0, "cost_median": 1.0}]).splitlines()[2])
    | B | 1 | 1.0 | 1.0 | 1572.9 | - | - | 0.1 | - | - |
    """
    build = {"table1": _table1, "table2": _table2, "table3": _table3}.get(study, _generic)
    lines = build(summary)
    if study != "table2":
        lines += _paired_lines(records, reference)
    lines += _unsolved_lines(records)
    lines += _warning_lines(records)
    return "\n".join(lines)


def _unsolved_lines(records: Sequence[Mapping[str, Any]]) -> list[str]:
    """Which methods had decisions without an answer (INFEASIBLE, NO_SOLUTION_FOUND, ...),
    summed over the runs of each (method, N, tau_D).

    >>> _unsolved_lines([{"method": "C", "n": 8, "tau_D": 4, "decisions": 5, "run": 0,
    ...                   "infeasible_decisions": 5, "skipped_decisions": 0},
    ...                  {"method": "C", "n": 8, "tau_D": 4, "decisions": 5, "run": 1}])[1]
    'Decisions without a valid answer: C at N = 8, tau_D = 4: INFEASIBLE 5 of 10 (in 1 of 2 runs)'
    """
    counted = ("infeasible", "no_solution_found", "numerical_error", "skipped")
    groups: dict[tuple[Any, Any, Any], dict[str, int]] = {}
    for r in records:
        g = groups.setdefault((r["method"], r["n"], r["tau_D"]), {"decisions": 0, "runs": 0})
        g["decisions"] += int(r["decisions"])
        g["runs"] += 1
        hit = False
        for name in counted:
            if r.get(f"{name}_decisions"):
                g[name] = g.get(name, 0) + int(r[f"{name}_decisions"])
                hit = True
        g["hit"] = g.get("hit", 0) + hit
    notes = []
    for (method, n, tau), g in groups.items():
        parts = [f"{name.upper()} {g[name]}" for name in counted if g.get(name)]
        if parts:
            runs = f" (in {g['hit']} of {g['runs']} runs)" if g["runs"] > 1 else ""
            why = " (B ignores the diameter bound by design)" if method == "B" else ""
            notes.append(
                f"{method} at N = {n}, tau_D = {tau}: {', '.join(parts)} of {g['decisions']}"
                f"{runs}{why}"
            )
    return ["", "Decisions without a valid answer: " + "; ".join(notes)] if notes else []


def _warning_lines(records: Sequence[Mapping[str, Any]]) -> list[str]:
    """Say when runs broke links or scored on regions that missed a robot: their numbers
    do not mean what a table of costs suggests.

    >>> _warning_lines([{"method": "A", "broken_links": 2}, {"method": "C", "broken_links": 0},
    ...                 {"method": "C", "broken_links": 1, "regions_missed": 0}])[1]
    'Links broke in 2 of 3 runs (A 1, C 1): a broken link costs nothing afterwards and \
a team it splits skips its later decisions, so these costs do not compare with runs \
without breaks.'
    """
    lines = []
    broken = Counter(r["method"] for r in records if r.get("broken_links"))
    if broken:
        each = ", ".join(f"{method} {count}" for method, count in sorted(broken.items()))
        lines.append(
            f"Links broke in {sum(broken.values())} of {len(records)} runs ({each}): a broken"
            " link costs nothing afterwards and a team it splits skips its later decisions,"
            " so these costs do not compare with runs without breaks."
        )
    misses = [r["region_excess_max"] for r in records if r.get("regions_missed")]
    if misses:
        lines.append(
            f"In {len(misses)} of {len(records)} runs a region missed its robot's true"
            f" position (by up to {max(misses):.3g} m): the estimator's premises do not hold"
            " with these settings, and those decisions were scored on unsound regions."
        )
    return ["", *lines] if lines else []


def _csv(path: Path, rows: Sequence[Mapping[str, Any]]) -> None:
    fields: list[str] = []
    for r in rows:
        fields += [k for k in r if k not in fields]
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)


def _jsonable(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value


def write_study(
    out: Path,
    study: str,
    setup: Mapping[str, Any],
    records: Sequence[Mapping[str, Any]],
    summary: Sequence[Mapping[str, Any]],
    table: str,
) -> list[Path]:
    """Write the study's CSV, JSON and markdown files into ``out``; return their paths."""
    out.mkdir(parents=True, exist_ok=True)
    runs_csv, summary_csv = out / f"{study}_runs.csv", out / f"{study}_summary.csv"
    json_path, md_path = out / f"{study}.json", out / f"{study}.md"
    finals = [runs_csv, summary_csv, json_path, md_path]
    # written beside their names, then moved into place together (a failure, say a full
    # disk at the last file, leaves the previous study's files as they were)
    with staged(finals) as temps:
        _csv(temps[0], records)
        _csv(temps[1], summary)
        doc = {"study": study, "setup": setup, "summary": summary, "runs": records}
        temps[2].write_text(json.dumps(_jsonable(doc), indent=1, allow_nan=False) + "\n")
        temps[3].write_text(f"# {study}\n\n{table}\n", encoding="utf-8")
    return finals
