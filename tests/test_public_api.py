"""The public API of the decision core is pinned: changing it must be deliberate."""

from __future__ import annotations

import importlib
import pickle

import solvers

EXPECTED = {
    "COMMON_OPTIONS",
    "METHODS",
    "Decision",
    "Evaluation",
    "InvalidProblemError",
    "Limit",
    "Link",
    "LinkScoreTable",
    "Node",
    "Parameters",
    "Problem",
    "Region",
    "Status",
    "Timings",
    "TopoctlError",
    "UnknownMethodError",
    "UnknownOptionError",
    "decide",
    "evaluate",
    "method_options",
    "register_method",
    "score_links",
}


def test_solvers_public_names() -> None:
    assert set(solvers.__all__) == EXPECTED
    for name in EXPECTED:
        assert hasattr(solvers, name), name


def test_registered_methods() -> None:
    assert {"greedy", "mst", "mst_diameter", "milp", "relaxation"} <= set(solvers.METHODS)
    for name, spec in solvers.METHODS.items():
        assert spec.name == name and spec.summary
        assert set(solvers.COMMON_OPTIONS) <= set(solvers.method_options(name))


def test_every_module_declares_all() -> None:
    modules = [
        "solvers.geometry",
        "solvers.problem",
        "solvers.decision",
        "solvers.decide",
        "solvers.evaluate",
        "solvers.link_report",
        "solvers.errors",
        "solvers.model",
        "solvers.regions",
        "solvers.reports",
        "solvers.ballsets",
        "solvers.graph",
        "solvers.decremental",
        "solvers.examples",
        "solvers.interchange",
        "solvers.scores",
        "solvers.scores.balls",
        "solvers.scores.sampling",
        "solvers.scores.planning",
        "solvers.scores.sobol",
        "solvers.scores.bounds",
        "solvers.scores.bounds_kernels",
        "solvers.scores.intersections",
        "solvers.scores.montecarlo",
        "solvers.methods.base",
        "solvers.methods.greedy",
        "solvers.methods.mst",
        "solvers.methods.mip",
        "solvers.methods.milp",
        "solvers.methods.covering",
        "solvers.methods.covering_cuts",
        "solvers.methods.layered",
        "solvers.methods.layered_solve",
        "solvers.methods.relaxation",
    ]
    for name in modules:
        module = importlib.import_module(name)
        exported = getattr(module, "__all__", None)
        assert exported is not None, f"{name} has no __all__"
        for attr in exported:
            assert hasattr(module, attr), f"{name}.__all__ names missing {attr}"


def test_solvers_never_imports_service() -> None:
    import pathlib

    root = pathlib.Path(solvers.__file__).parent
    for path in root.rglob("*.py"):
        text = path.read_text()
        assert "import service" not in text and "from service" not in text, path


def test_errors_survive_pickling_with_their_fields() -> None:
    # errors raised in worker processes (compare, study, the service pool) are pickled
    from solvers import InvalidProblemError, UnknownMethodError, UnknownOptionError

    for error in (
        InvalidProblemError("links[3]", "self-loop"),
        UnknownMethodError("simplex", ["greedy", "milp"]),
        UnknownOptionError("greedy", "time_limit", "not an option"),
    ):
        again = pickle.loads(pickle.dumps(error))
        assert type(again) is type(error) and str(again) == str(error)
        assert vars(again) == vars(error)
