"""``topoctl study``: files, and the same results wherever the runs ran.

Tiny settings throughout (N = 8, 200 steps = 5 decisions, 2 runs). The reference is the
sequential in-process study; the process pool, a Dask cluster on loopback and the HTTP
service must reproduce every record exactly, timings aside.
"""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sim.config import SimConfig
from sim.engine import simulate
from topoctl.arguments import UsageError
from topoctl.cli import main
from topoctl.study import run_study
from topoctl.study_exec import TIMING_FIELDS, RunJob, run_job
from topoctl.study_http import check_loopback_url
from topoctl.study_report import markdown_table, paired_costs, summarise

TINY: dict[str, Any] = {"runs": 2, "sizes": [8], "steps": 200, "progress": False}
RUN_COLUMNS = {"n", "tau_D", "method", "run", "seed", "steps", "cost", "broken_links",
               "decisions", "final_real_links", "final_stressed_links", "decision_seconds",
               "wall_seconds"}  # fmt: skip
SUMMARY_COLUMNS = {"n", "tau_D", "method", "runs", "cost_mean", "cost_median", "time_mean",
                   "time_median"}  # fmt: skip
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def without_timings(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [{k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in records]


@pytest.fixture(scope="module")
def sequential() -> list[dict[str, Any]]:
    """The reference: table1's four methods, run one after another in this process."""
    return run_study("table1", workers=1, **TINY).records


def read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with path.open(newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        return list(reader.fieldnames or []), list(reader)


def test_record_is_the_simulators_result(sequential: list[dict[str, Any]]) -> None:
    # Derived independently: call the simulator directly with the documented seed (seed, run).
    record = next(r for r in sequential if r["method"] == "C" and r["run"] == 1)
    config = SimConfig(n_robots=8, steps=200)
    direct = simulate(config, "C", (0, 1))
    assert record["cost"] == pytest.approx(float(direct.metrics.cost.sum()), rel=1e-12)
    assert record["broken_links"] == int(direct.metrics.broken_links.sum())
    assert record["final_real_links"] == len(direct.final.links)
    assert record["decisions"] == len(direct.decisions) == 5
    assert record["final_central_node"] == direct.final.central_node


def test_records_are_sorted_and_paired(sequential: list[dict[str, Any]]) -> None:
    keys = [(r["method"], r["run"]) for r in sequential]
    assert keys == [(m, k) for m in "ABCD" for k in range(2)]
    # every method of run r starts from the same team: same seed, different run differs
    job0 = RunJob(SimConfig(n_robots=8, steps=40).to_dict(), "B", run=0, seed=0)
    job1 = dataclasses.replace(job0, run=1)
    assert run_job(job0)["record"]["cost"] != run_job(job1)["record"]["cost"]


def test_paired_costs_compare_run_by_run(sequential: list[dict[str, Any]]) -> None:
    cost = {(r["method"], r["run"]): r["cost"] for r in sequential}
    pairs = paired_costs(sequential, reference="A")
    assert [p["method"] for p in pairs] == ["B", "C", "D"]
    for p in pairs:
        diff = [cost[(p["method"], k)] - cost[("A", k)] for k in range(2)]
        assert p["runs"] == 2
        assert p["diff_mean"] == pytest.approx(sum(diff) / 2)
        assert p["diff_se"] == pytest.approx(abs(diff[0] - diff[1]) / 2)  # s.d. / sqrt(2)
        assert p["cheaper_runs"] == sum(d < 0 for d in diff)
    table = markdown_table("table1", summarise(sequential), sequential)
    assert "Paired against A" in table and "| 8 | 8 | D - A | 2 |" in table
    assert paired_costs(sequential, reference="milp") == []  # no such runs: nothing to pair


@pytest.mark.parametrize(
    ("study", "options", "groups"),
    [
        ("table1", {"methods": ["A", "B"]}, [(8, 8, "A"), (8, 8, "B")]),
        ("table2", {"sizes": [6, 8]}, [(6, 8, "A"), (6, 8, "B"), (8, 8, "A"), (8, 8, "B")]),
        ("table3", {"taus": [4, 6]}, [(8, 4, "A"), (8, 4, "C"), (8, 6, "A"), (8, 6, "C")]),
    ],
)
def test_study_writes_its_files(
    tmp_path: Path, study: str, options: dict[str, Any], groups: list[tuple[int, int, str]]
) -> None:
    settings = {**TINY, "runs": 1, **options}
    outcome = run_study(study, workers=1, out=tmp_path, **settings)
    names = sorted(p.name for p in outcome.files)
    assert names == sorted(f"{study}{s}" for s in ("_runs.csv", "_summary.csv", ".json", ".md"))
    header, rows = read_csv(tmp_path / f"{study}_runs.csv")
    assert RUN_COLUMNS <= set(header)
    assert [(int(r["n"]), int(r["tau_D"]), r["method"]) for r in rows] == groups
    header, summary = read_csv(tmp_path / f"{study}_summary.csv")
    assert SUMMARY_COLUMNS <= set(header)
    for row, record in zip(summary, outcome.records, strict=True):  # one run per group
        assert float(row["cost_mean"]) == pytest.approx(record["cost"])
    doc = json.loads((tmp_path / f"{study}.json").read_text())
    assert doc["study"] == study and len(doc["runs"]) == len(groups)
    assert doc["setup"]["configs"][0]["steps"] == 200
    table = (tmp_path / f"{study}.md").read_text()
    assert table.count("\n|") >= 3 and outcome.table in table


@pytest.mark.parametrize(
    ("study", "keys"), [("table2", [(12, 4), (12, 8)]), ("table3", [(12, 5), (16, 5)])]
)
def test_tables_2_and_3_keep_every_setup(study: str, keys: list[tuple[int, int]]) -> None:
    # table2 is read against N and table3 against tau_D; a second tau_D (resp. N) must get
    # its own block rather than overwrite the first, and carry no paper values
    summary = [
        {"n": n, "tau_D": tau, "method": "A", "runs": 1, "cost_mean": 10.0 * k + 1,
         "time_mean": 0.5 + k, "time_median": 0.5 + k}
        for k, (n, tau) in enumerate(keys)
    ]  # fmt: skip
    table = markdown_table(study, summary)
    for k, (n, tau) in enumerate(keys):
        assert f"{0.5 + k:.3g}" in table or f"{0.5 + k:.2f}" in table, table
        label = f"tau_D = {tau}:" if study == "table2" else f"N = {n}:"
        assert label in table
    assert "paper" not in table  # neither is the paper's setup (tau_D = 8 / N = 50)
    at_paper = [{**summary[0], "n": 20, "tau_D": 8}, {**summary[0], "n": 50, "tau_D": 5}]
    assert "A (paper" in markdown_table(study, at_paper)


def test_paper_run_length_is_one_hundred_decisions() -> None:
    outcome = run_study("table3", runs=1, sizes=[6], taus=[6], methods=["C"], progress=False)
    assert outcome.records[0]["steps"] == 100 * SimConfig().decision_period
    assert outcome.records[0]["decisions"] == 100


def test_local_processes_equal_sequential(sequential: list[dict[str, Any]]) -> None:
    parallel = run_study("table1", workers=2, **TINY).records
    assert without_timings(parallel) == without_timings(sequential)


def test_dask_cluster_equals_sequential(sequential: list[dict[str, Any]]) -> None:
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
        protocol="tcp", dashboard_address=None,
    ) as cluster:  # fmt: skip
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        remote = run_study("table1", scheduler=cluster.scheduler_address, **TINY).records
    assert without_timings(remote) == without_timings(sequential)


def test_via_http_equals_in_process(live_server: str, sequential: list[dict[str, Any]]) -> None:
    remote = run_study("table1", workers=1, via=live_server, **TINY).records
    assert without_timings(remote) == without_timings(sequential)


@pytest.mark.parametrize("url", ["http://10.0.0.1:8000", "http://example.org", "ftp://127.0.0.1"])
def test_via_refuses_anything_but_loopback(url: str) -> None:
    with pytest.raises(UsageError, match="--via"):
        check_loopback_url(url)
    assert main(["study", "table1", "--runs", "1", "--n", "6", "--via", url]) == 2


def test_figure2_writes_pngs(tmp_path: Path) -> None:
    outcome = run_study("figure2", sizes=[8], steps=200, workers=1, out=tmp_path, progress=False)
    pngs = sorted(p for p in outcome.files if p.suffix == ".png")
    assert [p.name for p in pngs] == ["figure2.png"] + [f"figure2_{m}.png" for m in "ABCD"]
    import matplotlib.image

    for path in pngs:
        data = path.read_bytes()
        assert data[:8] == PNG_SIGNATURE and len(data) > 20_000
        image = matplotlib.image.imread(path)
        assert image.shape[0] > 300 and image.shape[1] > 800
        assert np.ptp(image[..., :3]) > 0.5  # something was drawn
    header, rows = read_csv(tmp_path / "figure2_series.csv")
    assert header[:5] == ["method", "step", "real_links", "central_links", "stressed_links"]
    assert len(rows) == 4 * 200
    # a second run of two methods into the same folder leaves no panel of the first's C, D
    run_study("figure2", sizes=[8], steps=40, methods=["A", "B"], workers=1, out=tmp_path,
              progress=False)  # fmt: skip
    left = sorted(p.name for p in tmp_path.glob("figure2*.png"))
    assert left == ["figure2.png", "figure2_A.png", "figure2_B.png"]


def test_figure2_needs_one_run_and_one_setting() -> None:
    with pytest.raises(ValueError, match="one run per method"):
        run_study("figure2", runs=2, sizes=[8], steps=40, progress=False)


def test_cli_prints_the_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["study", "table1", "--runs", "1", "--n", "6", "--steps", "80", "--methods", "B,C",
            "--workers", "1", "--out", str(tmp_path), "--no-progress",
            "--set", "gain=1.5"]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "| B | 1 |" in printed and "| C | 1 |" in printed
    doc = json.loads((tmp_path / "table1.json").read_text())
    assert doc["setup"]["configs"][0]["gain"] == 1.5
    for bad in ("E", ","):  # an unknown method, or none at all (it ran the defaults)
        with pytest.raises(SystemExit) as stop:
            main(["study", "table1", "--methods", bad, "--no-progress"])
        assert stop.value.code == 2
    assert capsys.readouterr().err.count("argument --methods") == 2
    assert doc["setup"]["run"]["arguments"]["methods"] == ["B", "C"]


def test_table1_of_several_setups_names_each_row() -> None:
    summary = [
        {"n": 20, "tau_D": tau, "method": m, "runs": 1, "cost_mean": c, "cost_median": c}
        for tau, costs in ((5, {"A": 2.0, "C": 3.0}), (8, {"A": 2.0, "C": 1.0}))
        for m, c in costs.items()
    ]
    lines = markdown_table("table1", summary).splitlines()
    assert lines[0].startswith("| N | tau_D | Method |")
    assert lines[2].startswith("| 20 | 5 | A | 1 | 2.0 | 2.0 | - |")  # no paper value at 5
    assert lines[4].startswith("| 20 | 8 | A | 1 | 2.0 | 2.0 | 2069.3 |")
    assert "at N = 20, tau_D = 5: ours A < C" in lines[7]
    assert lines[8].endswith("tau_D = 8: ours C < A; paper A < C")


@pytest.mark.parametrize(("name", "flag"), [("n_robots", "--n"), ("steps", "--steps")])
def test_set_of_a_study_setting_points_to_its_flag(
    name: str, flag: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["study", "table1", "--runs", "1", "--set", f"{name}=8"]) == 2
    assert f"use {flag} instead" in capsys.readouterr().err
