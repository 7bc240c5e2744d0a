"""``topoctl study``'s arguments and files, hardened after a reviewer's findings: constants
of the wrong kind, a --set given twice, an --out that cannot take the files (refused before
any run), files moved into place together, the run record's sizes, ties in the ordering."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import pytest

from topoctl.cli import main
from topoctl.output_files import move_into_place, temporary_twin
from topoctl.study import run_study
from topoctl.study_report import cost_ordering

TINY = ["--runs", "1", "--n", "6", "--steps", "2", "--workers", "1", "--no-progress"]


@pytest.mark.parametrize(
    ("setting", "fragment"),
    [
        ('gain="abc"', "gain: must be a number"),
        ("disturbance_wavelength=5", "disturbance_wavelength: must be a range"),
        ("dimension=2.0", "dimension: must be an integer"),
        ("decision_options=5", "decision_options: must be an object"),
        ('reuse_decisions="maybe"', "reuse_decisions: must be true or false"),
        ("goal_spread=true", "goal_spread: must be a number"),
        ("signal_speed=10", "signal_speed: signal_speed * hop_delay = 5 m is below"),
        ('decision_options={"time_limit": -1}', "decision_options.time_limit: must be >= 0.001"),
    ],
)
def test_a_constant_of_the_wrong_kind_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], setting: str, fragment: str
) -> None:
    code = main(["study", "table1", *TINY, "--set", setting, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and fragment in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("address", ["nonsense", "tcp://127.0.0.1:port"])
def test_a_scheduler_address_dask_cannot_read_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], address: str
) -> None:
    # it was a 54-line ValueError traceback from inside Dask
    code = main(["study", "table1", *TINY, "--scheduler", address, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert f"--scheduler: {address!r} is not a Dask scheduler address" in err


def test_a_constant_set_twice_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["--set", "goal_jitter=1", "--set", "goal_jitter=0", "--out", str(tmp_path / "o")]
    assert main(["study", "table1", *TINY, *args]) == 2
    assert "goal_jitter given more than once" in capsys.readouterr().err


def test_an_out_that_cannot_take_the_files_is_refused_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    taken = tmp_path / "taken"
    taken.write_text("a file where the folder should be", "utf-8")
    assert main(["study", "table1", *TINY, "--out", str(taken)]) == 2
    captured = capsys.readouterr()
    assert "--out: cannot write into" in captured.err and "|" not in captured.out


def test_the_run_record_keeps_the_sizes_asked_for(tmp_path: Path) -> None:
    run_study("table1", runs=1, sizes=[6, 7], steps=3, workers=1, progress=False, out=tmp_path)
    doc = json.loads((tmp_path / "table1.json").read_text())
    assert doc["setup"]["run"]["arguments"]["sizes"] == [6, 7]  # was the steps per job


def test_move_into_place_is_all_or_none(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    finals = [tmp_path / f"f{k}.txt" for k in range(3)]
    for path in finals:
        path.write_text("old", "utf-8")
    temps = [temporary_twin(path) for path in finals]
    for path in temps:
        path.write_text("new", "utf-8")
    real = os.replace

    def failing(src: object, dst: object) -> None:
        # a full disk, say, at the last file's move (restoring the old one works)
        if str(dst) == str(finals[2]) and str(src).endswith(".tmp"):
            raise OSError(28, "No space left on device", str(dst))
        real(src, dst)  # type: ignore[arg-type]

    monkeypatch.setattr(os, "replace", failing)
    with pytest.raises(OSError):
        move_into_place(list(zip(temps, finals, strict=True)))
    assert [p.read_text() for p in finals] == ["old"] * 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f0.txt", "f1.txt", "f2.txt"]
    monkeypatch.setattr(os, "replace", real)
    for path in temps:
        path.write_text("new", "utf-8")
    move_into_place(list(zip(temps, finals, strict=True)))
    assert [p.read_text() for p in finals] == ["new"] * 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f0.txt", "f1.txt", "f2.txt"]


def test_exact_ties_in_the_cost_ordering_are_equal_signs() -> None:
    assert cost_ordering({"A": 1.0, "B": 1.0, "C": 1.0}) == "A = B = C"
    assert cost_ordering({"A": 2.0, "B": 1.0, "C": 1.0, "D": 3.0}) == "B = C < A < D"
    assert cost_ordering({"A": 1.0, "B": 1.0 + 1e-12}) == "A < B"


def test_decisions_without_an_answer_show_in_the_records_and_the_table() -> None:
    # a reviewer's case: with a budget no graph meets, every decision was INFEASIBLE, and
    # the study's files said nothing of it (only SKIPPED decisions were counted)
    outcome = run_study("table1", runs=1, sizes=[8], steps=200, methods=["A", "C"],
                        workers=1, progress=False, overrides={"budget": 0.05})  # fmt: skip
    for record in outcome.records:
        counted = sum(record[f"{s}_decisions"] for s in
                      ("optimal", "feasible", "infeasible", "no_solution_found",
                       "numerical_error", "skipped"))  # fmt: skip
        assert counted == record["decisions"] > 0
        assert record["infeasible_decisions"] == record["decisions"]
    total = outcome.records[0]["decisions"]
    line = f"Decisions without a valid answer: A at N = 8, tau_D = 8: INFEASIBLE {total} of {total}"
    assert line in outcome.table


def test_decisions_without_an_answer_are_one_entry_per_setting() -> None:
    # summed over the runs: a 1000-run table 1 printed one entry per run of B (a 50 kB line)
    outcome = run_study("table1", runs=3, sizes=[8], steps=100, methods=["B"],
                        workers=1, progress=False, overrides={"budget": 0.05})  # fmt: skip
    lines = [ln for ln in outcome.table.splitlines() if ln.startswith("Decisions without")]
    assert len(lines) == 1 and lines[0].count(" at N = ") == 1, lines
    decisions = sum(r["decisions"] for r in outcome.records)
    assert re.search(rf"of {decisions} \(in [123] of 3 runs\) \(B ignores the diameter", lines[0])


def test_a_bound_no_start_meets_is_blamed_on_the_bound(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # connected starts were drawn, but none within tau_D = 1: start_radius was blamed
    args = ["--n", "12", "--tau", "1", "--runs", "1", "--steps", "2", "--no-progress"]
    assert main(["study", "table1", *args, "--workers", "1", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "diameter_bound: no start within diameter_bound 1" in err, err


@pytest.mark.parametrize(("command", "after"), [("study", 4.0), ("compare", 3.0)])
def test_ctrl_c_is_one_line_and_exit_130(tmp_path: Path, command: str, after: float) -> None:
    # A reviewer's case: a 53-line KeyboardInterrupt traceback. The signal goes to the whole
    # process group, workers included, as a terminal's Ctrl-C does; compare's interrupted
    # map raced with its broken pool (a thread's InvalidStateError traceback, now and then).
    # (In the first second, while Python itself imports, a traceback can still show.)
    import signal
    import subprocess
    import sys
    import time

    if command == "study":
        args = ["table1", "--runs", "4", "--n", "60", "--steps", "30000", "--no-progress"]
    else:
        args = ["--sizes", "50", "--tau", "8", "--seeds", "4", "--time-limit", "30"]
    out = ["--out", str(tmp_path / "out")]
    cmd = [sys.executable, "-m", "topoctl", command, *args, "--workers", "2", *out]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)  # fmt: skip
    time.sleep(after)  # well before the end (minutes of work)
    os.killpg(proc.pid, signal.SIGINT)
    sent = time.perf_counter()
    _, err = proc.communicate(timeout=120)
    # it used to run every queued job first (47 s here); now well under a second
    assert time.perf_counter() - sent < 30.0
    assert proc.returncode == 130, err
    assert err.strip() == "topoctl: interrupted" and list(tmp_path.iterdir()) == []


def test_a_study_whose_links_broke_says_its_costs_do_not_compare() -> None:
    # a reviewer's runs with link_margin = 0: breaks split the team, later decisions were
    # skipped and the broken links cost nothing, with no word of it beside the costs
    kwargs: dict[str, Any] = {"runs": 1, "sizes": [8], "steps": 400, "methods": ["A"]}
    snapped = run_study("table1", workers=1, progress=False, overrides={"link_margin": 0}, **kwargs)
    assert snapped.records[0]["broken_links"] > 0
    assert "Links broke in 1 of 1 runs (A 1)" in snapped.table
    # no disturbance: links held taut at R do not break, and regions that miss their robot
    # by rounding (a reviewer's 3.6e-15 m) are no warning
    calm = run_study(
        "table1", workers=1, progress=False, overrides={"disturbance_bound": 0}, **kwargs
    )
    assert calm.records[0]["broken_links"] == 0 and "Links broke" not in calm.table
    assert calm.records[0]["regions_missed"] == 0
    assert "missed its robot's true position" not in calm.table


def test_a_shortened_study_says_its_paper_values_are_for_full_runs() -> None:
    outcome = run_study("table1", runs=1, sizes=[6], steps=40, workers=1, progress=False)
    assert "These runs have 40 steps each" in outcome.table
    full = run_study("table3", runs=1, sizes=[6], taus=[5], workers=1, progress=False,
                     overrides={"decision_period": 1})  # fmt: skip
    assert "steps each" not in full.table


def test_study_help_gives_the_defaults_and_a_team_past_2000_is_refused(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # a reviewer's --n 3000 study ran on without a word; --help showed no default at all
    with pytest.raises(SystemExit) as refused:
        main(["study", "table1", "--n", "20,2001"])
    assert refused.value.code == 2
    assert "argument --n: must be <= 2000, got 2001" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["study", "--help"])
    shown = " ".join(capsys.readouterr().out.split())
    for default in ("table1 1000;", "table2 20,30,40,50,60;", "table3 5,10,15;",
                    "table1 A,B,C,D;", "3000 steps", "the CPU count"):  # fmt: skip
        assert default in shown, default
