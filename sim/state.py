"""The mutable state of a run and its per-step metric arrays, as plain numpy arrays.

Both step implementations (:mod:`sim.dynamics`, numpy, and :mod:`sim._kernels`, numba)
read and write exactly these arrays, so that either can advance the same state.

Pairs are stored densely (N x N). The adjacency matrices are symmetric; the scheduled
events are kept in the upper triangle only (``i < j``), ``-1`` meaning "none".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from solvers.graph import hop_distances

from .config import SimConfig
from .scenario import Scenario, pairs_within

__all__ = [
    "CENTRAL",
    "DIAMETER",
    "DIRTY",
    "HANDOVER_AT",
    "HANDOVER_TO",
    "Metrics",
    "SimState",
    "constants",
    "initial_state",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

# Slots of SimState.flags (a small int64 array so that the numba kernel can update them);
# sim._kernels imports them, and its numba cache has to be refreshed if they ever change.
CENTRAL, HANDOVER_AT, HANDOVER_TO, DIAMETER, DIRTY = range(5)

#: Relative slack of the restraint test, so that a link projected to exactly the planning
#: radius is not flagged again by rounding.
RESTRAINT_TOL = 1e-9


@dataclass
class SimState:
    """Everything that changes during a run.

    Attributes
    ----------
    pos, ref : (N, dim)
        True positions and references.
    real, central : (N, N) bool
        The real base graph and the graph the central node knows.
    table_time, table_pos, table_ref : (N, N), (N, N, dim), (N, N, dim)
        Row ``l`` is robot ``l``'s report table: for every robot ``i`` the timestamp of the
        latest report it holds and the position and reference reported then.
    sent_time, sent_pos, sent_ref
        The tables as broadcast at the last communication round (delivered at the next).
    delete_at, add_at : (N, N) int
        Step at which a deletion / addition order reaches both robots of a pair.
    confirm_delay : (N, N) int
        Steps from an addition's formation to its confirmation reaching the central node.
    confirm_at : (N, N) int, confirm_ok : (N, N) bool
        When the outcome of an addition reaches the central node, and whether it formed.
    news_at : (N, N) int
        When the central node learns that a link broke.
    flags : (5,) int
        Central node, handover step and target, real-graph diameter (``-1`` when
        disconnected), and whether the diameter must be recomputed.
    """

    pos: FloatArray
    ref: FloatArray
    real: BoolArray
    central: BoolArray
    table_time: FloatArray
    table_pos: FloatArray
    table_ref: FloatArray
    sent_time: FloatArray
    sent_pos: FloatArray
    sent_ref: FloatArray
    delete_at: IntArray
    add_at: IntArray
    confirm_delay: IntArray
    confirm_at: IntArray
    confirm_ok: BoolArray
    news_at: IntArray
    flags: IntArray

    def copy(self) -> SimState:
        """A deep copy (used to run both backends from one state).

        Examples
        --------
        >>> from sim.scenario import draw_scenario
        >>> cfg = SimConfig(n_robots=4)
        >>> s = initial_state(cfg, draw_scenario(cfg, 0), 0)
        >>> t = s.copy(); t.flags[CENTRAL] = 3
        >>> int(s.flags[CENTRAL]), int(t.flags[CENTRAL])
        (0, 3)
        """
        return SimState(**{k: v.copy() for k, v in vars(self).items()})

    def pending(self) -> BoolArray:
        """Symmetric mask of the pairs with an order or a confirmation in flight.

        Examples
        --------
        >>> from sim.scenario import draw_scenario
        >>> cfg = SimConfig(n_robots=4)
        >>> s = initial_state(cfg, draw_scenario(cfg, 0), 0)
        >>> s.delete_at[0, 2] = 7
        >>> np.argwhere(s.pending()).tolist()
        [[0, 2], [2, 0]]
        """
        up = (self.delete_at >= 0) | (self.add_at >= 0) | (self.confirm_at >= 0)
        return up | up.T


@dataclass
class Metrics:
    """Per-step metric arrays (length ``steps``), filled in place by the step kernels."""

    real_links: IntArray
    central_links: IntArray
    stressed_links: IntArray
    cost: FloatArray
    broken_links: IntArray
    diameter: IntArray
    central_node: IntArray
    decision_time: FloatArray

    @classmethod
    def empty(cls, steps: int) -> Metrics:
        """Metrics for ``steps`` steps: zeros, and NaN decision times (no decision yet).

        Examples
        --------
        >>> m = Metrics.empty(3)
        >>> m.diameter.tolist(), bool(np.isnan(m.decision_time).all())
        ([0, 0, 0], True)
        """

        def ints() -> IntArray:
            return np.zeros(steps, dtype=np.int64)

        return cls(
            ints(),
            ints(),
            ints(),
            np.zeros(steps),
            ints(),
            ints(),
            ints(),
            np.full(steps, np.nan),
        )


def initial_state(config: SimConfig, scenario: Scenario, central_node: int) -> SimState:
    """The state at step 0, before any event or decision.

    The base graph starts as every pair within the planning radius. The team has been at
    rest at its start, communicating, before ``t = 0``: every table is the protocol's steady
    state on that graph, robot ``l`` holding robot ``i``'s start with timestamp
    ``-hop_delay * hops(l, i)`` (so that report ages match the hop structure, as the
    estimator assumes).

    Parameters
    ----------
    config : SimConfig
        Team size, radii and delays.
    scenario : Scenario
        Start positions (and the rest of the drawn world).
    central_node : int
        The initial central node.

    Returns
    -------
    SimState
        No order in flight; ``flags`` hold the central node and ask for the diameter.

    Examples
    --------
    >>> from sim.scenario import draw_scenario
    >>> cfg = SimConfig(n_robots=5)
    >>> s = initial_state(cfg, draw_scenario(cfg, 1), 2)
    >>> int(s.flags[CENTRAL]), bool(np.array_equal(s.real, s.real.T)), s.table_pos.shape
    (2, True, (5, 5, 2))
    """
    n, dim = config.n_robots, config.dimension
    start = scenario.start.copy()
    real = pairs_within(start, config.plan_radius)
    hops = hop_distances(n, np.argwhere(np.triu(real)))
    time = -config.hop_delay * np.minimum(hops, n).astype(np.float64)
    pos = np.broadcast_to(start, (n, n, dim)).copy()
    none = np.full((n, n), -1, dtype=np.int64)
    flags = np.array([central_node, -1, -1, 0, 1], dtype=np.int64)
    return SimState(
        pos=start,
        ref=start.copy(),
        real=real,
        central=real.copy(),
        table_time=time,
        table_pos=pos,
        table_ref=pos.copy(),
        sent_time=time.copy(),
        sent_pos=pos.copy(),
        sent_ref=pos.copy(),
        delete_at=none,
        add_at=none.copy(),
        confirm_delay=np.zeros((n, n), dtype=np.int64),
        confirm_at=none.copy(),
        confirm_ok=np.zeros((n, n), dtype=bool),
        news_at=none.copy(),
        flags=flags,
    )


def constants(config: SimConfig) -> tuple[FloatArray, IntArray]:
    """The float and int constants the step kernels take, in a fixed order.

    Floats: ``dt, R, rho_m, c_max, plan_radius, tolerance, a = exp(-lambda dt),
    b = (1 - a) / lambda, reference step length``. Ints: ``hop_steps, projection sweeps``.

    Parameters
    ----------
    config : SimConfig
        The run's configuration.

    Returns
    -------
    floats : ndarray of float64, shape (9,)
    ints : ndarray of int64, shape (2,)

    Examples
    --------
    >>> cfg = SimConfig(n_robots=4)
    >>> floats, ints = constants(cfg)
    >>> float(floats[0]) == cfg.dt, int(ints[0]) == cfg.hop_steps
    (True, True)
    """
    lam, dt = config.gain, config.dt
    a = float(np.exp(-lam * dt))
    b = float(-np.expm1(-lam * dt) / lam)
    floats = np.array(
        [
            dt,
            config.communication_radius,
            config.rho_m,
            config.c_max,
            config.plan_radius,
            RESTRAINT_TOL * config.communication_radius,
            a,
            b,
            config.reference_speed * dt,
        ]
    )
    ints = np.array([config.hop_steps, config.projection_iterations], dtype=np.int64)
    return floats, ints
