"""topoctl compare at its edges: the summary's medians and order, the arguments reaching the
run, the files read (hashes, other spellings, standard input), node-label bounds.

From a mutation run over the compare command and the OpenAPI components (54 mutants, 25
survived, 23 real): each test names the mutants it kills."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from pydantic import TypeAdapter, ValidationError

from service.schemas.common import LABEL_INT, LABEL_STR, NodeId
from solvers import Parameters
from solvers.examples import random_problem
from solvers.graph import diameter, hop_distances
from solvers.interchange import problem_to_dict
from topoctl.compare import InvalidInstanceError, compare, compare_problems
from topoctl.compare_command import read_problem_files
from topoctl.compare_report import format_table, summarise


def _topoctl(
    *args: str, stdin: str | None = None, timeout: float = 120.0
) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "topoctl", *args]
    return subprocess.run(cmd, input=stdin, capture_output=True, text=True, timeout=timeout,
                          check=False)  # fmt: skip


def _row(**kw: Any) -> dict[str, Any]:
    base = {"n": 8, "tau_D": 3, "seed": 0, "variant": "greedy_cost", "status": "FEASIBLE",
            "cost": 1.0, "gap": None, "diameter": 3, "seconds": 0.1}  # fmt: skip
    return {**base, **kw}


# --- compare_report.summarise / format_table -------------------------------------------


def test_own_problems_keep_the_order_given_not_sorted_by_name() -> None:  # R02
    rows = [_row(seed=None, instance=name, budget=None) for name in ("b.json", "a.json")]
    assert [s["instance"] for s in summarise(rows)] == ["b.json", "a.json"]


def test_cost_and_gap_are_medians_not_means() -> None:  # R04, R05
    rows = [
        _row(seed=s, cost=c, gap=g) for s, c, g in ((0, 1.0, 0.0), (1, 2.0, 0.1), (2, 9.0, 0.8))
    ]
    (s,) = summarise(rows)
    assert s["cost"] == 2.0 and s["gap"] == pytest.approx(0.1)


def test_generated_groups_have_no_instance_and_statuses_are_sorted() -> None:  # R06, R07
    rows = [_row(seed=0, status="INFEASIBLE"), _row(seed=1, status="FEASIBLE")]
    (s,) = summarise(rows)
    assert s["instance"] is None and s["budget"] is None
    assert s["statuses"] == "FEASIBLE 1, INFEASIBLE 1"


def test_a_gap_a_hair_below_zero_prints_as_zero() -> None:  # R09
    (s,) = summarise([_row(gap=-1e-12)])
    assert "| 0.0% |" in format_table([s]) and "-0.0%" not in format_table([s])


# --- compare / compare_problems rows -----------------------------------------------------


def test_invalid_instance_error_survives_pickling() -> None:  # C08
    err = pickle.loads(pickle.dumps(InvalidInstanceError("a.json", "links[3]", "unknown node 7")))
    assert (err.instance, err.field, err.message) == ("a.json", "links[3]", "unknown node 7")
    assert str(err) == "a.json: links[3]: unknown node 7"


def test_generated_rows_name_their_seed_and_own_rows_their_base_diameter() -> None:  # C07, C16
    (row,) = compare([8], [3], [4], ["greedy_cost"], workers=1, time_limit=1.0)
    assert row["instance"] == "seed 4"
    problem, _ = random_problem(10, 2, diameter_slack=None,
                                parameters=Parameters(diameter_bound=30))  # fmt: skip
    (own,) = compare_problems([("p.json", problem)], ["greedy_cost"], workers=1)
    idx = problem.indexed()
    assert own["base_diameter"] == diameter(hop_distances(idx.n, idx.links)) != 9


def test_time_limit_reaches_the_methods() -> None:  # C15
    rows = compare([16], [4], [0], ["milp"], workers=1, time_limit=0.01)
    # (milp proves this instance OPTIMAL in about 2 s with its own 10 s default)
    assert rows[0]["limit"] == "TIME", rows[0]


# --- compare_command ---------------------------------------------------------------------


def test_read_problem_files_hashes_the_files_bytes_and_names_the_other_spelling(
    tmp_path: Path,
) -> None:  # K07, K02
    path = tmp_path / "p.json"
    path.write_text(json.dumps(problem_to_dict(random_problem(6, seed=0)[0]), indent=2) + "\n")
    ((name, _, sha),) = read_problem_files([str(path)])
    assert name == str(path) and sha == hashlib.sha256(path.read_bytes()).hexdigest()
    with pytest.raises(ValueError) as info:
        read_problem_files([str(path), str(path)])
    assert str(info.value) == f"argument --problems: {str(path)!r} given more than once"
    other = f"{tmp_path}/./p.json"
    with pytest.raises(ValueError, match=r"\(as '"):
        read_problem_files([str(path), other])


def test_first_seed_and_time_limit_reach_the_run(tmp_path: Path) -> None:  # K09, K11
    out = tmp_path / "gen"
    res = _topoctl(
        "compare", "--sizes", "8", "--tau", "3", "--seeds", "1", "--first-seed", "5",
        "--methods", "greedy_cost", "--workers", "1", "--out", str(out),
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    rows = json.loads(out.with_suffix(".json").read_text())["rows"]
    assert [r["seed"] for r in rows] == [5]
    big = tmp_path / "big.json"
    par = Parameters(diameter_bound=4, cost_threshold=0.02)
    big.write_text(json.dumps(problem_to_dict(random_problem(16, 0, diameter_slack=None,
                                                             parameters=par)[0])))  # fmt: skip
    res = _topoctl("compare", "--problems", str(big), "--methods", "milp", "--workers", "1",
                   "--time-limit", "0.01", "--out", str(tmp_path / "own"))  # fmt: skip
    assert res.returncode == 0, res.stderr
    rows = json.loads((tmp_path / "own.json").read_text())["rows"]
    assert rows[0]["limit"] == "TIME", rows[0]


def test_a_malformed_problem_file_is_not_reported_as_an_argument_error(
    tmp_path: Path,
) -> None:  # K03
    broken = tmp_path / "broken.json"
    broken.write_text('{"nodes": [0, 1], "links": [[0, 1]]}', encoding="utf-8")
    res = _topoctl("compare", "--problems", str(broken))
    assert res.returncode == 2
    assert res.stderr.startswith(f"topoctl: error: {broken}: central_node"), res.stderr


# --- json_input --------------------------------------------------------------------------


def test_standard_input_is_named_and_the_bad_byte_placed(tmp_path: Path) -> None:  # J01, J03
    res = _topoctl("decide", "-", stdin="{not json")
    assert res.returncode == 2 and "standard input: not valid JSON" in res.stderr, res.stderr
    bad = tmp_path / "bad.json"
    bad.write_bytes(b'{"a": "\xff"}')
    res = _topoctl("decide", str(bad))
    assert "not UTF-8 text (invalid start byte at byte 7)" in res.stderr, res.stderr


# --- service NodeId bounds -------------------------------------------------------------


def test_node_label_bounds_are_inclusive_and_each_refusal_is_one_error() -> None:  # S01-S03
    labels = TypeAdapter(NodeId)
    for good in (LABEL_INT, -LABEL_INT, "x" * LABEL_STR):
        assert labels.validate_python(good) == good
    for bad in (LABEL_INT + 1, -LABEL_INT - 1, "x" * (LABEL_STR + 1)):
        with pytest.raises(ValidationError) as info:
            labels.validate_json(json.dumps(bad))
        assert [e["type"] for e in info.value.errors()] == ["node_label"], info.value.errors()


def test_a_file_given_twice_under_another_spelling_is_refused(tmp_path: Path) -> None:  # K01
    # str(tmp_path / "." / "good.json") is str(tmp_path / "good.json"): pathlib drops the "."
    # so the spelling must be built as a string (or a symlink) to reach realpath at all
    good = tmp_path / "good.json"
    good.write_text(json.dumps(problem_to_dict(random_problem(6, seed=0)[0])))
    (tmp_path / "link.json").symlink_to(good)
    for other in (f"{tmp_path}/./good.json", str(tmp_path / "link.json")):
        assert other != str(good)
        with pytest.raises(ValueError, match=r"given more than once \(as '"):
            read_problem_files([str(good), other])


def test_a_gap_over_every_instance_has_no_count() -> None:  # R08
    (s,) = summarise([_row(seed=0, gap=0.1), _row(seed=1, gap=0.1)])
    assert "| 10.0% |" in format_table([s]) and " of " not in format_table([s])


def test_generated_groups_are_sorted_by_n_tau_and_variant() -> None:  # R03
    rows = [_row(n=n, variant=v) for n in (12, 8) for v in ("mst_B", "greedy_cost")]
    assert [(s["n"], s["variant"]) for s in summarise(rows)] == [
        (8, "greedy_cost"), (8, "mst_B"), (12, "greedy_cost"), (12, "mst_B")]  # fmt: skip


def _session(sid: int) -> list[int]:
    """Processes of session ``sid`` (every descendant of a process started in a new one)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if os.getsid(int(entry.name)) == sid:
                    found.append(int(entry.name))
            except OSError:  # ended meanwhile
                continue
    return found


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="lists processes through /proc")
def test_workers_end_when_compare_is_killed() -> None:
    # SIGTERM ends the main process without unwinding: its workers, children of the fork
    # server, went on solving minutes of jobs no one would read
    cmd = [sys.executable, "-m", "topoctl", "compare", "--sizes", "50", "--tau", "8",
           "--seeds", "2", "--methods", "milp", "--time-limit", "60", "--workers", "2"]  # fmt: skip
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    try:
        deadline = time.monotonic() + 120
        # the fork server, the resource tracker and two workers
        while len(_session(proc.pid)) < 5 and time.monotonic() < deadline:
            time.sleep(0.2)
        assert len(_session(proc.pid)) >= 5, "the workers did not start"
        time.sleep(2.0)  # into the first jobs
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
        deadline = time.monotonic() + 15
        while _session(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert _session(proc.pid) == []
    finally:
        for pid in _session(proc.pid):
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
