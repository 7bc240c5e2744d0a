"""topoctl compare: every variant on the same instances, with gaps to the best bound."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from topoctl.compare import VARIANTS, compare, summarise, write_results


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
    data = json.loads(out.with_suffix(".json").read_text())
    assert {r["variant"] for r in data["rows"]} == {"greedy_cost", "mst_B"}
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
