"""topoctl compare: every variant on the same instances, with gaps to the best bound."""

from __future__ import annotations

import csv
import hashlib
import json
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from solvers import Parameters, Problem, decide
from solvers.errors import InvalidProblemError
from solvers.examples import random_problem
from solvers.interchange import problem_to_dict
from topoctl.compare import VARIANTS, InvalidInstanceError, compare, compare_problems
from topoctl.compare_report import format_table, summarise, write_results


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


def test_rows_carry_the_decision_and_a_bound_past_n_minus_1_is_one_cell() -> None:
    # A reviewer could not check a row without solving again (it had the number of
    # deleted links only); and tau_D = 5 and 10 on 6 robots were two cells of one problem.
    rows = compare([6], [5, 10], [0], variants=("greedy_cost", "milp"), workers=1)
    assert [(r["tau_D"], r["variant"]) for r in rows] == [(5, "greedy_cost"), (5, "milp")]
    par = Parameters(diameter_bound=5, cost_threshold=0.02)
    problem, _ = random_problem(6, seed=0, diameter_slack=None, parameters=par)
    for r, method in zip(rows, ("greedy", "milp"), strict=True):
        d = decide(problem, method, **({"time_limit": 10.0} if method == "milp" else {}))
        assert r["deleted_links"] == [list(link) for link in d.deleted_links]
        assert r["added_links"] == [list(link) for link in d.added_links]
        assert r["deleted"] == len(r["deleted_links"]) and r["cost"] == d.cost_after_deletion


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
    # the links in the CSV are JSON text, the same lists as the JSON's
    with out.with_suffix(".csv").open(newline="") as fh:
        cells = [
            (json.loads(r["deleted_links"]), json.loads(r["added_links"]))
            for r in csv.DictReader(fh)
        ]
    assert cells == [(r["deleted_links"], r["added_links"]) for r in data["rows"]]
    assert any(deleted for deleted, _ in cells)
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


def _own_problems() -> list[tuple[str, Problem]]:
    """Two problems of a caller's own: their bounds differ, one above n - 1."""
    ten, _ = random_problem(10, 2, diameter_slack=None, parameters=Parameters(diameter_bound=30))
    twelve, _ = random_problem(12, 5, diameter_slack=None, parameters=Parameters(diameter_bound=5))
    return [("ten.json", ten), ("twelve.json", twelve)]


def test_compare_problems_runs_every_variant_on_each_problem_as_decide_does() -> None:
    problems = _own_problems()
    variants = ("greedy_cost", "milp", "mst_diameter_C")
    rows = compare_problems(problems, variants, workers=2, time_limit=20.0)
    assert [(r["instance"], r["variant"]) for r in rows] == [
        (name, v) for name, _ in problems for v in variants
    ]
    for name, problem in problems:
        mine = {r["variant"]: r for r in rows if r["instance"] == name}
        n = len(problem.nodes)
        for variant, r in mine.items():
            method, options = VARIANTS[variant]
            d = decide(problem, method, **options)
            assert r["n"] == n and r["seed"] is None
            # the bound as decide reads it: 30 on 10 nodes is 9
            assert r["tau_D"] == min(problem.parameters.diameter_bound, n - 1)
            assert r["status"] == d.status.value
            assert r["cost"] == pytest.approx(d.cost_after_deletion, rel=1e-9)
        assert mine["milp"]["status"] == "OPTIMAL" and mine["milp"]["gap"] == pytest.approx(0)
        assert mine["greedy_cost"]["gap"] >= -1e-9
        assert mine["greedy_cost"]["best_bound"] == pytest.approx(mine["milp"]["bound"])
    assert {(s["n"], s["tau_D"]) for s in summarise(rows)} == {(10, 9), (12, 5)}


def test_compare_problems_names_the_problem_that_does_not_validate() -> None:
    good, _ = random_problem(6, seed=0)
    bad = replace(good, central_node=99)
    with pytest.raises(InvalidProblemError, match=r"^second\.json: central_node") as info:
        compare_problems([("first.json", good), ("second.json", bad)], ("greedy_cost",))
    assert isinstance(info.value, InvalidInstanceError)
    assert (info.value.instance, info.value.field) == ("second.json", "central_node")
    with pytest.raises(ValueError, match=re.escape("given more than once: ['first.json']")):
        compare_problems([("first.json", good), ("first.json", good)], ("greedy_cost",))


def test_compare_command_on_problem_files(tmp_path: Path) -> None:
    files = []
    for name, problem in _own_problems():
        path = tmp_path / name
        path.write_text(json.dumps(problem_to_dict(problem)), encoding="utf-8")
        files.append(str(path))
    out = tmp_path / "own"
    res = _topoctl(
        "compare", "--problems", *files, "--methods", "greedy_cost,mst_B", "--out", str(out),
        timeout=300,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert "| 10 | 9 | greedy_cost | 1 |" in res.stdout
    assert "| 12 | 5 | mst_B | 1 |" in res.stdout
    data = json.loads(out.with_suffix(".json").read_text(), parse_constant=_no_constant)
    assert [r["instance"] for r in data["rows"]] == [files[0]] * 2 + [files[1]] * 2
    assert data["run"]["arguments"]["problems"] == files
    assert data["run"]["arguments"]["sizes"] is None
    header = out.with_suffix(".csv").read_text().splitlines()[0].split(",")
    assert header[:4] == ["n", "tau_D", "seed", "instance"]


def test_compare_command_refuses_bad_problem_files_before_any_work(tmp_path: Path) -> None:
    good = tmp_path / "good.json"
    good.write_text(json.dumps(problem_to_dict(random_problem(6, seed=0)[0])), encoding="utf-8")
    res = _topoctl("compare", "--problems", str(good), "--tau", "5")
    assert res.returncode == 2 and "argument --tau: not allowed with --problems" in res.stderr
    broken = tmp_path / "broken.json"
    broken.write_text('{"nodes": [0, 1], "links": [[0, 1]]}', encoding="utf-8")
    res = _topoctl("compare", "--problems", str(good), str(broken))
    assert res.returncode == 2 and f"{broken}: central_node: missing field" in res.stderr
    assert "|" not in res.stdout
    res = _topoctl("compare", "--problems", str(tmp_path / "missing.json"))
    assert res.returncode == 2 and "missing.json" in res.stderr


def test_each_problem_file_keeps_its_own_table_lines_budget_and_hash(tmp_path: Path) -> None:
    # two problems of the same N and tau_D, one with a budget: never merged into one median
    team, _ = random_problem(10, 2, diameter_slack=None, parameters=Parameters(diameter_bound=6))
    tight = replace(team, parameters=Parameters(diameter_bound=6, budget=0.25))
    paths = []
    for name, problem in (("free.json", team), ("tight.json", tight)):
        path = tmp_path / name
        path.write_text(json.dumps(problem_to_dict(problem)), encoding="utf-8")
        paths.append(path)
    out = tmp_path / "res"
    res = _topoctl(
        "compare", "--problems", *map(str, paths), "--methods", "greedy_cost", "--workers", "1",
        "--out", str(out), timeout=300,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    lines = [line for line in res.stdout.splitlines() if "greedy_cost" in line]
    assert len(lines) == 2
    assert lines[0].startswith(f"| {paths[0]} | - | 10 | 6 | greedy_cost | 1 |")
    assert lines[1].startswith(f"| {paths[1]} | 0.25 | 10 | 6 | greedy_cost | 1 |")
    data = json.loads(out.with_suffix(".json").read_text(), parse_constant=_no_constant)
    assert [r["budget"] for r in data["rows"]] == [None, 0.25]
    assert [s["instance"] for s in data["summary"]] == [str(p) for p in paths]
    files = data["run"]["problem_files"]
    assert [f["path"] for f in files] == [str(p) for p in paths]
    assert [f["sha256"] for f in files] == [
        hashlib.sha256(p.read_bytes()).hexdigest() for p in paths
    ]
    assert data["run"]["working_directory"]


def test_compare_command_refuses_a_file_twice_and_an_unwritable_json_before_any_work(
    tmp_path: Path,
) -> None:
    good = tmp_path / "good.json"
    good.write_text(json.dumps(problem_to_dict(random_problem(6, seed=0)[0])), encoding="utf-8")
    # built as a string: pathlib would drop the "." and give the same spelling twice
    res = _topoctl("compare", "--problems", str(good), f"{tmp_path}/./good.json")
    assert res.returncode == 2 and "argument --problems:" in res.stderr
    assert "given more than once (as " in res.stderr and "Traceback" not in res.stderr
    res = subprocess.run(
        [sys.executable, "-m", "topoctl", "compare", "--problems", "-", "-"],
        input=good.read_text(), capture_output=True, text=True, timeout=60, check=False,
    )  # fmt: skip
    assert res.returncode == 2 and "'-' given more than once" in res.stderr
    assert "Traceback" not in res.stderr
    (tmp_path / "res.json").mkdir()  # where the JSON should go, after all the solving
    res = _topoctl("compare", "--problems", str(good), "--out", str(tmp_path / "res"))
    assert res.returncode == 2 and "argument --out:" in res.stderr
    assert "res.json: it is a directory" in res.stderr
    assert "|" not in res.stdout and not (tmp_path / "res.csv").exists()
