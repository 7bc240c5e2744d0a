"""topoctl compare's numbers: each row against decide() run again on the rebuilt instance.

The instance of a row is rebuilt here from its (N, tau_D, seed) the way compare documents it
(3-D random geometric teams of :func:`solvers.examples.random_problem`, a fixed diameter
bound, c_bar = 0.02), decided again with the variant's method and options, and the row's
best bound and gap are recomputed from those decisions: the best bound is the largest bound
of the variants that bound the unrestricted problem (milp, relaxation), the gap of a
feasible row is (cost - best) / cost.
"""

from __future__ import annotations

from typing import Any

import pytest

from solvers import METHODS, Decision, Parameters, decide
from solvers.examples import random_problem
from topoctl.compare import VARIANTS, compare

# tau_D = 3 binds (the LP bound is below the optimum), 5 does not (an MST meets it)
SIZES, TAUS, SEEDS, TIME_LIMIT = [12], [3, 5], range(2), 20.0
BOUNDING = ("milp", "relaxation")  # the tree-mode milp only bounds trees


def _redecide(n: int, tau: int, seed: int, variant: str) -> Decision:
    par = Parameters(diameter_bound=tau, cost_threshold=0.02)
    problem, _ = random_problem(n, seed=seed, diameter_slack=None, parameters=par)
    method, options = VARIANTS[variant]
    opts: dict[str, Any] = dict(options)
    if "time_limit" in METHODS[method].options:
        opts["time_limit"] = TIME_LIMIT
    return decide(problem, method, **opts)


@pytest.fixture(scope="module")
def rows() -> list[dict[str, Any]]:
    return compare(SIZES, TAUS, SEEDS, workers=2, time_limit=TIME_LIMIT)


def test_every_row_is_the_decision_of_its_instance(rows: list[dict[str, Any]]) -> None:
    expected = {(n, t, s, v) for n in SIZES for t in TAUS for s in SEEDS for v in VARIANTS}
    assert {(r["n"], r["tau_D"], r["seed"], r["variant"]) for r in rows} == expected
    for r in rows:
        d = _redecide(r["n"], r["tau_D"], r["seed"], r["variant"])
        where = (r["seed"], r["variant"])
        assert r["status"] == d.status.value, where
        assert r["limit"] == d.limit.value, where
        assert r["cost"] == pytest.approx(d.cost_after_deletion, rel=1e-9, abs=1e-12), where
        assert r["diameter"] == d.diameter_after_deletion, where
        assert r["deleted"] == len(d.deleted_links), where
        if d.bound is None:
            assert r["bound"] is None, where
        else:
            assert r["bound"] == pytest.approx(d.bound, rel=1e-6, abs=1e-9), where


def test_best_bound_and_gap_are_recomputed_from_the_decisions(
    rows: list[dict[str, Any]],
) -> None:
    distinct_bounds = positive_gaps = 0
    instances = [(n, t, s) for n in SIZES for t in TAUS for s in SEEDS]
    for n, tau, seed in instances:
        mine = {v: _redecide(n, tau, seed, v) for v in VARIANTS}
        bounds = [b for b in (mine[v].bound for v in BOUNDING) if b is not None]
        assert bounds, (tau, seed)  # milp and relaxation prove bounds on these small instances
        best = max(bounds)
        distinct_bounds += max(bounds) - min(bounds) > 1e-6 * max(1.0, best)
        for r in (r for r in rows if (r["n"], r["tau_D"], r["seed"]) == (n, tau, seed)):
            assert r["best_bound"] == pytest.approx(best, rel=1e-6, abs=1e-9), r["variant"]
            d = mine[r["variant"]]
            if d.status.value not in ("OPTIMAL", "FEASIBLE"):
                assert r["gap"] is None, r["variant"]
                continue
            cost = d.cost_after_deletion
            gap = (cost - best) / cost
            assert r["gap"] == pytest.approx(gap, rel=1e-6, abs=1e-9), r["variant"]
            assert gap >= -1e-9  # a lower bound never exceeds a feasible cost
            positive_gaps += gap > 1e-3
    # the checks above tell max from min and cost from best only if these happen
    assert distinct_bounds >= 1 and positive_gaps >= 1
