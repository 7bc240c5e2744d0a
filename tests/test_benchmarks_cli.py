"""The benchmark commands: flag errors, a tiny real run's JSON, and the greedy-gap logic."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from benchmarks.bench_milp import Outcome, greedy_gaps

ROOT = Path(__file__).resolve().parents[1]


def _run(command: list[str], timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, *command], cwd=ROOT, capture_output=True, text=True, timeout=timeout
    )


def _strict_json(text: str) -> Any:
    """Parse JSON, refusing NaN and infinities (which Python's json accepts by default)."""

    def refuse(constant: str) -> Any:
        raise ValueError(f"non-finite number {constant} in the JSON")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize(
    ("command", "flag"),
    [
        (["benchmarks/bench_greedy.py", "--instances", "0"], "--instances"),
        (["benchmarks/bench_greedy.py", "--sizes", "x"], "--sizes"),
        (["benchmarks/bench_greedy.py", "--reference-samples", "0"], "--reference-samples"),
        (["benchmarks/bench_milp.py", "--time-limit", "-1"], "--time-limit"),
        (["benchmarks/bench_milp.py", "--time-limit", "inf"], "--time-limit"),
        (["benchmarks/bench_milp.py", "--seeds", "0"], "--seeds"),
        (["benchmarks/bench_milp.py", "--sizes", "30"], "--sizes"),
        (["benchmarks/bound_study.py", "--seeds", "0,x"], "--seeds"),
        (["benchmarks/bench_kernels.py", "--repeats", "0"], "--repeats"),
        (["-m", "benchmarks.load", "--requests", "0"], "--requests"),
        (["-m", "benchmarks.load", "--rate", "nan"], "--rate"),
        (["-m", "benchmarks.load", "--options", "[1]"], "--options"),
        # found only after the run, with a traceback: minutes of measurements lost
        (["benchmarks/bench_milp.py", "--out", "/dev/null/milp.json"], "--out"),
        (["benchmarks/bench_greedy.py", "--out", "/"], "--out"),
        (["benchmarks/bench_kernels.py", "--out", "/dev/null/k.json"], "--out"),
        (["benchmarks/bound_study.py", "--out", "/"], "--out"),
        (["-m", "benchmarks.load", "--out", "/"], "--out"),
        # exit 1 (a failed target) before, and ftp:// was taken and its errors counted
        (["-m", "benchmarks.load", "--url", "http://10.0.0.1:8000"], "--url"),
        (["-m", "benchmarks.load", "--url", "ftp://127.0.0.1:21"], "--url"),
    ],
)
def test_bad_flag_is_one_line_error(command: list[str], flag: str) -> None:
    done = _run(command)
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    assert done.stdout == ""  # nothing ran before the error (no rows of dashes)
    last = done.stderr.strip().splitlines()[-1]
    assert f"error: argument {flag}:" in last, done.stderr


def test_tiny_milp_run_writes_strict_json_with_its_run_record(tmp_path: Path) -> None:
    out = tmp_path / "milp.json"
    flags = ["--sizes", "20", "--seeds", "1", "--time-limit", "5", "--out", str(out)]
    done = _run(["benchmarks/bench_milp.py", *flags])
    assert done.returncode == 0, done.stderr
    assert "greedy gap to tree" in done.stdout.splitlines()[0]
    document = _strict_json(out.read_text())
    run = document["run"]
    assert run["command"] == "benchmarks/bench_milp.py"
    assert run["arguments"] == {"seeds": 1, "time_limit": 5.0, "sizes": [20], "out": str(out)}
    rows = {row["method"]: row for row in document["rows"]}
    assert set(rows) == {"milp", "milp_tree"}
    assert all(row["n"] == 20 and row["instances"] == 1 for row in rows.values())
    general, tree = rows["milp"], rows["milp_tree"]
    # a tree row never claims the problem's optimum or bound; a general row no tree
    assert tree["greedy_gap_to_optimum"] is None and tree["greedy_gap_to_bound"] is None
    assert general["greedy_gap_to_optimal_tree"] is None
    if tree["statuses"] == {"OPTIMAL": 1}:
        assert tree["greedy_gap_to_optimal_tree"] is not None
    if general["statuses"] == {"OPTIMAL": 1}:
        # the best tree is feasible for the general problem: its cost is >= the optimum,
        # so the greedy is at least as far from the optimum as from the best tree
        gap = general["greedy_gap_to_optimum"]
        assert gap is not None and gap >= -1e-9 and general["greedy_gap_to_bound"] is None
        if tree["greedy_gap_to_optimal_tree"] is not None:
            assert tree["greedy_gap_to_optimal_tree"] <= gap + 1e-9


def test_tree_optimum_above_the_general_optimum_is_not_the_optimum() -> None:
    general = Outcome(tree=False, status="OPTIMAL", objective=8.0, bound=8.0)
    tree = Outcome(tree=True, status="OPTIMAL", objective=9.0, bound=9.0)
    gaps = greedy_gaps(10.0, [general, tree])
    assert gaps["greedy_gap_to_optimum"] == pytest.approx(0.2)
    assert gaps["greedy_gap_to_optimal_tree"] == pytest.approx(0.1)
    assert gaps["greedy_gap_to_bound"] is None


def test_unproven_general_optimum_uses_the_general_bound_not_the_tree() -> None:
    # the tree's optimum (8) and its bound (8) are above the general bound (7): neither is
    # an optimum or a bound of the general problem
    general = Outcome(tree=False, status="FEASIBLE", objective=9.0, bound=7.0)
    tree = Outcome(tree=True, status="OPTIMAL", objective=8.0, bound=8.0)
    gaps = greedy_gaps(10.0, [general, tree])
    assert gaps["greedy_gap_to_optimum"] is None
    assert gaps["greedy_gap_to_bound"] == pytest.approx(0.3)
    assert gaps["greedy_gap_to_optimal_tree"] == pytest.approx(0.2)


def test_best_bound_is_the_largest_over_the_general_methods() -> None:
    milp = Outcome(tree=False, status="FEASIBLE", objective=9.5, bound=6.0)
    relaxation = Outcome(tree=False, status="FEASIBLE", objective=9.0, bound=7.5)
    assert greedy_gaps(10.0, [milp, relaxation])["greedy_gap_to_bound"] == pytest.approx(0.25)
    proven = Outcome(tree=False, status="OPTIMAL", objective=8.0, bound=8.0)
    gaps = greedy_gaps(10.0, [milp, proven])
    assert gaps["greedy_gap_to_optimum"] == pytest.approx(0.2)
    assert gaps["greedy_gap_to_bound"] is None


def test_unproven_tree_and_nothing_known() -> None:
    tree = Outcome(tree=True, status="FEASIBLE", objective=8.0, bound=7.0)
    assert greedy_gaps(10.0, [tree]) == dict.fromkeys(
        ("greedy_gap_to_optimum", "greedy_gap_to_bound", "greedy_gap_to_optimal_tree")
    )
    assert all(v is None for v in greedy_gaps(10.0, []).values())


_values = st.one_of(st.none(), st.floats(0.0, 20.0))
_outcomes = st.lists(
    st.builds(
        Outcome,
        tree=st.booleans(),
        status=st.sampled_from(["OPTIMAL", "FEASIBLE", "INFEASIBLE"]),
        objective=_values,
        bound=_values,
    ),
    max_size=5,
)


@given(greedy_cost=st.floats(0.5, 20.0), outcomes=_outcomes)
def test_tree_and_general_outcomes_do_not_mix(greedy_cost: float, outcomes: list[Outcome]) -> None:
    gaps = greedy_gaps(greedy_cost, outcomes)
    general = [o for o in outcomes if not o.tree]
    trees = [o for o in outcomes if o.tree]
    without_trees = greedy_gaps(greedy_cost, general)
    assert gaps["greedy_gap_to_optimum"] == without_trees["greedy_gap_to_optimum"]
    assert gaps["greedy_gap_to_bound"] == without_trees["greedy_gap_to_bound"]
    only_trees = greedy_gaps(greedy_cost, trees)
    assert gaps["greedy_gap_to_optimal_tree"] == only_trees["greedy_gap_to_optimal_tree"]
    proven = any(o.status == "OPTIMAL" and o.objective is not None for o in general)
    assert (gaps["greedy_gap_to_optimum"] is not None) == proven
    if proven:
        assert gaps["greedy_gap_to_bound"] is None


def test_kernel_benchmark_times_both_backends_and_writes_strict_json(tmp_path: Path) -> None:
    out = tmp_path / "kernels.json"
    flags = ["--kernels", "all_pairs_bfs,decremental", "--sizes", "20", "--repeats", "1"]
    done = _run(["benchmarks/bench_kernels.py", *flags, "--out", str(out)])
    assert done.returncode == 0, done.stderr
    document = _strict_json(out.read_text())
    assert document["run"]["command"] == "benchmarks/bench_kernels.py"
    rows = document["rows"]
    assert [(r["kernel"], r["n"]) for r in rows] == [("all_pairs_bfs", 20), ("decremental", 20)]
    for row in rows:
        assert row["numba_ms"] > 0 and row["numpy_ms"] > 0
        assert row["numpy_over_numba"] == pytest.approx(row["numpy_ms"] / row["numba_ms"])
    refused = _run(["benchmarks/bench_kernels.py", "--kernels", "nope"])
    assert refused.returncode == 2 and "Traceback" not in refused.stderr
    assert "--kernels" in refused.stderr.strip().splitlines()[-1]
