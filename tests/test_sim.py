"""The simulator: determinism, physical invariants, soundness, protocol timing, backends."""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim import SimConfig, simulate
from sim.dynamics import advance, restrain
from sim.engine import in_process_decider, run
from sim.scenario import Scenario, current, draw_scenario
from sim.state import CENTRAL, RESTRAINT_TOL, Metrics, SimState, constants, initial_state
from solvers import decide
from solvers.errors import InvalidProblemError, UnknownOptionError
from solvers.interchange import decision_to_dict, problem_from_dict, problem_to_dict
from solvers.model import link_cost
from solvers.problem import Problem

SHORT = SimConfig(n_robots=12, steps=200)
DELAYED = ("A", "D", "milp", "relaxation")
FEASIBLE = ("FEASIBLE", "OPTIMAL")


def _links(adj: np.ndarray) -> set[tuple[int, int]]:
    return {(int(i), int(j)) for i, j in np.argwhere(np.triu(adj))}


def _lengths(points: np.ndarray, links: set[tuple[int, int]]) -> dict[tuple[int, int], float]:
    return {(i, j): float(np.linalg.norm(points[i] - points[j])) for i, j in links}


# --- configuration and scenario -------------------------------------------------------------


def test_config_round_trip_and_errors() -> None:
    cfg = SimConfig(dimension=3, decision_options={"time_limit": 2.0})
    again = SimConfig.from_dict(json.loads(json.dumps(cfg.to_dict())))
    assert again == cfg
    assert cfg.plan_radius == pytest.approx(cfg.communication_radius - 2 * 0.5 / 1.0)
    bad: dict[str, Any]
    for bad in ({"gain": 0.5}, {"hop_delay": 0.25, "dt": 0.1}, {"dimension": 4}, {"c_max": 0}):
        with pytest.raises(InvalidProblemError):
            SimConfig(**bad)
    with pytest.raises(InvalidProblemError):
        SimConfig.from_dict({"n_robot": 3})


def test_settings_that_break_the_estimator_or_no_method_takes_are_refused_up_front() -> None:
    # every hop takes hop_delay: at v * hop_delay < R a report would outrun the signal and
    # the regions missed robots by up to 0.77 m (a reviewer's signal_speed=10)
    with pytest.raises(InvalidProblemError, match="signal_speed \\* hop_delay = 5 m") as err:
        SimConfig(signal_speed=10.0)
    assert err.value.field == "signal_speed"
    SimConfig(signal_speed=20.0)  # 10 m: exactly R, sound
    # ... also when the product rounds just below R (3 * 0.3 = 0.8999999999999999)
    SimConfig(signal_speed=3.0, hop_delay=0.3, communication_radius=0.9, link_margin=0.1)
    # an option value no method takes (a study of A alone ran silently with it)
    with pytest.raises(InvalidProblemError, match=r"must be >= 0\.001") as err:
        SimConfig(decision_options={"time_limit": -1})
    assert err.value.field == "decision_options.time_limit"
    SimConfig(decision_options={"objective": "keep_most"})  # milp takes it, relaxation not
    # numpy scalars, as the core takes them, stored as Python's (a study wrote its files
    # with json at the end of every run: np.int64 failed there)
    numpy_seed = SimConfig(decision_options={"seed": np.int64(3)})
    assert type(numpy_seed.decision_options["seed"]) is int
    json.dumps(numpy_seed.to_dict())


def test_decision_options_reach_the_methods_that_take_them() -> None:
    with pytest.raises(InvalidProblemError) as err:
        SimConfig(decision_options={"foo": 1})
    assert err.value.field == "decision_options.foo"
    # time_limit is a milp option: greedy (A) runs without it, as if it were not given
    cfg = dataclasses.replace(SHORT, steps=80, decision_options={"time_limit": 5.0})
    plain = dataclasses.replace(cfg, decision_options={})
    with_option, without = (simulate(c, "A", 3).deterministic_dict() for c in (cfg, plain))
    assert with_option.pop("config") != without.pop("config")  # only the config differs
    assert with_option == without
    milp = simulate(cfg, "milp", 3)
    assert len(milp.decisions) == 2 and all(d.status in FEASIBLE for d in milp.decisions)
    # ... and does reach the method: a value that milp takes and relaxation refuses is an
    # error there (a value no method takes is refused by the config itself)
    keep_most = dataclasses.replace(cfg, decision_options={"objective": "keep_most"})
    with pytest.raises(UnknownOptionError, match="objective"):
        simulate(keep_most, "relaxation", 3)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.0, 500.0), st.integers(2, 3))
def test_current_field_never_exceeds_its_bound(seed: int, t: float, dim: int) -> None:
    cfg = SimConfig(n_robots=4, dimension=dim, disturbance_bound=0.7)
    sc = draw_scenario(cfg, seed)
    points = np.random.default_rng(seed).uniform(-100, 100, size=(200, dim))
    norms = np.linalg.norm(current(sc, t, points), axis=1)
    assert norms.max() <= 0.7 * (1 + 1e-12)


def test_scenario_depends_on_the_seed_only() -> None:
    a, b = draw_scenario(SHORT, (4, 1)), draw_scenario(SHORT, (4, 1))
    assert all(np.array_equal(getattr(a, f), getattr(b, f)) for f in vars(a))
    assert not np.array_equal(a.start, draw_scenario(SHORT, (4, 2)).start)


# --- the restraint ---------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 100_000), st.integers(2, 3), st.integers(0, 6))
def test_restrain_keeps_every_link_within_the_planning_radius(
    seed: int, dim: int, sweeps: int
) -> None:
    rng = np.random.default_rng(seed)
    n, radius = 8, 1.0
    ref = rng.uniform(0, 2.0, size=(n, dim))
    gap = np.linalg.norm(ref[:, None] - ref[None], axis=-1)
    links = np.argwhere(np.triu(gap <= radius, 1))
    step = rng.normal(scale=0.3, size=(n, dim))
    out = restrain(ref, step, links, radius, 1e-12, sweeps)
    moved = ref + out
    assert np.all(np.linalg.norm(moved[links[:, 0]] - moved[links[:, 1]], axis=1) <= radius + 1e-9)
    # a robot on no violated link keeps its step when nothing needed restraining
    free = restrain(ref, 0.0 * step, links, radius, 1e-12, sweeps)
    assert np.array_equal(free, 0.0 * step)


def test_restrain_lets_a_robot_slide_along_its_link() -> None:
    ref = np.array([[0.0, 0.0], [1.0, 0.0]])
    out = restrain(ref, np.array([[0.0, 0.0], [0.1, 0.1]]), np.array([[0, 1]]), 1.0, 0.0, 4)
    assert np.linalg.norm(ref[1] + out[1] - ref[0] - out[0]) == pytest.approx(1.0)
    assert out[1, 1] > 0.05  # the tangential part of the step survives


# --- communication protocol ------------------------------------------------------------------


def test_reports_age_one_hop_delay_per_hop_on_a_path() -> None:
    cfg = SimConfig(n_robots=6, disturbance_bound=0.0, link_margin=0.0)
    spacing = 0.8 * cfg.plan_radius
    start = np.zeros((6, 2))
    start[:, 0] = spacing * np.arange(6)
    zero = np.zeros((1, 2))
    sc = Scenario(start, start.copy(), zero, zero, np.zeros(1), np.zeros(1))
    state = initial_state(cfg, sc, 2)
    assert _links(state.real) == {(i, i + 1) for i in range(5)}
    floats, ints = constants(cfg)
    steps = 10 * cfg.hop_steps + 3
    advance(state, sc, floats, ints, 0, steps, Metrics.empty(steps))
    last_round = (steps // cfg.hop_steps) * cfg.hop_steps * cfg.dt
    hops = np.abs(np.arange(6)[:, None] - np.arange(6)[None, :])
    assert np.allclose(state.table_time, last_round - cfg.hop_delay * hops)
    assert np.allclose(state.table_pos, start[None, :, :])


# --- whole runs ------------------------------------------------------------------------------


SNAPPY: dict[str, Any] = {
    "link_margin": 0.0,
    "disturbance_bound": 2.0,
    "disturbance_wavelength": (5.0, 10.0),
}


def test_same_seed_same_result() -> None:
    first = simulate(SHORT, "A", 11).deterministic_dict()
    assert simulate(SHORT, "A", 11).deterministic_dict() == first
    assert simulate(SHORT, "A", 12).deterministic_dict() != first


@pytest.mark.parametrize(
    ("method", "changes"),
    [
        ("A", {}),
        ("C", {"dimension": 3}),
        ("D", {"goal_rule": "scatter", "steps": 400}),  # additions, confirmations
        ("A", SNAPPY),  # breaks and their news
    ],
)
def test_compiled_kernel_matches_the_numpy_step(method: str, changes: dict[str, Any]) -> None:
    cfg = dataclasses.replace(SHORT, **changes)
    fast = simulate(cfg, method, 0)
    ref = simulate(dataclasses.replace(cfg, backend="numpy"), method, 0)
    for name, value in vars(fast.metrics).items():
        if name == "cost":  # summation order differs
            np.testing.assert_allclose(value, ref.metrics.cost, rtol=1e-12, atol=1e-12)
        elif name != "decision_time":
            np.testing.assert_array_equal(value, getattr(ref.metrics, name), err_msg=name)
    np.testing.assert_allclose(fast.final.positions, ref.final.positions, atol=1e-12)
    assert [d.status for d in fast.decisions] == [d.status for d in ref.decisions]
    if changes is SNAPPY:
        assert fast.total_broken > 0
    if "goal_rule" in changes:
        assert sum(d.added for d in fast.decisions) > 0


def test_full_length_run_of_the_table_1_setup() -> None:
    res = simulate(SimConfig(), "A", 0)
    assert len(res.decisions) == 75 and res.total_broken == 0
    assert all(d.status in FEASIBLE for d in res.decisions)
    assert res.metrics.diameter.max() <= 8 and res.cumulative_cost > 0


def _checked_run(
    config: SimConfig, method: str, seed: int, decider: Any = None
) -> tuple[Any, list[dict[str, Any]]]:
    """Run with an observer recording, per step, what the invariant tests need."""
    seen: list[dict[str, Any]] = []

    def observer(k: int, s: SimState) -> None:
        seen.append(
            {
                "pos": s.pos.copy(),
                "ref": s.ref.copy(),
                "real": _links(s.real),
                "central": _links(s.central),
                "deleting": {(int(i), int(j)) for i, j in np.argwhere(s.delete_at == k + 1)},
                "central_node": int(s.flags[CENTRAL]),
            }
        )

    return run(config, method, seed, decider=decider, observer=observer), seen


@pytest.mark.parametrize("method", ["A", "C"])
def test_kept_links_stay_within_range_and_tracking_error_is_bounded(method: str) -> None:
    cfg = dataclasses.replace(SHORT, steps=160)
    res, seen = _checked_run(cfg, method, 3)
    assert res.total_broken == 0
    big_r, plan = cfg.communication_radius, cfg.plan_radius
    for k, s in enumerate(seen):
        assert max(_lengths(s["pos"], s["real"]).values()) <= big_r
        assert max(_lengths(s["ref"], s["real"]).values()) <= plan * (1 + 1e-9)
        # Theorem 1 premise: p - r obeys e' = -lambda e + d with e(0) = 0
        bound = cfg.disturbance_bound * (1 - math.exp(-cfg.gain * k * cfg.dt)) / cfg.gain
        assert np.linalg.norm(s["pos"] - s["ref"], axis=1).max() <= bound + 1e-12
        assert s["central"] <= s["real"]  # the central node never believes in a missing link
        cost = link_cost(list(_lengths(s["pos"], s["real"]).values()), big_r, cfg.rho_m, cfg.c_max)
        assert res.metrics.cost[k] == pytest.approx(float(cost.sum()), abs=1e-12)
        assert res.metrics.real_links[k] == len(s["real"])


def test_breaks_are_failures_and_counted() -> None:
    # no restraint margin and a current that varies over a link's length: links snap
    cfg = dataclasses.replace(SHORT, **SNAPPY)
    res, seen = _checked_run(cfg, "A", 0)
    big_r = cfg.communication_radius * (1 + 2 * RESTRAINT_TOL)  # the restraint's slack
    for k in range(len(seen) - 1):
        now, nxt = seen[k], seen[k + 1]
        lengths = _lengths(nxt["pos"], now["real"])
        snapped = {e for e, d in lengths.items() if d > big_r}
        assert res.metrics.broken_links[k] == len(snapped)
        assert not snapped & nxt["real"]
        kept = now["real"] - snapped - now["deleting"]
        assert kept <= nxt["real"]
        assert all(d <= big_r for d in _lengths(nxt["pos"], nxt["real"]).values())
    assert res.total_broken > 0  # the check above is not vacuous


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_a_run_without_disturbance_breaks_no_link(backend: str) -> None:
    # No current: the default margin 2 d_M / lambda is 0, the planning radius is R, and the
    # restraint holds taut links at R (within its slack of 1e-9 R). The break test was
    # "length > R": a reviewer's run lost a link 1.8e-15 past R and skipped every decision
    # after it, with nothing disturbing the robots.
    cfg = SimConfig(n_robots=8, steps=400, disturbance_bound=0.0, backend=backend)
    res, seen = _checked_run(cfg, "A", 0)
    assert cfg.plan_radius == cfg.communication_radius  # the links are held taut at R
    assert res.total_broken == 0
    assert all(d.status in FEASIBLE for d in res.decisions), [d.status for d in res.decisions]
    longest = max(max(_lengths(s["pos"], s["real"]).values()) for s in seen)
    assert cfg.communication_radius - 1e-6 < longest <= cfg.communication_radius * (1 + 2e-9)


@pytest.mark.parametrize(("method", "dim"), [("A", 2), ("D", 3), ("milp", 2), ("relaxation", 3)])
def test_regions_contain_the_true_positions_at_every_decision(method: str, dim: int) -> None:
    cfg = dataclasses.replace(SHORT, dimension=dim, steps=240 if method in "AD" else 120)
    posed: list[Problem] = []

    def decider(problem: Problem, core: str, options: dict[str, Any]) -> dict[str, Any]:
        posed.append(problem)
        return in_process_decider(problem, core, options)

    def observer(k: int, s: SimState) -> None:
        if k % cfg.decision_period == 0:  # the state the decision was taken in
            for node, region in enumerate(posed[k // cfg.decision_period].regions):
                assert region.contains(s.pos[node]), (k, node)

    res = run(cfg, method, 8, decider=decider, observer=observer)
    assert len(posed) == len(res.decisions)
    assert max(d.region_excess for d in res.decisions) <= 1e-9
    radii = [float(r.radii.min()) for r in posed[-1].regions]
    assert sorted(radii)[1] > 0.0  # real uncertainty: only the central node is a point


@pytest.mark.parametrize("method", ["A", "B", "C", "D", "milp", "relaxation"])
def test_short_runs_of_every_method_are_sane(method: str) -> None:
    cfg = dataclasses.replace(SHORT, steps=120)
    res = simulate(cfg, method, 4)
    m = res.metrics
    assert len(res.decisions) == 3 and res.total_broken == 0
    assert np.all(m.cost >= 0) and np.all(np.isfinite(m.cost))
    assert np.all(m.stressed_links <= m.real_links) and np.all(m.central_links <= m.real_links)
    assert np.array_equal(np.flatnonzero(np.isfinite(m.decision_time)), [0, 40, 80])
    feasible = all(d.status in FEASIBLE for d in res.decisions)
    if method != "B" and feasible:
        assert m.diameter.max() <= cfg.diameter_bound
        assert all(d.diameter_after_deletion <= cfg.diameter_bound for d in res.decisions)
    if method == "B" or (method == "C" and feasible):  # spanning trees, effective at once
        assert np.all(m.real_links == cfg.n_robots - 1)
    summary = json.loads(json.dumps(res.to_dict()))["summary"]
    assert summary["cumulative_cost"] == pytest.approx(float(m.cost.sum()))


def test_orders_and_handover_travel_one_hop_delay_per_hop() -> None:
    cfg = dataclasses.replace(SHORT, steps=400, goal_rule="scatter")  # paths cross: additions
    calls: list[tuple[Problem, dict[str, Any]]] = []

    def decider(problem: Problem, core: str, options: dict[str, Any]) -> dict[str, Any]:
        out = in_process_decider(problem, core, options)
        calls.append((problem, out))
        return out

    _, seen = _checked_run(cfg, "A", 6, decider=decider)
    h = cfg.hop_steps
    checked = {"deleted": 0, "added": 0, "handover": 0}
    for n_dec, (problem, out) in enumerate(calls):
        k = n_dec * cfg.decision_period
        graph = nx.Graph(list(seen[k]["real"]))
        graph.add_nodes_from(range(cfg.n_robots))
        hops = dict(nx.all_pairs_shortest_path_length(graph))
        c = problem.central_node
        for i, j in out["deleted_links"]:
            due = k + h * max(hops[c][i], hops[c][j])
            if due < len(seen):
                assert (min(i, j), max(i, j)) in seen[due - 1]["real"]
                assert (min(i, j), max(i, j)) not in seen[due]["real"]
                checked["deleted"] += 1
        new = out["central_node"]
        for i, j in out["added_links"]:
            formed = k + h * max(hops[c][i], hops[c][j])
            heard = formed + h * min(hops[i][new], hops[j][new])
            e = (min(i, j), max(i, j))
            if heard < len(seen) and e in seen[formed]["real"]:
                assert e not in seen[formed - 1]["real"] and e not in seen[heard - 1]["central"]
                assert e in seen[heard]["central"]
                checked["added"] += 1
        if new != c:
            due = k + h * hops[c][new]
            assert seen[due - 1]["central_node"] == c and seen[due]["central_node"] == new
            checked["handover"] += 1
    assert min(checked.values()) > 0, checked


def _http_like_decider(problem: Problem, core: str, options: dict[str, Any]) -> dict[str, Any]:
    """Everything through JSON, as the study's HTTP mode sends it."""
    wire = json.loads(json.dumps(problem_to_dict(problem)))
    decision = decide(problem_from_dict(wire), core, **json.loads(json.dumps(options)))
    return json.loads(json.dumps(decision_to_dict(decision)))


@pytest.mark.parametrize("method", ["A", "C"])
def test_decider_hook_gives_the_default_result(method: str) -> None:
    base = simulate(SHORT, method, 9).deterministic_dict()
    assert simulate(SHORT, method, 9, decider=_http_like_decider).deterministic_dict() == base


@pytest.mark.parametrize("method", ["B", "C"])
def test_reusing_repeated_idealised_decisions_changes_nothing(method: str) -> None:
    cfg = dataclasses.replace(SHORT, steps=1200)
    fresh = simulate(dataclasses.replace(cfg, reuse_decisions=False), method, 2)
    reused = simulate(cfg, method, 2)
    assert any(d.reused for d in reused.decisions) and not any(d.reused for d in fresh.decisions)
    a, b = fresh.deterministic_dict(), reused.deterministic_dict()
    for d in a["decisions"] + b["decisions"]:
        d.pop("reused")
    a["config"].pop("reuse_decisions"), b["config"].pop("reuse_decisions")
    assert a == b


def test_reuse_stops_when_the_core_scores_points_differently() -> None:
    def inflated(problem: Problem, core: str, options: dict[str, Any]) -> dict[str, Any]:
        out = in_process_decider(problem, core, options)
        return {**out, "cost_before": out["cost_before"] + 1.0}

    res = simulate(dataclasses.replace(SHORT, steps=1200), "C", 2, decider=inflated)
    assert not any(d.reused for d in res.decisions)


def test_progress_is_called_with_the_steps_done() -> None:
    done: list[int] = []
    simulate(dataclasses.replace(SHORT, steps=100), "B", 1, progress=done.append)
    assert done == [40, 40, 20]


def test_unknown_method_is_rejected() -> None:
    with pytest.raises(InvalidProblemError):
        simulate(SHORT, "E", 0)
