"""The committed OpenAPI document and generated client match the app."""

from __future__ import annotations

import copy
import json
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from openapi_spec_validator import validate
from openapi_spec_validator.validation.exceptions import OpenAPIValidationError
from referencing.exceptions import Unresolvable

from topoctl.service_commands import openapi_document

ROOT = Path(__file__).resolve().parents[1]
DOCUMENT = ROOT / "openapi" / "openapi.json"

OPERATIONS = {
    ("post", "/v1/decisions"): "create_decision",
    ("post", "/v1/decisions/batch"): "create_decision_batch",
    ("post", "/v1/decisions/evaluate"): "evaluate_decision",
    ("post", "/v1/regions"): "build_regions",
    ("post", "/v1/scores"): "score_links",
    ("get", "/v1/methods"): "list_methods",
    ("get", "/v1/health/live"): "health_live",
    ("get", "/v1/health/ready"): "health_ready",
    ("get", "/v1/version"): "get_version",
}


def document() -> dict[str, Any]:
    return dict(json.loads(DOCUMENT.read_text(encoding="utf-8")))


def test_committed_document_is_the_apps() -> None:
    assert DOCUMENT.read_text(encoding="utf-8") == openapi_document(), (
        "openapi/openapi.json is stale: run python scripts/generate_client.py"
    )


def test_document_is_valid_openapi_3_1() -> None:
    # a client generator reads the document as OpenAPI 3.1; one that breaks the standard
    # (a dangling $ref, a missing required field) fails here rather than in a user's build
    doc = document()
    assert doc["openapi"].startswith("3.1.")
    validate(doc)
    broken = copy.deepcopy(doc)
    del broken["info"]["title"]
    with pytest.raises(OpenAPIValidationError, match="title"):
        validate(broken)
    dangling = copy.deepcopy(doc)
    dangling["components"]["schemas"]["Ball"]["properties"]["radius"] = {
        "$ref": "#/components/schemas/NoSuchSchema"
    }
    with pytest.raises(Unresolvable):
        validate(dangling)


def _inline_labels(node: Any, path: str = "") -> list[str]:
    """Paths of node-label schemas (integer or string) written out instead of referred to."""
    found = []
    if isinstance(node, dict):
        kinds = [m.get("type") for m in node.get("anyOf", []) if isinstance(m, dict)]
        if sorted(map(str, kinds)) == ["integer", "string"]:
            found.append(path)
        for key, value in node.items():
            found += _inline_labels(value, f"{path}/{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            found += _inline_labels(value, f"{path}/{i}")
    return found


def test_node_labels_and_links_are_one_component_each() -> None:
    # a generator gives each component one named type (NodeId, Link), instead of a copy per
    # field; the field's own description stays beside the $ref
    schemas = document()["components"]["schemas"]
    label, link = {"$ref": "#/components/schemas/NodeId"}, {"$ref": "#/components/schemas/Link"}
    assert schemas["Link"]["items"] == label
    assert schemas["Link"]["minItems"] == schemas["Link"]["maxItems"] == 2
    problem = schemas["Problem"]["properties"]
    assert problem["central_node"] == {**label, "description": "The current central node."}
    assert problem["nodes"]["items"] == label
    assert problem["links"]["items"] == problem["candidate_links"]["items"] == link
    assert schemas["Decision"]["properties"]["deleted_links"]["items"] == link
    assert schemas["LinkScore"]["properties"]["link"]["$ref"] == link["$ref"]
    assert schemas["RegionsRequest"]["properties"]["central_node"]["$ref"] == label["$ref"]
    # the only copy: the free-form details, whose schema pydantic cannot give a $ref (an
    # error's loc holds field names and indices, not labels)
    inline = _inline_labels({k: v for k, v in schemas.items() if k != "NodeId"})
    assert inline == [
        "/Decision/properties/details/properties/sources/items",
        "/FieldError/properties/loc/items",
    ]


def test_every_property_is_described() -> None:
    # generated clients turn these into their docstrings and doc comments
    schemas = document()["components"]["schemas"]
    bare = [
        f"{name}.{prop}"
        for name, schema in schemas.items()
        for prop, spec in schema.get("properties", {}).items()
        if not spec.get("description")
    ]
    assert bare == []


def test_operation_ids_are_clean_and_complete() -> None:
    doc = document()
    found = {
        (method, path): op["operationId"]
        for path, item in doc["paths"].items()
        for method, op in item.items()
    }
    assert found == OPERATIONS


def test_posts_declare_their_error_answers() -> None:
    doc = document()
    for (method, path), _ in OPERATIONS.items():
        if method != "post":
            continue
        responses = doc["paths"][path][method]["responses"]
        for code in ("200", "413", "415", "422"):
            assert code in responses, f"{method} {path} does not declare {code}"
        if path == "/v1/decisions/batch":  # a full pool is each item's 503, not the batch's
            assert "503" not in responses
            continue
        assert "Retry-After" in responses["503"].get("headers", {}), path


def test_every_answer_says_what_it_is_and_every_operation_its_500() -> None:
    # FastAPI's "Successful Response" told a generated client nothing; the middleware's
    # JSON 500 can come from any endpoint, the GETs included
    doc = document()
    for (method, path), _ in OPERATIONS.items():
        responses = doc["paths"][path][method]["responses"]
        assert responses["200"]["description"] != "Successful Response", path
        assert responses["500"]["content"]["application/json"]["schema"] == {
            "$ref": "#/components/schemas/ErrorMessage"
        }, path


def test_the_time_limit_says_what_its_clock_covers_over_http() -> None:
    # the core's text says scoring is excluded; over HTTP the clock starts at arrival
    from service.config import Settings
    from service.routers.methods import methods_listing

    described = document()["components"]["schemas"]["Options"]["properties"]["time_limit"]
    assert "counts from the arrival" in described["description"]
    # a server whose largest limit is below the default lists (and uses) the largest
    for max_time_limit, default in ((3.0, 3.0), (120.0, 10.0)):
        listing = methods_listing(Settings(max_time_limit=max_time_limit))
        for method in listing["methods"]:
            for option in method["options"]:
                if option["name"] == "time_limit":
                    assert (option["default"], option["maximum"]) == (default, max_time_limit)
                    assert "counts from the arrival" in option["description"]


def test_request_and_response_schemas_carry_examples() -> None:
    doc = document()
    schemas = doc["components"]["schemas"]
    generated = {"Limit", "Status"}  # the core's enums
    for name, schema in schemas.items():
        if name in generated or "enum" in schema:
            continue
        assert schema.get("examples"), f"schema {name} has no example"


def test_each_option_choice_set_is_one_shared_component() -> None:
    # a choice set written inline in both the scoring options and Options became two enum classes
    # in the generated client (options_reading_type_0 and scoring_options_reading_type_0);
    # the choices themselves are pinned to the registry by tests/test_options_schema.py
    schemas = document()["components"]["schemas"]

    def refs(model: str) -> dict[str, str]:
        out = {}
        for name, prop in schemas[model]["properties"].items():
            assert "enum" not in prop and all("enum" not in a for a in prop.get("anyOf", []))
            for ref in (a["$ref"] for a in prop.get("anyOf", []) if "$ref" in a):
                out[name] = ref
        return out

    scoring, every = refs("LinkScoreOptions"), refs("Options")
    assert scoring and scoring.items() <= every.items()
    assert all("enum" in schemas[ref.rsplit("/", 1)[1]] for ref in every.values())
    models = ROOT / "client" / "topoctl_client" / "models"
    assert not sorted(p.name for p in models.glob("*options_*_type_0.py"))


def test_every_method_field_refers_to_one_method_component() -> None:
    # written inline, the optional method of EvaluateRequest became a second enum class in the
    # client (evaluate_request_method_type_0) beside DecisionRequest's
    from solvers import METHODS

    schemas = document()["components"]["schemas"]
    assert schemas["Method"]["enum"] == list(METHODS)
    for model in ("DecisionRequest", "EvaluateRequest"):
        prop = schemas[model]["properties"]["method"]
        refs = [prop.get("$ref")] + [a.get("$ref") for a in prop.get("anyOf", [])]
        assert "#/components/schemas/Method" in refs, model
    models = ROOT / "client" / "topoctl_client" / "models"
    assert sorted(p.name for p in models.glob("*method*.py")) == [
        "method.py",
        "method_info.py",
        "methods_response.py",
        "score_method.py",
    ]


def test_typed_clients_get_64_bit_integers_and_this_services_422() -> None:
    # without a format, Go and Java generators make integers 32-bit; FastAPI's default 422
    # declared detail optional and an input echo the answers never carry
    doc = document()

    def integers(node: Any, path: str) -> Iterator[tuple[str, dict[str, Any]]]:
        if isinstance(node, dict):
            if node.get("type") == "integer":
                yield path, node
            for key, value in node.items():
                if key == "properties":  # names to schemas: a property may be named "default"
                    for name, schema in value.items():
                        yield from integers(schema, f"{path}/properties/{name}")
                elif key not in ("examples", "example", "default", "enum"):
                    yield from integers(value, f"{path}/{key}")
        elif isinstance(node, list):
            for k, value in enumerate(node):
                yield from integers(value, f"{path}/{k}")

    found = list(integers(doc, ""))
    assert len(found) > 20
    assert [p for p, schema in found if schema.get("format") != "int64"] == []
    schemas = doc["components"]["schemas"]
    assert "HTTPValidationError" not in schemas
    assert "detail" in schemas["ValidationErrors"]["required"]
    for path, ops in doc["paths"].items():
        for verb, op in ops.items():
            if verb == "post":
                answer = op["responses"]["422"]["content"]["application/json"]["schema"]
                assert answer == {"$ref": "#/components/schemas/ValidationErrors"}, path
            if "503" in op["responses"] and "headers" in op["responses"]["503"]:
                assert op["responses"]["503"]["headers"]["Retry-After"]["required"] is True
    method = schemas["Decision"]["properties"]["method"]
    assert method.get("$ref") == "#/components/schemas/Method"  # evaluate takes it as is


def test_every_published_example_validates_against_its_schema() -> None:
    # FastAPI strips nulls from examples when it writes the document; the service puts
    # them back, or examples like Decision's (bound: null, a required field) fail their schema
    from jsonschema import Draft202012Validator

    doc = document()
    for name, schema in doc["components"]["schemas"].items():
        validator = Draft202012Validator(
            {"$ref": f"#/components/schemas/{name}", "components": doc["components"]}
        )
        for k, example in enumerate(schema.get("examples", [])):
            errors = [e.message for e in validator.iter_errors(example)]
            assert not errors, f"{name} example {k}: {errors}"


@pytest.mark.parametrize(
    ("method", "options"),
    [
        ("milp", {"time_limit": 10.0}),
        ("milp", {"formulation": "layered", "time_limit": 10.0}),
        ("milp", {"tree": True, "time_limit": 10.0}),
        ("relaxation", {"time_limit": 10.0}),
        ("mst_diameter", {}),
        ("greedy", {}),
    ],
)
def test_each_methods_details_are_typed_by_the_document(
    method: str, options: dict[str, Any]
) -> None:
    # details was a bare object: clients in typed languages read every value as unknown
    from jsonschema import Draft202012Validator

    from solvers import decide
    from solvers.examples import random_problem
    from solvers.interchange import decision_to_dict

    schema = document()["components"]["schemas"]["Decision"]["properties"]["details"]
    problem, _ = random_problem(16, seed=1, diameter_slack=1)
    details = decision_to_dict(decide(problem, method, **options))["details"]
    assert set(details) <= set(schema["properties"]), set(details) - set(schema["properties"])
    errors = [e.message for e in Draft202012Validator(schema).iter_errors(details)]
    assert not errors, (details, errors)


def test_generated_client_is_current() -> None:
    """Regenerate with the pinned openapi-python-client and compare file by file."""
    run = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "generate_client.py"), "--check"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stdout + run.stderr


def test_client_installs_as_a_package(tmp_path: Path) -> None:
    # an external simulator installs the client with pip; copy it so the build stays out
    # of the tree
    source = tmp_path / "client"
    shutil.copytree(ROOT / "client", source, ignore=shutil.ignore_patterns("__pycache__"))
    site = tmp_path / "site"
    pip = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(site)]
    run = subprocess.run([*pip, str(source)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    (meta,) = site.glob("topoctl_client-*.dist-info/METADATA")
    requires = {line.split(":", 1)[1].strip().split(">")[0] for line in
                meta.read_text().splitlines() if line.startswith("Requires-Dist:")}  # fmt: skip
    assert requires == {"httpx", "attrs"}
    probe = "import topoctl_client.api.decisions.create_decision as c; print(c.__file__)"
    out = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True, text=True, timeout=60, cwd=tmp_path, env={"PYTHONPATH": str(site)},
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().startswith(str(site))
