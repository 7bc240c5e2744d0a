"""topoctl compare: every variant on the same instances, with gaps to the best bound."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from topoctl.compare import VARIANTS, compare, format_table, summarise, write_results


def _no_constant(name: str) -> None:
    raise ValueError(f"not strict JSON: {name}")


def _topoctl(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "topoctl", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)


def test_compare_refuses_no_methods_and_an_unwritable_out_before_any_work() -> None:
    res = _topoctl("compare", "--methods", ",")
    assert res.returncode == 2 and "argument --methods" in res.stderr
    # /proc refuses new folders: the error comes at once, not after the whole comparison
    res = _topoctl("compare", "--sizes", "50", "--seeds", "30", "--out", "/proc/nope/x")
    assert res.returncode == 2 and "argument --out" in res.stderr and "|" not in res.stdout


def test_a_gap_over_fewer_instances_than_the_row_says_how_many() -> None:
    rows = [
        {"n": 9, "tau_D": 3, "seed": s, "variant": "v", "status": st, "cost": c, "gap": g,
         "diameter": 3, "seconds": 0.1}
        for s, st, c, g in ((0, "FEASIBLE", 2.0, 0.25), (1, "INFEASIBLE", 5.0, None))
    ]  # fmt: skip
    (summary,) = summarise(rows)
    assert summary["instances"] == 2 and summary["gap_instances"] == 1
    assert "| 25.0% (1 of 2) |" in format_table([summary])


def test_compare_rows_are_consistent() -> None:
    rows = compare([12], [6], range(2), workers=2, time_limit=5.0)
    variants = {r["variant"] for r in rows}
    assert {"greedy_cost", "greedy_paper", "mst_B", "mst_diameter_C"} <= variants
    for r in rows:
        assert r["n"] == 12 and r["tau_D"] == 6
        if r["status"] in ("OPTIMAL", "FEASIBLE") and r["variant"] != "mst_B":
            assert r["diameter"] <= 6
        if r["gap"] is not None:
            assert r["gap"] >= -1e-9
    summary = summarise(rows)
    assert {s["variant"] for s in summary} == variants
    assert all(s["instances"] == 2 for s in summary)


def test_compare_command_writes_csv_and_json(tmp_path: Path) -> None:
    out = tmp_path / "cmp"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "topoctl",
            "compare",
            "--sizes",
            "10",
            "--tau",
            "5",
            "--seeds",
            "1",
            "--methods",
            "greedy_cost,mst_B",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert res.returncode == 0, res.stderr
    assert "| 10 | 5 | greedy_cost |" in res.stdout
    data = json.loads(out.with_suffix(".json").read_text(), parse_constant=_no_constant)
    assert {r["variant"] for r in data["rows"]} == {"greedy_cost", "mst_B"}
    # enough to rerun it: the arguments, the code and the libraries
    run = data["run"]
    assert run["command"] == "topoctl compare"
    assert run["arguments"]["methods"] == ["greedy_cost", "mst_B"]
    assert run["arguments"]["seeds"] == 1 and run["versions"]["numpy"]
    assert out.with_suffix(".csv").read_text().startswith("n,")
    res = subprocess.run(
        [sys.executable, "-m", "topoctl", "compare", "--methods", "simplex"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert res.returncode == 2 and "unknown variant" in res.stderr
    assert "simplex" not in VARIANTS


def test_write_results_keeps_dots_in_the_name(tmp_path: Path) -> None:
    rows = compare([8], [4], range(1), ["greedy_cost"], workers=1, time_limit=1.0)
    written = [write_results(rows, tmp_path / name) for name in ("run.v1", "run.v2", "x.csv")]
    names = sorted(p.name for pair in written for p in pair)
    assert names == ["run.v1.csv", "run.v1.json", "run.v2.csv", "run.v2.json", "x.csv", "x.json"]
