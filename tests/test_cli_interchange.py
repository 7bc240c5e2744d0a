"""The topoctl command and the interchange formats (JSON dicts, networkx)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from solvers import InvalidProblemError, decide
from solvers.examples import example_problem
from solvers.interchange import (
    decision_to_dict,
    from_networkx,
    problem_from_dict,
    problem_to_dict,
    to_networkx,
)


def run_cli(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "topoctl", *args],
        capture_output=True,
        text=True,
        input=stdin,
        timeout=120,
        check=False,
    )


def test_dict_round_trip_keeps_the_decision() -> None:
    problem = example_problem()
    data = json.loads(json.dumps(problem_to_dict(problem)))
    again = problem_from_dict(data)
    assert again.links == problem.links and again.nodes == problem.nodes
    for a, b in zip(again.regions, problem.regions, strict=True):
        np.testing.assert_array_equal(a.centres, b.centres)
        np.testing.assert_array_equal(a.radii, b.radii)
    assert decide(again).deleted_links == decide(problem).deleted_links


def test_networkx_round_trip() -> None:
    problem = example_problem()
    g = to_networkx(problem)
    assert g.number_of_edges() == len(problem.links) + len(problem.candidate_links)
    again = from_networkx(g)
    assert {frozenset(e) for e in again.links} == {frozenset(e) for e in problem.links}
    assert again.central_node == problem.central_node
    assert decide(again).central_node == decide(problem).central_node


def test_planar_points_default_z_and_bad_fields() -> None:
    data = problem_to_dict(example_problem())
    data["regions"][0]["centre"] = {"x": 1.0}
    with pytest.raises(InvalidProblemError) as info:
        problem_from_dict(data)
    assert info.value.field == "regions[0].centre.y"
    data = problem_to_dict(example_problem())
    data["parameters"]["tau"] = 3
    with pytest.raises(InvalidProblemError, match="unknown parameter"):
        problem_from_dict(data)
    data = problem_to_dict(example_problem())
    data["regions"][2]["radius"] = -0.1  # named as the file names it, validated or not
    with pytest.raises(InvalidProblemError) as info:
        problem_from_dict(data)
    assert info.value.field == "regions[2].radius"


def test_a_team_mixing_planar_and_3d_centres_is_refused_at_the_first_without_z() -> None:
    # the dimension is read from every centre: a z given anywhere is neither dropped nor left
    # unchecked, and a centre without z in a 3-D team is an error, not a robot at z = 0
    data = problem_to_dict(example_problem())
    assert all("z" in r["centre"] for r in data["regions"])
    without = json.loads(json.dumps(data))
    del without["regions"][3]["centre"]["z"]
    del without["regions"][5]["centre"]["z"]
    with pytest.raises(InvalidProblemError, match="other points of this team have z") as info:
        problem_from_dict(without)
    assert info.value.field == "regions[3].centre.z"
    planar = json.loads(json.dumps(data))
    for region in planar["regions"]:
        del region["centre"]["z"]
    assert all(r.dim == 2 for r in problem_from_dict(planar).regions)
    planar["regions"][4]["centre"]["z"] = 0.0  # one z makes the team 3-D: the rest lack it
    with pytest.raises(InvalidProblemError) as info:
        problem_from_dict(planar)
    assert info.value.field == "regions[0].centre.z"
    data["regions"][1]["centre"]["z"] = "abc"
    with pytest.raises(InvalidProblemError) as info:
        problem_from_dict(data)
    assert info.value.field == "regions[1].centre.z"


MALFORMED = {
    "regions": (lambda d: d.update(regions=None), "regions"),
    "links": (lambda d: d.update(links=None), "links"),
    "parameters": (lambda d: d.update(parameters=[1]), "parameters"),
    "ball": (
        lambda d: d["regions"].__setitem__(0, {"kind": "ball_intersection", "balls": [1]}),
        "regions[0].balls[0]",
    ),
    "node": (lambda d: d["nodes"].__setitem__(0, [1]), "nodes[0]"),
    "link end": (lambda d: d["links"].__setitem__(0, [[1], 2]), "links[0]"),
    "central node": (lambda d: d.update(central_node=[1]), "central_node"),
}


@pytest.mark.parametrize("case", list(MALFORMED))
def test_malformed_shapes_are_invalid_problem_errors_naming_the_field(case: str) -> None:
    edit, field = MALFORMED[case]
    data = problem_to_dict(example_problem())
    edit(data)
    with pytest.raises(InvalidProblemError) as info:
        problem_from_dict(data).validate()
    assert info.value.field == field


def test_decision_dict_is_json() -> None:
    out = decision_to_dict(decide(example_problem()))
    text = json.dumps(out)
    assert json.loads(text)["status"] == "FEASIBLE"


def test_cli_demo_prints_a_decision() -> None:
    res = run_cli("demo")
    assert res.returncode == 0, res.stderr
    assert "deleted E_d" in res.stdout and "central node" in res.stdout


def test_cli_decide_states_the_bound_and_the_budget_it_was_held_to(tmp_path: Path) -> None:
    # the text said "budget met: yes" for a problem without a budget, and never the bound
    data = problem_to_dict(example_problem())
    path = tmp_path / "problem.json"
    path.write_text(json.dumps(data))
    res = run_cli("decide", str(path))
    assert res.returncode == 0, res.stderr
    assert "(no budget)" in res.stdout and "with additions (bound 8)" in res.stdout
    reference = decide(example_problem(), "greedy")
    for budget, margin in ((100.0, 0.5), (0.25, 0.0)):
        data["parameters"].update(budget=budget, budget_margin=margin, diameter_bound=9)
        path.write_text(json.dumps(data))
        res = run_cli("decide", str(path))
        assert res.returncode == 0, res.stderr
        met = "met" if reference.cost_after <= budget - margin else "not met"
        limit = f"budget {budget:.4f}" + (f" - margin {margin:.4f}" if margin else "")
        assert f"({limit}: {met})" in res.stdout, res.stdout
        assert "(bound 9)" in res.stdout


def test_cli_decide_shows_what_a_reader_needs_to_see_why(tmp_path: Path) -> None:
    # a reviewer: "2.6862 after deletion ... (budget 2.6862: not met)", no bound or gap in
    # the text, and a bound of 1e30 printed as given although it is read as n - 1
    data = problem_to_dict(example_problem())
    optimum = decide(example_problem(), "milp")
    path = tmp_path / "problem.json"
    path.write_text(json.dumps(data))
    res = run_cli("decide", str(path), "--method", "milp")
    assert res.returncode == 0, res.stderr
    assert f"objective         {optimum.objective:.6g} (lower bound" in res.stdout, res.stdout
    assert "gap 0.00%)" in res.stdout
    greedy = run_cli("decide", str(path))
    assert "(no lower bound known)" in greedy.stdout  # the greedy proves no bound
    # a budget 1e-7 below the minimum spanning tree's cost: Method B's tree misses it by
    # digits past the fourth, which the text now shows
    tree = decide(example_problem(), "mst")
    data["parameters"].update(budget=tree.cost_after_deletion - 1e-7, diameter_bound=10**30)
    path.write_text(json.dumps(data))
    res = run_cli("decide", str(path), "--method", "mst")
    assert res.returncode == 0, res.stderr
    assert "not met" in res.stdout and "INFEASIBLE" in res.stdout, res.stdout
    after = res.stdout.split(" -> ", 1)[1].split(" after deletion")[0]
    budget = res.stdout.split("(budget ", 1)[1].split(":")[0]
    assert after != budget and float(after) > float(budget), res.stdout
    assert "(bound 19, read from 1000000000000000000000000000000 as n - 1)" in res.stdout


def test_cli_example_then_decide(tmp_path: Path) -> None:
    res = run_cli("example")
    assert res.returncode == 0
    path = tmp_path / "problem.json"
    path.write_text(res.stdout)
    res = run_cli("decide", str(path), "--method", "mst_diameter", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["method"] == "mst_diameter"
    assert out["diameter_after_deletion"] <= 8
    res = run_cli("decide", "-", "--option", "candidate_order=paper", stdin=path.read_text())
    assert res.returncode == 0 and "FEASIBLE" in res.stdout


def test_cli_reports_bad_input_clearly(tmp_path: Path) -> None:
    data = problem_to_dict(example_problem())
    data["links"].append([0, 0])
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    res = run_cli("decide", str(path))
    assert res.returncode == 2
    assert "self-loop" in res.stderr and f"{path}: links[" in res.stderr  # names the file


def test_cli_decide_on_a_request_body_says_what_it_is(tmp_path: Path) -> None:
    # a body saved from /docs: it said "nodes: missing field", naming neither the file nor
    # what was wrong with it
    path = tmp_path / "request.json"
    body = {"problem": problem_to_dict(example_problem()), "method": "greedy"}
    path.write_text(json.dumps(body))
    res = run_cli("decide", str(path))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert f"{path}: this is a request body" in res.stderr and "--option" in res.stderr


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (("compare", "--sizes", "a"), "argument --sizes: expected an integer, got 'a'"),
        (("compare", "--sizes", "1"), "argument --sizes: must be >= 2"),
        (("compare", "--seeds", "0"), "argument --seeds: must be >= 1"),
        (("compare", "--time-limit", "nan"), "argument --time-limit: must be a positive"),
        (("study", "table1", "--runs", "-1"), "argument --runs: must be >= 1"),
        (("serve", "--port", "70000"), "argument --port: a TCP port is at most 65535"),
    ],
)
def test_cli_bad_arguments_are_one_line_naming_the_flag(
    args: tuple[str, ...], fragment: str
) -> None:
    res = run_cli(*args)
    assert res.returncode == 2
    assert fragment in res.stderr and "Traceback" not in res.stderr


@pytest.mark.parametrize("command", ["decide", "compare", "study"])
def test_cli_an_unknown_flag_shows_the_commands_usage(command: str) -> None:
    # it printed the top level's usage ("topoctl [-h] {demo,decide,...}")
    args = {"decide": ["decide", "x.json"], "compare": ["compare"], "study": ["study", "table1"]}
    res = run_cli(*args[command], "--jsn")
    assert res.returncode == 2
    assert f"topoctl {command}: error: unrecognized arguments: --jsn" in res.stderr
    assert f"usage: topoctl {command}" in res.stderr


def test_cli_unreadable_files_name_the_file(tmp_path: Path) -> None:
    binary, broken = tmp_path / "bin.json", tmp_path / "broken.json"
    binary.write_bytes(b"\xff\xfe{}")
    broken.write_text("{bad")
    missing, folder = tmp_path / "missing.json", tmp_path
    for path, fragment in (
        (binary, "not UTF-8 text"),
        (broken, "not valid JSON"),
        (missing, "no such file or directory"),  # was "[Errno 2] No such file ..."
        (folder, "is a directory"),
    ):
        res = run_cli("decide", str(path))
        assert res.returncode == 2 and "Traceback" not in res.stderr
        assert f"{path}: {fragment}" in res.stderr and "Errno" not in res.stderr


def test_cli_example_is_strict_json_and_null_budget_reads_back(tmp_path: Path) -> None:
    def no_constants(name: str) -> None:
        raise AssertionError(f"non-standard JSON constant {name}")

    text = run_cli("example").stdout
    data = json.loads(text, parse_constant=no_constants)
    assert data["parameters"]["budget"] is None  # no budget, as the service writes it
    path = tmp_path / "p.json"
    path.write_text(text)
    res = run_cli("decide", str(path), "--json")
    assert res.returncode == 0, res.stderr
    json.loads(res.stdout, parse_constant=no_constants)
    assert problem_from_dict(data).parameters.budget == float("inf")


@pytest.mark.parametrize("command", [["example"], ["demo", "--json"]])
def test_cli_output_into_a_closed_pipe_is_no_error(command: list[str]) -> None:
    # `topoctl decide f.json | head` used to exit 2 with "[Errno 32] Broken pipe", failing
    # pipelines under pipefail; a reader that stops reading is no error of the command
    read_end, write_end = os.pipe()
    os.close(read_end)  # every write now fails with EPIPE
    try:
        done = subprocess.run(
            [sys.executable, "-m", "topoctl", *command],
            stdout=write_end,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
            check=False,
        )
    finally:
        os.close(write_end)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""


def test_cli_started_with_stdout_closed_is_no_error() -> None:
    # `topoctl decide f.json >&-`: Python's sys.stdout is None; flushing it raised AttributeError
    done = subprocess.run(
        [sys.executable, "-m", "topoctl", "demo"],
        stderr=subprocess.PIPE,
        text=True,
        timeout=120,
        check=False,
        preexec_fn=lambda: os.close(1),  # the child starts with fd 1 closed
    )
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize("cached", [False, True])
def test_a_first_run_on_a_terminal_says_it_compiles(tmp_path: Path, cached: bool) -> None:
    # a reviewer's first `topoctl demo` sat silent for 31 s while numba compiled
    import os
    import pty
    import subprocess
    import sys

    if cached:
        (tmp_path / "_decremental_kernels.delete_link-1.py311.nbi").write_bytes(b"")
    code = (
        "from pathlib import Path; from topoctl.cli import first_run_notice;"
        f" first_run_notice(Path({str(tmp_path)!r}))"
    )
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    outputs = []
    for on_terminal in (True, False):
        leader, follower = pty.openpty()
        stderr = follower if on_terminal else subprocess.PIPE
        proc = subprocess.run([sys.executable, "-c", code], stderr=stderr, env=env, timeout=60)
        os.close(follower)
        if on_terminal:
            try:
                text = os.read(leader, 4096).decode()
            except OSError:  # nothing was written: Linux reports EIO once the child is gone
                text = ""
        else:
            text = proc.stderr.decode()
        os.close(leader)
        assert proc.returncode == 0
        outputs.append(text)
    assert ("compiling the numerical kernels" in outputs[0]) == (not cached)
    assert outputs[1] == ""  # never into a pipe or a file
