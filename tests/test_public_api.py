"""The public API of the decision core is pinned: changing it must be deliberate."""

from __future__ import annotations

import importlib
import pickle
import pkgutil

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
    # every public module of the packages, found rather than listed (a hand-written list
    # had missed new modules); package __init__ files without code are exempt
    for package in (solvers, importlib.import_module("sim")):
        for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
            if any(part.startswith("_") for part in info.name.split(".")):
                continue
            module = importlib.import_module(info.name)
            exported = getattr(module, "__all__", None)
            if exported is None and info.ispkg and not _defines_anything(module):
                continue
            assert exported is not None, f"{info.name} has no __all__"
            for attr in exported:
                assert hasattr(module, attr), f"{info.name}.__all__ names missing {attr}"


def _defines_anything(module: object) -> bool:
    return any(
        getattr(value, "__module__", None) == module.__name__  # type: ignore[attr-defined]
        for value in vars(module).values()
    )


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
