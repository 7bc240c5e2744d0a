"""What a seed draws: the start, the goals and the current field.

Everything random in a run is drawn here, once, from a generator seeded by the run's seed
alone, so that every method sees the same team, mission and currents for the same seed
(paired comparisons).

The current field is a sum of travelling sinusoidal modes,
``d(t, x) = sum_m a_m sin(k_m . x - omega_m t + phi_m)``, smooth in space and time. Its
amplitudes are scaled so that ``sum_m ||a_m|| = d_M``: by the triangle inequality
``||d(t, x)|| <= d_M`` everywhere, which is the bound Theorem 1 needs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from solvers.errors import InvalidProblemError
from solvers.graph import UNREACHABLE, diameter, hop_distances

from .config import SimConfig

__all__ = ["Scenario", "current", "draw_scenario", "pairs_within"]

FloatArray = NDArray[np.float64]

#: Start configurations drawn before giving up on a connected one.
MAX_DRAWS = 1000


@dataclass(frozen=True)
class Scenario:
    """The random part of a run.

    Attributes
    ----------
    start : ndarray, shape (N, dim)
        Initial positions (and references: tracking starts exact, as Theorem 1 assumes).
    goals : ndarray, shape (N, dim)
        Each robot's goal.
    amplitudes, wavevectors : ndarray, shape (M, dim)
        ``a_m`` and ``k_m`` of the current field's modes.
    frequencies, phases : ndarray, shape (M,)
        ``omega_m`` and ``phi_m``.
    """

    start: FloatArray
    goals: FloatArray
    amplitudes: FloatArray
    wavevectors: FloatArray
    frequencies: FloatArray
    phases: FloatArray


def pairs_within(points: FloatArray, radius: float) -> NDArray[np.bool_]:
    """Symmetric adjacency of the pairs at distance ``<= radius`` (no self-pairs).

    Examples
    --------
    >>> pairs_within(np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]]), 1.5).astype(int).tolist()
    [[0, 1, 0], [1, 0, 0], [0, 0, 0]]
    """
    diff = points[:, None, :] - points[None, :, :]
    adj = np.sqrt((diff * diff).sum(axis=-1)) <= radius
    np.fill_diagonal(adj, False)
    return adj


def _uniform_in_ball(rng: np.random.Generator, n: int, dim: int, radius: float) -> FloatArray:
    direction = rng.standard_normal((n, dim))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return direction * (radius * rng.random(n) ** (1.0 / dim))[:, None]


def _unit_vectors(rng: np.random.Generator, n: int, dim: int) -> FloatArray:
    v = rng.standard_normal((n, dim))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def draw_scenario(config: SimConfig, seed: int | Sequence[int]) -> Scenario:
    """Draw the start, goals and current field of a run.

    Parameters
    ----------
    config : SimConfig
        The run's constants.
    seed : int or sequence of int
        Entropy of :class:`numpy.random.SeedSequence` (e.g. ``(base_seed, run)``).

    Examples
    --------
    >>> cfg = SimConfig(n_robots=6)
    >>> sc = draw_scenario(cfg, 3)
    >>> sc.start.shape, bool(np.array_equal(sc.goals, draw_scenario(cfg, 3).goals))
    ((6, 2), True)
    """
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    n, dim = config.n_robots, config.dimension
    narrowest = None  # the smallest diameter of a connected start drawn
    for _ in range(MAX_DRAWS):
        start = _uniform_in_ball(rng, n, dim, config.start_radius)
        adj = pairs_within(start, config.plan_radius)
        links = np.argwhere(np.triu(adj))
        width = diameter(hop_distances(n, links))
        if width <= config.diameter_bound:
            break
        if width < UNREACHABLE:
            narrowest = width if narrowest is None else min(narrowest, width)
    else:
        if narrowest is not None:  # connected starts were drawn: the bound rejected them
            raise InvalidProblemError(
                "diameter_bound",
                f"no start within diameter_bound {config.diameter_bound} in {MAX_DRAWS} draws"
                f" (the narrowest connected one had diameter {narrowest}); raise it or make"
                " start_radius smaller",
            )
        raise InvalidProblemError(
            "start_radius", f"no connected start found in {MAX_DRAWS} draws; make it smaller"
        )
    centroid = start.mean(axis=0)
    if config.goal_rule == "spread":
        goals = centroid + config.goal_spread * (start - centroid)
        goals = goals + rng.uniform(-config.goal_jitter, config.goal_jitter, size=goals.shape)
    else:
        goals = centroid + _uniform_in_ball(rng, n, dim, config.goal_spread * config.start_radius)
    m = config.disturbance_modes
    weights = rng.random(m) + 0.5
    amplitudes = (
        _unit_vectors(rng, m, dim) * (config.disturbance_bound * weights / weights.sum())[:, None]
    )
    wavelengths = rng.uniform(*config.disturbance_wavelength, size=m)
    wavevectors = _unit_vectors(rng, m, dim) * (2.0 * np.pi / wavelengths)[:, None]
    frequencies = 2.0 * np.pi / rng.uniform(*config.disturbance_period, size=m)
    phases = rng.uniform(0.0, 2.0 * np.pi, size=m)
    return Scenario(start, goals, amplitudes, wavevectors, frequencies, phases)


def current(scenario: Scenario, t: float, points: FloatArray) -> FloatArray:
    """The current field ``d(t, x)`` at ``points`` (shape (N, dim)).

    Examples
    --------
    >>> sc = draw_scenario(SimConfig(n_robots=5, disturbance_bound=0.3), 1)
    >>> bool(np.all(np.linalg.norm(current(sc, 2.0, sc.start), axis=1) <= 0.3))
    True
    """
    phase = points @ scenario.wavevectors.T - scenario.frequencies * t + scenario.phases
    return np.sin(phase) @ scenario.amplitudes
