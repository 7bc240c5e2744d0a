"""The simulation loop: advance the world a decision period at a time, decide, repeat.

:func:`simulate` is the one entry point. The world (motion, links, communication) advances
in a compiled kernel between decisions (:mod:`sim._kernels`, or the numpy reference
:mod:`sim.dynamics`); each decision is posed by the central node (:mod:`sim.protocol`) and
taken by the core's :func:`solvers.decide`, or by any ``decider`` with the same contract
(the study's HTTP mode passes one that calls the service).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from solvers import decide
from solvers.decide import method_options
from solvers.errors import InvalidProblemError
from solvers.graph import central_node, eccentricities, hop_distances, is_connected
from solvers.interchange import decision_to_dict
from solvers.problem import Problem

from . import dynamics
from .config import SimConfig
from .orders import apply_delayed, apply_immediate
from .protocol import (
    SIM_METHODS,
    Decider,
    build_problem,
    central_regions,
    predicted_positions,
    region_excess,
    true_regions,
)
from .result import DecisionRecord, FinalState, RunResult
from .scenario import Scenario, draw_scenario, pairs_within
from .state import CENTRAL, Metrics, SimState, constants, initial_state

__all__ = ["Decider", "in_process_decider", "run", "simulate"]

Progress = Callable[[int], object]
Observer = Callable[[int, SimState], object]


def in_process_decider(problem: Problem, method: str, options: dict[str, Any]) -> dict[str, Any]:
    """The default decider: :func:`solvers.decide` in this process, as a dict.

    The simulator poses well-formed problems (connectivity is checked before deciding), so
    the core's input validation, which cannot change a decision, is skipped.

    Examples
    --------
    >>> from solvers.examples import example_problem
    >>> in_process_decider(example_problem(), "greedy", {})["status"]
    'FEASIBLE'
    """
    return decision_to_dict(decide(problem, method, **{**options, "validate": False}))


def _advance(
    config: SimConfig,
    state: SimState,
    scenario: Scenario,
    k0: int,
    k1: int,
    metrics: Metrics,
) -> None:
    floats, ints = constants(config)
    if config.backend == "numpy":
        dynamics.advance(state, scenario, floats, ints, k0, k1, metrics)
        return
    from . import _kernels

    s, sc, m = state, scenario, metrics
    _kernels.advance(
        s.pos, s.ref, sc.goals, s.real, s.central, s.table_time, s.table_pos, s.table_ref,
        s.sent_time, s.sent_pos, s.sent_ref, s.delete_at, s.add_at, s.confirm_delay,
        s.confirm_at, s.confirm_ok, s.news_at, s.flags, sc.amplitudes, sc.wavevectors,
        sc.frequencies, sc.phases, floats, ints, k0, k1, m.real_links, m.central_links,
        m.stressed_links, m.cost, m.broken_links, m.diameter, m.central_node,
    )  # fmt: skip


def _regions(state: SimState, config: SimConfig, k: int, idealised: bool) -> tuple[Any, Any]:
    if idealised:
        return true_regions(state), state.pos.copy()
    now = k * config.dt
    return central_regions(state, config, now), predicted_positions(state, config, now)


@dataclass
class _LastDecision:
    """The previous idealised decision, reused when the scored problem repeats exactly."""

    key: bytes = b""
    decision: dict[str, Any] = field(default_factory=dict)
    elapsed: float = 0.0
    trusted: bool = True


#: Links this close to ``rho_m R`` (relative to R) are never keyed: rounding could classify
#: them differently from the core.
_KEY_BAND = 1e-9


def _point_key(state: SimState, problem: Problem, config: SimConfig) -> bytes | None:
    """What an idealised decision depends on: links, central node, which links are stressed.

    With point regions the core scores a link of length ``d <= R`` with the estimated cost
    ``c_max R (1 - rho_m)`` if ``d > rho_m R`` and 0 otherwise, and B and C (no candidates)
    decide from the links, the central node and these costs only; :func:`_decide_once`
    checks the first premise on every fresh decision (``cost_before``). ``None`` when a link
    lies too close to ``rho_m R`` to classify safely.
    """
    links = np.array(problem.links, dtype=np.int64).reshape(-1, 2)
    gap = state.pos[links[:, 0]] - state.pos[links[:, 1]]
    excess = np.sqrt((gap * gap).sum(axis=1)) - config.rho_m * config.communication_radius
    if np.any(np.abs(excess) <= _KEY_BAND * config.communication_radius):
        return None
    return b"|".join([links.tobytes(), str(problem.central_node).encode(), (excess > 0).tobytes()])


def _premise_holds(decision: dict[str, Any], key: bytes, config: SimConfig) -> bool:
    """Whether the decision's ``cost_before`` is the stressed count times the full cost."""
    stressed = np.frombuffer(key.rsplit(b"|", 1)[1], dtype=bool).sum()
    full = config.c_max * config.communication_radius * (1.0 - config.rho_m)
    expected = float(stressed) * full
    return bool(abs(float(decision["cost_before"]) - expected) <= 1e-9 * (1.0 + expected))


def _decide_once(
    state: SimState,
    config: SimConfig,
    k: int,
    method: str,
    decider: Decider,
    metrics: Metrics,
    last: _LastDecision,
) -> DecisionRecord:
    core_method, extra, idealised = SIM_METHODS[method]
    regions, estimates = _regions(state, config, k, idealised)
    excess = region_excess(regions, state.pos)
    c = int(state.flags[CENTRAL])
    problem = build_problem(state, config, regions, estimates, idealised)
    if not is_connected(config.n_robots, np.array(problem.links, dtype=np.int64).reshape(-1, 2)):
        return DecisionRecord(k, c, "SKIPPED", 0, 0, -1, 0.0, excess)
    accepted = method_options(core_method)  # a study's options may be for another method
    given = {k: v for k, v in config.decision_options.items() if k in accepted}
    options = {**given, **extra}
    key = None
    if idealised and config.reuse_decisions and last.trusted:
        key = _point_key(state, problem, config)
    reused = key is not None and key == last.key
    if reused:
        decision, elapsed = last.decision, last.elapsed
    else:
        t0 = time.perf_counter()
        decision = decider(problem, core_method, options)
        elapsed = time.perf_counter() - t0
        if key is not None and not _premise_holds(decision, key, config):
            last.trusted = False  # the core scores points differently: never reuse
        last.key, last.decision, last.elapsed = key or b"", decision, elapsed
    metrics.decision_time[k] = elapsed
    if idealised:
        apply_immediate(state, decision, config)
    else:
        apply_delayed(state, decision, k, config)
    return DecisionRecord(
        step=k,
        central_node=c,
        status=str(decision["status"]),
        deleted=len(decision["deleted_links"]),
        added=len(decision["added_links"]),
        diameter_after_deletion=int(decision["diameter_after_deletion"]),
        decision_time=elapsed,
        region_excess=excess,
        reused=reused,
    )


def _final_state(
    state: SimState, config: SimConfig, scenario: Scenario, idealised: bool
) -> FinalState:
    regions, _ = _regions(state, config, config.steps, idealised)
    smallest = [int(np.argmin(r.radii)) for r in regions]
    return FinalState(
        positions=state.pos.copy(),
        links=[(int(i), int(j)) for i, j in np.argwhere(np.triu(state.real))],
        central_node=int(state.flags[CENTRAL]),
        region_centres=np.array([r.centres[s] for r, s in zip(regions, smallest, strict=True)]),
        region_radii=np.array([float(r.radii[s]) for r, s in zip(regions, smallest, strict=True)]),
        goals=scenario.goals.copy(),
    )


def simulate(
    config: SimConfig,
    method: str,
    seed: int | Sequence[int],
    decider: Decider | None = None,
    progress: Progress | None = None,
) -> RunResult:
    """Simulate one run of the team under one decision method.

    Parameters
    ----------
    config : SimConfig
        The run's constants.
    method : {"A", "B", "C", "D", "milp", "relaxation"}
        A: greedy (Algorithm 1) with the central node re-elected; B: minimum spanning tree
        and C: MST with the diameter bound, both on true positions with no delays; D: greedy
        with a fixed central node; milp / relaxation: the exact MILP or the LP relaxation
        deciding in A's place.
    seed : int or sequence of int
        Seeds the scenario (start, goals, currents); the same seed gives the same scenario
        for every method, and the same result for the same method.
    decider : callable, optional
        ``decider(problem, core_method, options) -> dict`` (the
        :func:`solvers.interchange.decision_to_dict` shape) used instead of
        :func:`in_process_decider`; results are the same if it decides the same way.
    progress : callable, optional
        Called with the number of steps just simulated after every decision period (e.g. a
        tqdm bar's ``update``).

    Returns
    -------
    RunResult

    Examples
    --------
    >>> res = simulate(SimConfig(n_robots=6, steps=80), "A", seed=1)
    >>> len(res.metrics.cost), len(res.decisions), res.total_broken
    (80, 2, 0)
    """
    return run(config, method, seed, decider, progress)


def run(
    config: SimConfig,
    method: str,
    seed: int | Sequence[int],
    decider: Decider | None = None,
    progress: Progress | None = None,
    observer: Observer | None = None,
) -> RunResult:
    """:func:`simulate` with an ``observer(k, state)`` called at every step ``k``.

    The observer sees the state after the events, communication and decision of step
    ``k``, before its motion (the world is then advanced one step at a time, which gives
    the same result). It must not modify the state; tests use it to check invariants.

    Parameters
    ----------
    config, method, seed, decider, progress
        As for :func:`simulate`.
    observer : callable, optional
        ``observer(k, state)``, called at every step with the live :class:`SimState`.

    Returns
    -------
    RunResult

    Raises
    ------
    InvalidProblemError
        For an unknown ``method``.

    Examples
    --------
    The deletion ordered at step 0 reaches both robots one hop delay (5 steps) later:

    >>> cfg = SimConfig(n_robots=4, steps=20, decision_period=10)
    >>> links = []
    >>> res = run(cfg, "A", seed=0, observer=lambda k, s: links.append(int(np.triu(s.real).sum())))
    >>> res.decisions[0].deleted, cfg.hop_steps, links[3:7]
    (1, 5, [4, 4, 3, 3])
    >>> links == res.metrics.real_links.tolist()
    True
    """
    if method not in SIM_METHODS:
        raise InvalidProblemError("method", f"must be one of {sorted(SIM_METHODS)}, got {method!r}")
    wall0, cpu0 = time.perf_counter(), time.process_time()
    decider = decider or in_process_decider
    idealised = SIM_METHODS[method][2]
    scenario = draw_scenario(config, seed)
    start_links = np.argwhere(np.triu(pairs_within(scenario.start, config.plan_radius)))
    first_central = central_node(eccentricities(hop_distances(config.n_robots, start_links)))
    state = initial_state(config, scenario, first_central)
    metrics = Metrics.empty(config.steps)
    records: list[DecisionRecord] = []
    last = _LastDecision()
    for k0 in range(0, config.steps, config.decision_period):
        records.append(_decide_once(state, config, k0, method, decider, metrics, last))
        k1 = min(k0 + config.decision_period, config.steps)
        if observer is None:
            _advance(config, state, scenario, k0, k1, metrics)
        else:
            for k in range(k0, k1):
                observer(k, state)
                _advance(config, state, scenario, k, k + 1, metrics)
        if progress is not None:
            progress(k1 - k0)
    final = _final_state(state, config, scenario, idealised)
    return RunResult(
        method=method,
        seed=seed if isinstance(seed, int) else list(seed),
        metrics=metrics,
        decisions=records,
        final=final,
        wall_time=time.perf_counter() - wall0,
        cpu_time=time.process_time() - cpu0,
        config=config.to_dict(),
    )
