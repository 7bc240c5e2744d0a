"""solvers.register_method: a custom method runs through decide() under the common contract.

decide() validates a registered method's own options like the built-in ones, hands it the
scored problem, and checks its answer: a claim of OPTIMAL or FEASIBLE that breaks the
diameter bound, connectivity or the budget is downgraded to NO_SOLUTION_FOUND, naming why.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from solvers import (
    METHODS,
    Parameters,
    Problem,
    Status,
    UnknownOptionError,
    decide,
    method_options,
    register_method,
)
from solvers.geometry import Region
from solvers.methods.base import DecisionContext, MethodResult, OptionSpec

NAME = "test_register_method_custom"

# a 0.9 square of point regions: every side costs c_max R (1 - rho_m) = 0.4, diameter 2
SQUARE = [(0.0, 0.0), (0.9, 0.0), (0.9, 0.9), (0.0, 0.9)]
CYCLE = [(0, 1), (1, 2), (2, 3), (3, 0)]


def square(**par: Any) -> Problem:
    return Problem(
        nodes=list(range(4)),
        links=CYCLE,
        candidate_links=[(0, 2)],
        central_node=0,
        regions=[Region.ball([x, y, 0.0], 0.0) for x, y in SQUARE],
        parameters=Parameters(**par),
    )


@pytest.fixture
def seen() -> Iterator[list[DecisionContext]]:
    """Register the custom method for one test (recording its contexts), then remove it."""
    calls: list[DecisionContext] = []

    def method(ctx: DecisionContext) -> MethodResult:
        calls.append(ctx)
        m = len(ctx.problem.links)
        deleted = np.zeros(m, dtype=bool)
        deleted[: ctx.options["delete_first"]] = True  # the first indexed links
        status = Status(ctx.options["claim"])
        return MethodResult(
            deleted=deleted, added=np.zeros(0, dtype=np.int64), status=status, message="trust me"
        )

    assert NAME not in METHODS
    register_method(
        NAME,
        method,
        "Test method: deletes the first links and claims what it is told.",
        {
            "delete_first": OptionSpec(0, int, "how many links to delete", minimum=0, maximum=4),
            "claim": OptionSpec("OPTIMAL", str, "status claimed", choices=("OPTIMAL", "FEASIBLE")),
        },
    )
    try:
        yield calls
    finally:
        METHODS.pop(NAME, None)


def test_a_registered_method_is_listed_and_decide_runs_it(seen: list[DecisionContext]) -> None:
    assert NAME in METHODS and METHODS[NAME].summary.startswith("Test method")
    specs = method_options(NAME)
    assert {"delete_first", "claim", "reading", "seed", "validate"} <= set(specs)
    d = decide(square(diameter_bound=2), NAME)
    assert len(seen) == 1 and d.method == NAME
    # decide() filled in the defaults, common and own, and passed them to the method
    assert seen[0].options["delete_first"] == 0 and seen[0].options["claim"] == "OPTIMAL"
    assert d.options["delete_first"] == 0 and d.options["seed"] == 0
    assert len(seen[0].link_scores.estimated_cost) == 4
    np.testing.assert_allclose(seen[0].link_scores.estimated_cost, 0.4, atol=1e-12)
    # nothing deleted: the base graph, honestly OPTIMAL, with the common bookkeeping
    assert d.status is Status.OPTIMAL and d.message == "trust me"
    assert d.deleted_links == () and d.added_links == ()
    assert d.diameter_after_deletion == 2 and d.cost_after_deletion == pytest.approx(1.6)


@pytest.mark.parametrize(
    ("options", "named"),
    [
        ({"delete_first": 5}, "delete_first"),  # above its maximum
        ({"delete_first": -1}, "delete_first"),  # below its minimum
        ({"delete_first": "1"}, "delete_first"),  # wrong type
        ({"delete_first": True}, "delete_first"),  # a boolean is not an int here
        ({"claim": "INFEASIBLE"}, "claim"),  # not one of the choices
        ({"nonsense": 1}, "nonsense"),  # not an option of this method
        ({"candidate_order": "cost"}, "candidate_order"),  # greedy's, not this method's
    ],
)
def test_a_registered_method_s_options_are_validated(
    seen: list[DecisionContext], options: dict[str, Any], named: str
) -> None:
    with pytest.raises(UnknownOptionError) as err:
        decide(square(diameter_bound=2), NAME, **options)
    assert named in str(err.value)
    assert seen == []  # refused before the method ran


def test_the_given_options_reach_the_method(seen: list[DecisionContext]) -> None:
    d = decide(square(diameter_bound=3), NAME, delete_first=1, claim="FEASIBLE", seed=7)
    assert seen[0].options["delete_first"] == 1 and seen[0].options["seed"] == 7
    # one side of the square deleted: a path of 3 hops, within the bound of 3
    assert len(d.deleted_links) == 1 and d.diameter_after_deletion == 3
    assert d.status is Status.FEASIBLE and d.options["claim"] == "FEASIBLE"


@pytest.mark.parametrize("claim", ["OPTIMAL", "FEASIBLE"])
def test_a_false_claim_above_the_diameter_bound_is_downgraded(
    seen: list[DecisionContext], claim: str
) -> None:
    # deleting one side leaves a path of diameter 3 > 2: the claim is false
    d = decide(square(diameter_bound=2), NAME, delete_first=1, claim=claim)
    assert d.diameter_after_deletion == 3
    assert d.status is Status.NO_SOLUTION_FOUND
    assert "diameter 3 > diameter_bound 2" in d.message and "trust me" in d.message


def test_a_false_claim_of_a_disconnected_graph_is_downgraded(
    seen: list[DecisionContext],
) -> None:
    d = decide(square(diameter_bound=3), NAME, delete_first=4)
    assert d.diameter_after_deletion is None
    assert d.status is Status.NO_SOLUTION_FOUND and "disconnected" in d.message


def test_a_false_claim_over_the_budget_is_downgraded(seen: list[DecisionContext]) -> None:
    # keeping all four sides costs 1.6 > 1.3; a spanning path (1.2) would fit
    d = decide(square(diameter_bound=3, budget=1.3), NAME)
    assert not d.budget_met
    assert d.status is Status.NO_SOLUTION_FOUND and "budget" in d.message


def test_registering_a_name_again_replaces_the_method(seen: list[DecisionContext]) -> None:
    def keep(ctx: DecisionContext) -> MethodResult:
        deleted = np.zeros(len(ctx.problem.links), dtype=bool)
        return MethodResult(deleted, np.zeros(0, dtype=np.int64), Status.FEASIBLE, message="two")

    register_method(NAME, keep, "Test method, second version.")
    assert METHODS[NAME].fn is keep and "delete_first" not in method_options(NAME)
    d = decide(square(diameter_bound=2), NAME)
    assert d.message == "two" and seen == []
    with pytest.raises(UnknownOptionError):
        decide(square(diameter_bound=2), NAME, delete_first=1)
