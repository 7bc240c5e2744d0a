"""One step of the simulated world, vectorised with numpy (the reference implementation).

Per step ``k`` (time ``t = k dt``), :func:`advance` does, in this order:

1. **metrics** of step ``k`` from the true positions and the real graph;
2. **planning**: every reference moves toward its goal by at most ``v_ref dt``; the steps are
   then restrained so that every kept (real) link keeps its references within the planning
   radius ``L = R - margin`` (:func:`restrain`);
3. **tracking**: ``p' = r' + lambda (r - p) + d(t, p)`` integrated exactly over the step with
   the current held at its value at the start of the step;
4. **breaks**: a real link longer than ``R`` is a failure: it leaves the real graph, and the
   central node learns it one hop delay per hop later;
5. **events** of step ``k + 1``: orders reaching robots (an addition forms if the two
   robots are within ``R`` and their references within ``L``, so that it can be kept),
   confirmations and news reaching the central node, the handover;
6. **communication** at every hop delay: each robot merges the tables its neighbours
   broadcast one hop delay earlier, keeping per robot the latest report, then refreshes its
   own entry and broadcasts.

:mod:`sim._kernels` compiles the same sequence with numba; tests compare the two.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from solvers.graph import UNREACHABLE, hop_distances

from .scenario import Scenario
from .state import CENTRAL, DIAMETER, DIRTY, HANDOVER_AT, HANDOVER_TO, Metrics, SimState

__all__ = ["advance", "hops_from", "real_diameter", "restrain"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


def _norms(v: FloatArray) -> FloatArray:
    return np.sqrt((v * v).sum(axis=-1))


def restrain(
    ref: FloatArray,
    step: FloatArray,
    links: IntArray,
    plan_radius: float,
    tol: float,
    sweeps: int,
) -> FloatArray:
    """Restrain reference steps so that linked references stay within ``plan_radius``.

    ``sweeps`` rounds of averaged projections (each violated link pulls both its robots'
    steps half-way onto the constraint; a robot's corrections are averaged), then an exact
    fallback: robots still on a violated link stand still, repeated until none is. Standing
    still is always feasible because the references already satisfy the constraint.

    Examples
    --------
    >>> ref = np.array([[0.0, 0.0], [1.0, 0.0]])
    >>> out = restrain(ref, np.array([[-0.5, 0.0], [0.5, 0.0]]), np.array([[0, 1]]), 1.5, 0.0, 4)
    >>> float(np.linalg.norm(ref[1] + out[1] - ref[0] - out[0]))
    1.5
    """
    if len(links) == 0:
        return step
    i, j = links[:, 0], links[:, 1]
    gap = ref[i] - ref[j]
    limit = plan_radius + tol
    step = step.copy()
    n = len(ref)
    for _ in range(sweeps):
        q = gap + step[i] - step[j]
        nq = _norms(q)
        bad = nq > limit
        if not bad.any():
            return step
        half = q[bad] * (0.5 * (plan_radius / nq[bad] - 1.0))[:, None]
        corr = np.zeros_like(step)
        count = np.zeros(n)
        np.add.at(corr, i[bad], half)
        np.add.at(corr, j[bad], -half)
        np.add.at(count, i[bad], 1.0)
        np.add.at(count, j[bad], 1.0)
        step = step + corr / np.maximum(count, 1.0)[:, None]
    for _ in range(n + 1):
        nq = _norms(gap + step[i] - step[j])
        bad = nq > limit
        if not bad.any():
            break
        step[i[bad]] = 0.0
        step[j[bad]] = 0.0
    return step


def hops_from(adj: BoolArray, source: int) -> IntArray:
    """Hop distances from ``source`` over a symmetric adjacency (``-1``: unreachable).

    Examples
    --------
    >>> adj = np.array([[0, 1, 0], [1, 0, 0], [0, 0, 0]], dtype=bool)
    >>> hops_from(adj, 0).tolist()
    [0, 1, -1]
    """
    n = len(adj)
    dist = np.full(n, -1, dtype=np.int64)
    dist[source] = 0
    frontier = np.zeros(n, dtype=bool)
    frontier[source] = True
    for level in range(1, n):
        frontier = adj[frontier].any(axis=0) & (dist < 0)
        if not frontier.any():
            break
        dist[frontier] = level
    return dist


def real_diameter(adj: BoolArray) -> int:
    """Hop diameter of a symmetric adjacency, ``-1`` when disconnected.

    Examples
    --------
    >>> real_diameter(np.array([[0, 1, 0], [1, 0, 1], [0, 1, 0]], dtype=bool))
    2
    """
    links = np.argwhere(np.triu(adj))
    diam = int(hop_distances(len(adj), links).max())
    return -1 if diam >= UNREACHABLE else diam


def _record(state: SimState, k: int, floats: FloatArray, metrics: Metrics) -> None:
    big_r, rho, c_max = floats[1], floats[2], floats[3]
    if state.flags[DIRTY]:
        state.flags[DIAMETER] = real_diameter(state.real)
        state.flags[DIRTY] = 0
    links = np.argwhere(np.triu(state.real))
    excess = _norms(state.pos[links[:, 0]] - state.pos[links[:, 1]]) - rho * big_r
    metrics.real_links[k] = len(links)
    metrics.central_links[k] = int(np.triu(state.central).sum())
    metrics.stressed_links[k] = int((excess > 0.0).sum())
    metrics.cost[k] = float((c_max * np.maximum(excess, 0.0)).sum())
    metrics.diameter[k] = state.flags[DIAMETER]
    metrics.central_node[k] = state.flags[CENTRAL]


def _current(scenario: Scenario, t: float, pos: FloatArray) -> FloatArray:
    # Written as explicit sums (not matmul) so that the compiled kernel can match it.
    phase = (pos[:, None, :] * scenario.wavevectors[None, :, :]).sum(axis=-1)
    phase = phase - scenario.frequencies * t + scenario.phases
    return (np.sin(phase)[:, :, None] * scenario.amplitudes[None, :, :]).sum(axis=1)


def _move(state: SimState, k: int, scenario: Scenario, floats: FloatArray, sweeps: int) -> None:
    dt, plan_radius, tol, a, b, reach = (
        floats[0],
        floats[4],
        floats[5],
        floats[6],
        floats[7],
        floats[8],
    )
    to_goal = scenario.goals - state.ref
    dist = _norms(to_goal)
    scale = np.where(dist > reach, reach / np.maximum(dist, 1e-300), 1.0)
    step = to_goal * scale[:, None]
    links = np.argwhere(np.triu(state.real))
    step = restrain(state.ref, step, links, plan_radius, tol, sweeps)
    drift = _current(scenario, k * dt, state.pos)
    new_ref = state.ref + step
    state.pos[:] = new_ref + a * (state.pos - state.ref) + b * drift
    state.ref[:] = new_ref


def _breaks(state: SimState, k: int, floats: FloatArray, hop_steps: int, metrics: Metrics) -> None:
    links = np.argwhere(np.triu(state.real))
    lengths = _norms(state.pos[links[:, 0]] - state.pos[links[:, 1]])
    # The restraint holds a kept link's references within plan_radius + tol, and with no
    # link margin the planning radius is R itself: a link held taut sits up to tol past R
    # (and the motion's rounding adds ~1e-15 R). Such a link is not broken; the run without
    # disturbance used to lose its taut links this way and skip every later decision.
    broken = links[lengths > floats[1] + 2.0 * floats[5]]
    if len(broken) == 0:
        return
    metrics.broken_links[k] = len(broken)
    i, j = broken[:, 0], broken[:, 1]
    state.real[i, j] = state.real[j, i] = False
    state.delete_at[i, j] = -1
    state.flags[DIRTY] = 1
    hops = hops_from(state.real, int(state.flags[CENTRAL]))
    near = np.minimum(
        np.where(hops[i] < 0, 1 << 40, hops[i]), np.where(hops[j] < 0, 1 << 40, hops[j])
    )
    known = near < (1 << 40)
    state.news_at[i[known], j[known]] = k + 1 + hop_steps * near[known]


def _events(state: SimState, k: int, floats: FloatArray) -> None:
    gone = np.argwhere(state.delete_at == k)
    if len(gone):
        state.real[gone[:, 0], gone[:, 1]] = state.real[gone[:, 1], gone[:, 0]] = False
        state.delete_at[gone[:, 0], gone[:, 1]] = -1
        state.flags[DIRTY] = 1
    new = np.argwhere(state.add_at == k)
    if len(new):
        i, j = new[:, 0], new[:, 1]
        close = _norms(state.ref[i] - state.ref[j]) <= floats[4] + floats[5]
        heard = _norms(state.pos[i] - state.pos[j]) <= floats[1]
        ok = close & heard & ~state.real[i, j]
        state.real[i[ok], j[ok]] = state.real[j[ok], i[ok]] = True
        state.confirm_ok[i, j] = ok
        state.confirm_at[i, j] = k + state.confirm_delay[i, j]
        state.add_at[i, j] = -1
        state.flags[DIRTY] = 1
    heard = np.argwhere(state.confirm_at == k)
    if len(heard):
        i, j = heard[:, 0], heard[:, 1]
        ok = state.confirm_ok[i, j] & state.real[i, j]
        state.central[i[ok], j[ok]] = state.central[j[ok], i[ok]] = True
        state.confirm_at[i, j] = -1
    news = np.argwhere(state.news_at == k)
    if len(news):
        state.central[news[:, 0], news[:, 1]] = state.central[news[:, 1], news[:, 0]] = False
        state.news_at[news[:, 0], news[:, 1]] = -1
    if state.flags[HANDOVER_AT] == k:
        state.flags[CENTRAL] = state.flags[HANDOVER_TO]
        state.flags[HANDOVER_AT] = -1


def _communicate(state: SimState, k: int, dt: float) -> None:
    n = len(state.pos)
    offered = np.where(state.real[:, :, None], state.sent_time[None, :, :], -np.inf)
    best = offered.argmax(axis=1)  # (receiver l, about i) -> neighbour k
    newest = np.take_along_axis(offered, best[:, None, :], axis=1)[:, 0, :]
    take = newest > state.table_time
    about = np.broadcast_to(np.arange(n), (n, n))
    state.table_time[take] = newest[take]
    state.table_pos[take] = state.sent_pos[best[take], about[take]]
    state.table_ref[take] = state.sent_ref[best[take], about[take]]
    own = np.arange(n)
    state.table_time[own, own] = k * dt
    state.table_pos[own, own] = state.pos
    state.table_ref[own, own] = state.ref
    state.sent_time[:] = state.table_time
    state.sent_pos[:] = state.table_pos
    state.sent_ref[:] = state.table_ref


def advance(
    state: SimState,
    scenario: Scenario,
    floats: FloatArray,
    ints: IntArray,
    k0: int,
    k1: int,
    metrics: Metrics,
) -> None:
    """Advance ``state`` from step ``k0`` (events and communication of ``k0`` done) to ``k1``.

    Records the metrics of steps ``k0 .. k1 - 1``; on return the events and communication of
    step ``k1`` have been applied, ready for a decision at ``k1``.

    Parameters
    ----------
    state : SimState
        Updated in place.
    scenario : Scenario
        Goals and the current field.
    floats, ints : ndarray
        The constants of :func:`sim.state.constants`.
    k0, k1 : int
        First step to simulate and the step to stop at.
    metrics : Metrics
        Arrays of at least ``k1`` steps; entries ``k0 .. k1 - 1`` are written.

    Examples
    --------
    Ten steps of 0.1 s: every reference moves toward its goal at 0.1 m/s (unless a kept
    link holds it back), and the true positions track them within ``d_M / lambda``:

    >>> from sim.config import SimConfig
    >>> from sim.scenario import draw_scenario
    >>> from sim.state import Metrics, constants, initial_state
    >>> cfg = SimConfig(n_robots=4)
    >>> sc = draw_scenario(cfg, 0)
    >>> s = initial_state(cfg, sc, 0)
    >>> floats, ints = constants(cfg)
    >>> m = Metrics.empty(10)
    >>> advance(s, sc, floats, ints, 0, 10, m)
    >>> np.linalg.norm(s.ref - sc.start, axis=1).round(3).tolist()
    [0.097, 0.1, 0.1, 0.072]
    >>> bool(np.all(np.linalg.norm(s.pos - s.ref, axis=1) <= cfg.disturbance_bound / cfg.gain))
    True
    >>> m.real_links.tolist() == [4] * 10, m.stressed_links.tolist() == [2] * 10
    (True, True)
    """
    hop_steps, sweeps = int(ints[0]), int(ints[1])
    for k in range(k0, k1):
        _record(state, k, floats, metrics)
        _move(state, k, scenario, floats, sweeps)
        _breaks(state, k, floats, hop_steps, metrics)
        _events(state, k + 1, floats)
        if (k + 1) % hop_steps == 0:
            _communicate(state, k + 1, float(floats[0]))
