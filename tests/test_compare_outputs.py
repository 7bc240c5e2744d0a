"""topoctl compare's arguments and output files, hardened after a reviewer's findings: an
output that would overwrite a problem file, repeated flags and values, stems that name a
folder, refused runs that left folders behind, files written in place."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from solvers.examples import random_problem
from solvers.interchange import problem_to_dict
from topoctl.compare_report import format_table, summarise, write_results


def _topoctl(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "topoctl", "compare", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, check=False, cwd=cwd)


def _problem_file(path: Path, seed: int = 0) -> Path:
    path.write_text(json.dumps(problem_to_dict(random_problem(8, seed=seed)[0])), "utf-8")
    return path


def _refused(res: subprocess.CompletedProcess[str], fragment: str) -> None:
    assert res.returncode == 2, (res.stdout, res.stderr)
    assert fragment in res.stderr and "Traceback" not in res.stderr, res.stderr
    assert "greedy_cost" not in res.stdout  # refused before any work


def test_an_output_that_would_overwrite_a_problem_file_is_refused(tmp_path: Path) -> None:
    team = _problem_file(tmp_path / "team.json")
    before = team.read_bytes()
    res = _topoctl("--problems", str(team), "--methods", "greedy_cost", "--workers", "1",
                   "--out", str(tmp_path / "team"))  # fmt: skip
    _refused(res, "would overwrite the problem file")
    assert team.read_bytes() == before and not (tmp_path / "team.csv").exists()


def test_a_repeated_problems_flag_joins_its_files_and_refuses_one_twice(tmp_path: Path) -> None:
    a, b = _problem_file(tmp_path / "a.json"), _problem_file(tmp_path / "b.json", seed=1)
    res = _topoctl("--problems", str(a), "--problems", str(b), "--methods", "greedy_cost",
                   "--workers", "1")  # fmt: skip
    assert res.returncode == 0, res.stderr
    lines = [line for line in res.stdout.splitlines() if "greedy_cost" in line]
    assert [line.split(" | ")[0] for line in lines] == [f"| {a}", f"| {b}"]
    _refused(_topoctl("--problems", str(a), "--problems", str(a)), "given more than once")


def test_two_files_of_the_same_content_are_refused(tmp_path: Path) -> None:
    a = _problem_file(tmp_path / "a.json")
    b = tmp_path / "copy.json"
    b.write_bytes(a.read_bytes())
    _refused(_topoctl("--problems", str(a), str(b)), "has the same content as")


@pytest.mark.parametrize(
    "args",
    [
        ("--sizes", "12", "--sizes", "12"),
        ("--sizes", "12,12"),
        ("--sizes", "12,"),
        ("--tau", "4,,5"),
        ("--methods", "greedy_cost,greedy_cost"),
        ("--methods", "greedy_cost", "--methods", "greedy_cost"),
    ],
)
def test_a_value_given_twice_or_an_empty_item_is_refused(args: tuple[str, ...]) -> None:
    res = _topoctl(*args, "--seeds", "1")
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
    assert "given more than once" in res.stderr or "an empty item" in res.stderr


@pytest.mark.parametrize(
    ("flag", "value", "said"),
    [("--sizes", "100000", "must be <= 2000"), ("--seeds", "99999999999999999999", "<= 10000")],
)
def test_sizes_and_seeds_past_their_bounds_are_one_line(flag: str, value: str, said: str) -> None:
    # a reviewer's 37 GiB allocation and MemoryError, each a traceback with exit code 1
    res = _topoctl(flag, value)
    assert res.returncode == 2 and "Traceback" not in res.stderr and said in res.stderr


def test_repeated_generator_flags_join_their_lists(tmp_path: Path) -> None:
    res = _topoctl("--sizes", "8", "--sizes", "9", "--tau", "7", "--seeds", "1",
                   "--methods", "greedy_cost", "--workers", "1")  # fmt: skip
    assert res.returncode == 0, res.stderr
    sizes = [line.split(" | ")[0] for line in res.stdout.splitlines() if "greedy_cost" in line]
    assert sizes == ["| 8", "| 9"]


@pytest.mark.parametrize("out", ["", ".", "..", "/", "results/"])
def test_a_stem_that_names_a_folder_is_refused(tmp_path: Path, out: str) -> None:
    res = _topoctl("--sizes", "8", "--seeds", "1", "--out", out, cwd=tmp_path)
    _refused(res, "names a folder")
    assert list(tmp_path.iterdir()) == []


def test_a_refused_run_leaves_no_folders_behind(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{}", "utf-8")
    res = _topoctl("--problems", str(bad), "--out", str(tmp_path / "new" / "deeper" / "res"))
    assert res.returncode == 2 and "bad.json" in res.stderr, res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.json"]


def test_results_are_moved_into_place_and_no_temporary_file_stays(tmp_path: Path) -> None:
    rows = [{"n": 8, "tau_D": 3, "seed": 0, "variant": "greedy_cost", "status": "FEASIBLE",
             "cost": 1.0, "gap": None, "diameter": 3, "seconds": 0.1}]  # fmt: skip
    (tmp_path / "res.json").write_text("old", "utf-8")
    _, json_path = write_results(rows, tmp_path / "res")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res.csv", "res.json"]
    assert json.loads(json_path.read_text())["rows"] == rows
    with pytest.raises(ValueError):  # NaN: nothing replaces the files already there
        write_results([{**rows[0], "cost": float("nan")}], tmp_path / "res")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res.csv", "res.json"]
    assert json.loads(json_path.read_text())["rows"] == rows


def test_the_table_shows_the_margin_and_escapes_a_pipe_in_a_name() -> None:
    row = {"n": 8, "tau_D": 3, "seed": None, "instance": "a|b.json", "budget": 5.123456789,
           "budget_margin": 10.0, "variant": "greedy_cost", "status": "INFEASIBLE",
           "cost": 1.0, "gap": None, "diameter": 3, "seconds": 0.1}  # fmt: skip
    line = format_table(summarise([row])).splitlines()[2]
    assert line.startswith("| a\\|b.json | 5.123456789 - 10 | 8 | 3 | greedy_cost |")
    plain = format_table(summarise([{**row, "budget_margin": 0.0}])).splitlines()[2]
    assert "| 5.123456789 | 8 |" in plain


def test_an_out_under_a_broken_link_is_refused_before_the_run(tmp_path: Path) -> None:
    team = _problem_file(tmp_path / "team.json")
    (tmp_path / "dl").symlink_to(tmp_path / "nowhere" / "dir")
    res = _topoctl("--problems", str(team), "--methods", "greedy_cost", "--workers", "1",
                   "--out", str(tmp_path / "dl" / "res"))  # fmt: skip
    _refused(res, "is a broken link")


def test_a_failed_second_move_leaves_the_old_pair(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    rows = [{"n": 8, "tau_D": 3, "seed": 0, "variant": "old", "status": "FEASIBLE",
             "cost": 1.0, "gap": None, "diameter": 3, "seconds": 0.1}]  # fmt: skip
    csv_path, json_path = write_results(rows, tmp_path / "res")
    old_csv, old_json = csv_path.read_bytes(), json_path.read_bytes()
    import os

    real = os.replace

    def failing(src: object, dst: object) -> None:
        # the new CSV's move is the one that fails (restoring the old one works)
        if str(dst) == str(csv_path) and str(src).endswith(".tmp"):
            raise PermissionError(13, "Permission denied", str(dst))
        real(src, dst)  # type: ignore[arg-type]

    monkeypatch.setattr(os, "replace", failing)
    with pytest.raises(PermissionError):
        write_results([{**rows[0], "variant": "new"}], tmp_path / "res")
    assert csv_path.read_bytes() == old_csv and json_path.read_bytes() == old_json
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res.csv", "res.json"]


def test_a_stem_ending_in_a_dot_component_is_refused(tmp_path: Path) -> None:
    _refused(_topoctl("--sizes", "8", "--seeds", "1", "--out", "x/.", cwd=tmp_path), "folder")


def test_study_joins_repeated_sizes() -> None:
    from topoctl.cli import build_parser

    args = build_parser().parse_args(["study", "table1", "--n", "20", "--n", "30"])
    assert args.n == [20, 30]
    with pytest.raises(SystemExit):
        build_parser().parse_args(["study", "table1", "--n", "20", "--n", "20"])
