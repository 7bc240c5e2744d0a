"""The central node's side: what it knows and the problem it poses.

Delayed methods (A, D, milp, relaxation) decide from the central node's report table and
its own graph (:func:`central_regions`, :func:`build_problem`); how their orders travel
back over the real graph is :mod:`sim.orders`. Methods B and C are the paper's idealised
baselines: true positions (point regions, :func:`true_regions`), no delays.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from solvers.geometry import Region
from solvers.problem import Problem
from solvers.regions import estimate_regions
from solvers.reports import Report

from .config import SimConfig
from .state import CENTRAL, RESTRAINT_TOL, SimState

__all__ = [
    "SIM_METHODS",
    "Decider",
    "build_problem",
    "central_regions",
    "predicted_positions",
    "reachable",
    "region_excess",
    "true_regions",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: ``decider(problem, method, options) -> dict`` in :func:`solvers.interchange.decision_to_dict`
#: form.
Decider = Callable[[Problem, str, dict[str, Any]], dict[str, Any]]

#: Simulation method -> (core method, extra options, idealised: true positions and no delays).
SIM_METHODS: dict[str, tuple[str, dict[str, Any], bool]] = {
    "A": ("greedy", {}, False),
    "B": ("mst", {}, True),
    "C": ("mst_diameter", {}, True),
    "D": ("greedy", {"central_node_rule": "fixed"}, False),
    "milp": ("milp", {}, False),
    "relaxation": ("relaxation", {}, False),
}


def _links(adj: NDArray[np.bool_]) -> IntArray:
    return np.argwhere(np.triu(adj)).astype(np.int64)


def predicted_positions(state: SimState, config: SimConfig, now: float) -> FloatArray:
    """The central node's nominal predictions ``phat_i`` of every robot at ``now``.

    From a report ``(p_i, r_i)`` of time ``t_i`` the nominal closed loop gives
    ``phat_i = r_i(now) + (p_i - r_i) exp(-lambda (now - t_i))``; the references follow the
    team's shared plan (see ``docs/simulator.md``). The central node's own entry is exact.

    Parameters
    ----------
    state : SimState
        The run's state; the central node's row of the report tables is read.
    config : SimConfig
        Its tracking gain ``lambda`` is used.
    now : float
        The time of the prediction [s].

    Returns
    -------
    ndarray, shape (N, dim)
        ``phat_i`` for every robot.

    Examples
    --------
    >>> from sim.scenario import draw_scenario
    >>> from sim.state import initial_state
    >>> cfg = SimConfig(n_robots=4)
    >>> s = initial_state(cfg, draw_scenario(cfg, 0), 3)
    >>> s.table_pos[3, 1] = s.ref[1] + [1.0, 0.0]  # robot 1 reported 1 m off its reference
    >>> s.table_time[3, 1] = 0.0
    >>> offset = predicted_positions(s, cfg, now=1.0)[1] - s.ref[1]
    >>> offset.round(4).tolist(), round(float(np.exp(-cfg.gain * 1.0)), 4)
    ([0.3679, 0.0], 0.3679)
    """
    c = int(state.flags[CENTRAL])
    age = now - state.table_time[c]
    with np.errstate(over="ignore"):  # a product past the float range is -inf: decay 0
        decay = np.exp(-config.gain * age)[:, None]
    phat = state.ref + (state.table_pos[c] - state.table_ref[c]) * decay
    phat[c] = state.pos[c]
    return phat


def central_regions(state: SimState, config: SimConfig, now: float) -> list[Region]:
    """Regions of every robot as the central node estimates them (the core's estimator).

    Parameters
    ----------
    state : SimState
        The run's state: the central node's report table and graph.
    config : SimConfig
        The estimator's constants and the hop delay.
    now : float
        The time of the estimate [s].

    Returns
    -------
    list of Region
        One region per robot; the central node's own is its true position.

    Examples
    --------
    At the start every table holds reports one hop delay old per hop, so a robot's region
    grows with its hop distance from the central node (here robot 3):

    >>> from sim.scenario import draw_scenario
    >>> from sim.state import initial_state
    >>> cfg = SimConfig(n_robots=4)
    >>> s = initial_state(cfg, draw_scenario(cfg, 0), 3)
    >>> regions = central_regions(s, cfg, now=0.0)
    >>> (0.0 - s.table_time[3]).tolist()  # age of each report [s]
    [0.5, 1.0, 1.0, 0.0]
    >>> [round(float(r.radii.max()), 3) for r in regions]
    [0.333, 0.444, 0.444, 0.0]
    >>> region_excess(regions, s.pos) <= 0.0  # every true position lies in its region
    True
    """
    c = int(state.flags[CENTRAL])
    n = config.n_robots
    table = {
        i: Report(state.table_pos[c, i], float(state.table_time[c, i])) for i in range(n) if i != c
    }
    rep_ref = state.table_ref[c]
    ref_now = state.ref
    lam = config.gain

    def predict(i: int, position: FloatArray, t_from: float, t_to: float) -> FloatArray:
        return ref_now[i] + (position - rep_ref[i]) * np.exp(-lam * (t_to - t_from))

    return estimate_regions(
        c,
        state.pos[c],
        table,
        _links(state.central),
        now,
        config.estimator(),
        config.hop_delay,
        predict=predict,
        n_nodes=n,
    )


def true_regions(state: SimState) -> list[Region]:
    """Point regions at the true positions (the idealised baselines).

    Examples
    --------
    >>> from sim.scenario import draw_scenario
    >>> from sim.state import initial_state
    >>> cfg = SimConfig(n_robots=4)
    >>> [r.radii.tolist() for r in true_regions(initial_state(cfg, draw_scenario(cfg, 0), 0))]
    [[0.0], [0.0], [0.0], [0.0]]
    """
    return [Region.ball(p, 0.0) for p in state.pos]


def region_excess(regions: list[Region], positions: FloatArray) -> float:
    """Largest distance by which a true position lies outside its region (<= 0: sound).

    Examples
    --------
    >>> regions = [Region.ball([0.0, 0.0], 1.0), Region.ball([5.0, 0.0], 0.5)]
    >>> region_excess(regions, np.array([[0.5, 0.0], [6.0, 0.0]]))
    0.5
    """
    centres = np.concatenate([r.centres for r in regions])
    radii = np.concatenate([r.radii for r in regions])
    owner = np.repeat(np.arange(len(regions)), [r.n_balls for r in regions])
    gaps = np.sqrt(((centres - positions[owner]) ** 2).sum(axis=1)) - radii
    return float(gaps.max())


def reachable(state: SimState, config: SimConfig) -> NDArray[np.bool_]:
    """Pairs that could form a link now: within ``R`` of each other, with references within
    the planning radius (so that the link can be kept).

    Parameters
    ----------
    state : SimState
        True positions and references are read.
    config : SimConfig
        ``R`` and the planning radius ``R - margin``.

    Returns
    -------
    ndarray of bool, shape (N, N)
        Symmetric, with a false diagonal.

    Examples
    --------
    With R = 10 m and a planning radius of 9 m, robots 0 and 2, 9.5 m apart, could hear
    each other but not keep a link:

    >>> from sim.scenario import draw_scenario
    >>> from sim.state import initial_state
    >>> cfg = SimConfig(n_robots=3)
    >>> s = initial_state(cfg, draw_scenario(cfg, 0), 0)
    >>> cfg.communication_radius, cfg.plan_radius
    (10.0, 9.0)
    >>> s.pos[:] = s.ref[:] = [[0.0, 0.0], [8.0, 0.0], [9.5, 0.0]]
    >>> np.argwhere(np.triu(reachable(s, cfg))).tolist()
    [[0, 1], [1, 2]]
    """
    limit = config.plan_radius + RESTRAINT_TOL * config.communication_radius
    ref_gap = state.ref[:, None, :] - state.ref[None, :, :]
    gap = state.pos[:, None, :] - state.pos[None, :, :]
    out = np.sqrt((ref_gap * ref_gap).sum(axis=-1)) <= limit
    out &= np.sqrt((gap * gap).sum(axis=-1)) <= config.communication_radius
    np.fill_diagonal(out, False)
    return out


def build_problem(
    state: SimState,
    config: SimConfig,
    regions: list[Region],
    estimates: FloatArray,
    idealised: bool,
) -> Problem:
    """The decision problem: the central node's graph, candidates within reach, regions.

    Delayed methods: the links are the central node's graph; the candidates are the pairs
    not linked in it, with no order or confirmation in flight, whose estimated positions lie
    within ``R``. Idealised methods (B, C): the links are the whole communication graph
    (every pair that could be kept, see :func:`reachable`, and the real links), so that the
    spanning tree is taken over the current communication graph; no candidates.

    Parameters
    ----------
    state : SimState
        The run's state.
    config : SimConfig
        Team size and the decision's parameters.
    regions : list of Region
        One region per robot (:func:`central_regions`, or :func:`true_regions` for B and C).
    estimates : ndarray, shape (N, dim)
        The positions candidates are judged by (:func:`predicted_positions`).
    idealised : bool
        True for methods B and C.

    Returns
    -------
    Problem
        Nodes ``0..N-1``, the current central node and ``config.parameters()``.

    Examples
    --------
    >>> from sim.scenario import draw_scenario
    >>> from sim.state import initial_state
    >>> cfg = SimConfig(n_robots=4)
    >>> s = initial_state(cfg, draw_scenario(cfg, 0), 3)
    >>> pb = build_problem(s, cfg, true_regions(s), s.pos.copy(), idealised=True)
    >>> pb.links, pb.candidate_links, pb.central_node
    (((0, 1), (0, 2), (0, 3), (1, 2)), (), 3)

    Once the central node's graph has lost link (0, 1) (say the link broke and it learnt
    so), the pair, still close by its estimates, is a candidate of a delayed method:

    >>> s.central[0, 1] = s.central[1, 0] = False
    >>> now = 0.0
    >>> pb = build_problem(s, cfg, central_regions(s, cfg, now), predicted_positions(s, cfg, now),
    ...                    idealised=False)
    >>> pb.links, pb.candidate_links
    (((0, 2), (0, 3), (1, 2)), ((0, 1),))
    """
    if idealised:
        graph = state.real | reachable(state, config)
        free = np.zeros_like(graph)
    else:
        graph = state.central
        diff = estimates[:, None, :] - estimates[None, :, :]
        near = np.sqrt((diff * diff).sum(axis=-1)) <= config.communication_radius
        free = near & ~graph & ~state.pending()
        np.fill_diagonal(free, False)
    links = [(int(i), int(j)) for i, j in _links(graph)]
    candidates = [(int(i), int(j)) for i, j in _links(free)]
    return Problem(
        nodes=list(range(config.n_robots)),
        links=links,
        candidate_links=candidates,
        central_node=int(state.flags[CENTRAL]),
        regions=regions,
        parameters=config.parameters(),
    )
