"""End to end: the generated client (client/topoctl_client) against the real server.

Every endpoint is called through the client that openapi-python-client made from the
committed document, on a uvicorn server on 127.0.0.1; the answers are parsed into the
client's models and checked against the decision core called in process.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from solvers import decide, evaluate
from solvers.examples import example_problem, random_problem
from solvers.interchange import problem_from_dict, problem_to_dict

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "client"))

from topoctl_client import Client  # noqa: E402
from topoctl_client.api.decisions import (  # noqa: E402
    create_decision,
    create_decision_batch,
    evaluate_decision,
)
from topoctl_client.api.health import health_live, health_ready  # noqa: E402
from topoctl_client.api.meta import get_version  # noqa: E402
from topoctl_client.api.methods import list_methods  # noqa: E402
from topoctl_client.api.regions import build_regions  # noqa: E402
from topoctl_client.models import (  # noqa: E402
    BatchItemDecision,
    BatchItemError,
    Decision,
    DecisionBatchRequest,
    DecisionBatchResponse,
    DecisionRequest,
    EvaluateRequest,
    Evaluation,
    MethodsResponse,
    RegionsRequest,
    RegionsResponse,
    ValidationErrors,
)
from topoctl_client.types import Unset  # noqa: E402

EXAMPLES = json.loads((ROOT / "openapi" / "openapi.json").read_text())["components"]["schemas"]


@pytest.fixture(scope="module")
def client(live_server: str) -> Iterator[Client]:
    with Client(base_url=live_server, timeout=60.0) as c:
        yield c


def problem_body(n: int, seed: int) -> dict[str, Any]:
    return json_ready(problem_to_dict(random_problem(n, seed=seed)[0]))


def json_ready(body: dict[str, Any]) -> dict[str, Any]:
    """Strict JSON has no Infinity: "no budget" is null."""
    if body["parameters"]["budget"] == float("inf"):
        body["parameters"]["budget"] = None
    return body


def test_health_and_version(client: Client) -> None:
    live = health_live.sync_detailed(client=client)
    ready = health_ready.sync_detailed(client=client)
    version = get_version.sync(client=client)
    assert live.status_code == 200 and ready.status_code == 200
    assert version is not None and version.versions.topoctl


def test_methods_lists_the_registry(client: Client) -> None:
    from solvers import METHODS, method_options

    answer = list_methods.sync(client=client)
    assert isinstance(answer, MethodsResponse)
    names = {m.name for m in answer.methods}
    assert names == set(METHODS)
    milp = next(m for m in answer.methods if m.name == "milp")
    assert {o.name for o in milp.options} <= set(method_options("milp"))
    assert "time_limit" in {o.name for o in milp.options}


@pytest.mark.parametrize(
    ("method", "options"),
    [("greedy", {}), ("greedy", {"candidate_order": "paper"}), ("mst_diameter", {}),
     ("milp", {"time_limit": 5.0}), ("relaxation", {"time_limit": 5.0})],
)  # fmt: skip
def test_decision_equals_the_core(client: Client, method: str, options: dict[str, Any]) -> None:
    body = {"problem": problem_body(14, 3), "method": method, "options": options}
    answer = create_decision.sync_detailed(client=client, body=DecisionRequest.from_dict(body))
    assert answer.status_code == 200, answer.content
    got = answer.parsed
    assert isinstance(got, Decision)
    local = decide(random_problem(14, seed=3)[0], method, **options)
    assert got.status.value == local.status.value
    assert sorted(map(tuple, got.deleted_links)) == sorted(local.deleted_links)
    assert sorted(map(tuple, got.added_links)) == sorted(local.added_links)
    assert got.central_node == local.central_node
    assert got.cost_after_deletion == pytest.approx(local.cost_after_deletion, abs=1e-9)
    assert got.provenance.method == method and len(got.provenance.input_hash) == 64


def test_bad_request_is_a_parsed_422(client: Client) -> None:
    body = {"problem": problem_body(8, 0), "method": "greedy"}
    body["problem"]["links"].append([0, 0])
    answer = create_decision.sync_detailed(client=client, body=DecisionRequest.from_dict(body))
    assert answer.status_code == 422
    assert isinstance(answer.parsed, ValidationErrors)
    assert answer.parsed.detail and "links" in [str(p) for p in answer.parsed.detail[0].loc]
    # a check that compared with a value reports it in ctx
    body = {"problem": problem_body(8, 0), "method": "greedy", "options": {"score_samples": 0}}
    answer = create_decision.sync_detailed(client=client, body=DecisionRequest.from_dict(body))
    assert isinstance(answer.parsed, ValidationErrors)
    ctx = answer.parsed.detail[0].ctx
    assert ctx is not None and not isinstance(ctx, Unset), answer.content
    assert ctx.to_dict() == {"ge": 1}


def test_batch_answers_each_item(client: Client) -> None:
    good = {"problem": problem_body(10, 1), "method": "greedy"}
    bad = {"problem": problem_body(10, 2), "method": "greedy"}
    bad["problem"]["regions"][0]["radius"] = -1.0
    request = DecisionBatchRequest.from_dict({"items": [good, bad, good]})
    answer = create_decision_batch.sync(client=client, body=request)
    assert isinstance(answer, DecisionBatchResponse)
    codes = [item.status_code for item in answer.items]
    assert codes == [200, 422, 200]
    # the union is parsed by kind: a decided item's decision is no Optional
    decided, refused, again = answer.items
    assert isinstance(decided, BatchItemDecision) and isinstance(again, BatchItemDecision)
    assert isinstance(refused, BatchItemError) and refused.decision is None
    assert isinstance(refused.detail, list) and refused.detail[0].loc[-1] == "radius"
    first, third = decided.decision, again.decision
    assert isinstance(first, Decision) and isinstance(third, Decision)
    assert first.to_dict() | {"timings": None} == third.to_dict() | {"timings": None}


def test_evaluate_equals_the_core(client: Client) -> None:
    problem = random_problem(12, seed=5)[0]
    deleted = [list(problem.links[0]), list(problem.links[3])]
    body = {
        "problem": json_ready(problem_to_dict(problem)),
        "deleted_links": deleted,
        "added_links": [],
    }
    answer = evaluate_decision.sync(client=client, body=EvaluateRequest.from_dict(body))
    assert isinstance(answer, Evaluation)
    local = evaluate(problem, [tuple(e) for e in deleted], [])
    assert answer.cost_after_deletion == pytest.approx(local.cost_after_deletion, abs=1e-9)
    assert answer.connected_after_deletion == local.connected_after_deletion
    assert answer.feasible == local.feasible


def test_regions_chain_into_a_decision(client: Client) -> None:
    example = EXAMPLES["RegionsRequest"]["examples"][0]
    regions = build_regions.sync(client=client, body=RegionsRequest.from_dict(example))
    assert isinstance(regions, RegionsResponse)
    assert len(regions.regions) == len(example["nodes"])
    problem = {
        "nodes": example["nodes"],
        "links": example["links"],
        "candidate_links": [],
        "central_node": example["central_node"],
        "regions": [r.to_dict() for r in regions.regions],
    }
    answer = create_decision.sync_detailed(
        client=client, body=DecisionRequest.from_dict({"problem": problem})
    )
    assert answer.status_code == 200, answer.content


@pytest.mark.parametrize("name", ["DecisionRequest", "EvaluateRequest", "DecisionBatchRequest"])
def test_documented_examples_are_accepted(client: Client, name: str) -> None:
    example = EXAMPLES[name]["examples"][0]
    call = {
        "DecisionRequest": (create_decision, DecisionRequest),
        "EvaluateRequest": (evaluate_decision, EvaluateRequest),
        "DecisionBatchRequest": (create_decision_batch, DecisionBatchRequest),
    }[name]
    answer = call[0].sync_detailed(client=client, body=call[1].from_dict(example))
    assert answer.status_code == 200, answer.content


def _readme_client_example() -> str:
    """The README's Python example for another project (the block that imports httpx)."""
    readme = (ROOT / "README.md").read_text()
    start = readme.index("```python\nimport httpx")
    return readme[start + len("```python\n") : readme.index("```\n", start + 10)]


def test_the_readme_client_example_runs_as_written(live_server: str) -> None:
    # the README's example for another project: the client alone, plain dicts, no solvers
    code = _readme_client_example()
    assert "solvers" not in code
    assert code.count("http://127.0.0.1:8000") == 1
    scope: dict[str, Any] = {}
    exec(
        code.replace("http://127.0.0.1:8000", live_server).replace("print(", "(lambda *a: a)("),
        scope,
    )
    answer = scope["answer"]
    assert isinstance(answer, Decision)
    reference = decide(problem_from_dict(scope["problem"]), "milp", time_limit=2.0)
    assert answer.status.value == reference.status.value == "OPTIMAL"
    assert [list(e) for e in reference.deleted_links] == answer.deleted_links
    assert answer.central_node == reference.central_node


@pytest.mark.parametrize(
    ("written", "edited", "said"),
    [
        # a refusal names its field
        ('"diameter_bound": 2', '"diameter_bound": -1', r"refused: .*diameter_bound"),
        # from_dict drops unknown keys: the misspelt option reached the server as {} and
        # milp ran with its default 10 s limit (a reviewer); the example's check stops it
        (
            '{"time_limit": 2.0}',
            '{"time_limt": 2.0}',
            r"unknown fields in the request: .*time_limt",
        ),
    ],
)
def test_the_readme_client_example_stops_on_bad_input(
    live_server: str, written: str, edited: str, said: str
) -> None:
    code = _readme_client_example()
    assert code.count(written) == 1
    bad = code.replace("http://127.0.0.1:8000", live_server).replace(written, edited)
    with pytest.raises(SystemExit, match=said):
        exec(bad, {})


def test_from_dict_drops_a_field_the_schema_does_not_know() -> None:
    # the generator's behaviour that the README example's check is for
    dropped = DecisionRequest.from_dict({"problem": problem_to_dict(example_problem()),
                                         "options": {"time_limt": 2.0}})  # fmt: skip
    assert dropped.to_dict()["options"] == {}
