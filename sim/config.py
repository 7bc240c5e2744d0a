"""Every constant of a simulation run, in one documented place.

The paper (Section V) gives the team size, the one-hop delay, the diameter bound, the
decision period and the run length; everything else is our choice and is written down
here with its unit. Distances are in metres, times in seconds, costs in the paper's units
(``c_ij`` summed over steps). The exact model these constants feed is described in
``docs/simulator.md``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from solvers.decide import METHODS, method_options
from solvers.errors import InvalidProblemError
from solvers.methods.base import OptionSpec
from solvers.problem import Parameters
from solvers.reports import EstimatorParameters

__all__ = ["SimConfig"]

Backend = Literal["numba", "numpy"]
GoalRule = Literal["spread", "scatter"]


@dataclass(frozen=True)
class SimConfig:
    """Constants of a simulation run (paper values where the paper gives one).

    Team and time
        n_robots : int
            Team size N (paper: 20).
        dimension : int
            2 (planar) or 3.
        steps : int
            Steps per run (paper: 3000).
        dt : float
            Integration step [s].
        decision_period : int
            Steps between two decisions of the central node (paper: 40). The first
            decision is at step 0.
        hop_delay : float
            One-hop communication delay [s] (paper: 0.5); a multiple of ``dt``.
        signal_speed : float
            Speed of the medium ``v`` [m/s] (sound in water); the estimator's hop radius is
            ``min(v * delay, R)``. Every hop takes ``hop_delay``, so ``v * hop_delay`` must
            be at least R (a link of length R is crossed in that time); lower is refused.

    Links and cost (eq. "cost distance")
        communication_radius : float
            R [m].
        rho_m : float
            Links longer than ``rho_m R`` are stressed and cost ``c_max (d - rho_m R)``.
        c_max : float
            Cost slope [cost per metre, per step].
        link_margin : float or None
            The planners keep the *references* of a kept link within ``R - link_margin``.
            ``None`` means ``2 d_M / lambda``: twice the largest tracking error, so that no
            disturbance can break a kept link. A smaller margin lets links break.

    Decision thresholds (Algorithm 1)
        alpha : float
            Threshold of the risk score ``P>(alpha)``, reported per link by
            ``solvers.score_links`` (and ``POST /v1/scores``); no decision uses it.
        p : float
            A candidate is added when its confidence score is ``>= 1 - p``.
        diameter_bound : int
            tau_D (paper: 8).
        cost_threshold : float
            c_bar: only links of estimated cost ``>= c_bar`` may be deleted. ``None`` means
            half the largest estimated cost, ``c_max R (1 - rho_m) / 2``.
        budget_margin, budget : float
            delta and C of the budget test (``inf``: no budget).
        decision_options : mapping
            Extra options of the decisions (e.g. ``{"time_limit": 5.0}`` for milp); each
            method gets those it takes (``time_limit`` reaches milp and relaxation, not
            greedy), and a name no method takes is an error.

    Motion (Assumption 1) and disturbance
        gain : float
            Tracking gain lambda > 1/2 [1/s] of ``p' = r' + lambda (r - p) + d``.
        disturbance_bound : float
            d_M [m/s]: the current field never exceeds it in norm.
        disturbance_modes : int
            Number of travelling sinusoidal modes of the current field.
        disturbance_wavelength : tuple of float
            Range of the modes' wavelengths [m].
        disturbance_period : tuple of float
            Range of the modes' periods [s].
        reference_speed : float
            Speed of every robot's reference toward its goal [m/s].
        projection_iterations : int
            Sweeps of the link-restraint projection per step (then an exact fallback).

    Mission
        start_radius : float
            Robots start uniformly in the disk (ball) of this radius [m]; redrawn until the
            initial graph (all pairs within ``R - link_margin``) is connected with diameter
            ``<= tau_D``.
        goal_rule : "spread" or "scatter"
            "spread": each robot's goal is its start scaled by ``goal_spread`` about the
            team's centroid (the team expands, links stretch, no two robots meet).
            "scatter": goals drawn uniformly in the disk (ball) of radius
            ``goal_spread * start_radius`` about the centroid (the team expands and mixes:
            paths cross, so links stretch and new close pairs appear).
        goal_spread : float
            Expansion factor of either rule.
        goal_jitter : float
            Uniform noise added to every goal coordinate [m] ("spread" only).

    Implementation
        backend : "numba" or "numpy"
            The compiled kernel (fast) or the vectorised numpy step (reference).
        reuse_decisions : bool
            Idealised methods (B, C): their problems (true positions) often repeat once the
            team is at rest. When the posed links, central node and stressed links are those
            of the previous decision, reuse its decision instead of asking the decider
            again. The core decides such problems from exactly these, so results are
            unchanged (checked at run time, and by a test); the reused decision reports the
            time measured when it was taken.

    Examples
    --------
    >>> cfg = SimConfig(n_robots=8, steps=200)
    >>> SimConfig.from_dict(cfg.to_dict()) == cfg
    True
    >>> cfg.hop_steps, round(cfg.plan_radius, 3)
    (5, 9.0)
    """

    n_robots: int = 20
    dimension: int = 2
    steps: int = 3000
    dt: float = 0.1
    decision_period: int = 40
    hop_delay: float = 0.5
    signal_speed: float = 1500.0
    communication_radius: float = 10.0
    rho_m: float = 0.6
    c_max: float = 0.01
    link_margin: float | None = None
    alpha: float = 0.8
    p: float = 0.1
    diameter_bound: int = 8
    cost_threshold: float | None = None
    budget_margin: float = 0.0
    budget: float = math.inf
    decision_options: Mapping[str, Any] = field(default_factory=dict)
    gain: float = 1.0
    disturbance_bound: float = 0.5
    disturbance_modes: int = 4
    disturbance_wavelength: tuple[float, float] = (20.0, 60.0)
    disturbance_period: tuple[float, float] = (30.0, 120.0)
    reference_speed: float = 0.1
    projection_iterations: int = 4
    start_radius: float = 10.0
    goal_rule: GoalRule = "spread"
    goal_spread: float = 2.5
    goal_jitter: float = 2.0
    backend: Backend = "numba"
    reuse_decisions: bool = True

    def __post_init__(self) -> None:
        _check_kinds(self)
        # numpy scalars as Python's, as the core takes them (and so that to_dict is JSON)
        options = {
            name: value.item() if isinstance(value, np.generic) else value
            for name, value in dict(self.decision_options).items()
        }
        object.__setattr__(self, "decision_options", options)
        for name in ("disturbance_wavelength", "disturbance_period"):
            value = getattr(self, name)
            object.__setattr__(self, name, tuple(float(v) for v in value))
        self.validate()

    # --- derived constants -------------------------------------------------------------------

    @property
    def hop_steps(self) -> int:
        """The one-hop delay in steps."""
        return round(self.hop_delay / self.dt)

    @property
    def margin(self) -> float:
        """The restraint margin actually used [m]."""
        if self.link_margin is None:
            return 2.0 * self.disturbance_bound / self.gain
        return float(self.link_margin)

    @property
    def plan_radius(self) -> float:
        """``R - margin``: how far apart the references of a kept link may be [m]."""
        return self.communication_radius - self.margin

    @property
    def c_bar(self) -> float:
        """The deletion threshold actually used."""
        if self.cost_threshold is None:
            return 0.5 * self.c_max * self.communication_radius * (1.0 - self.rho_m)
        return float(self.cost_threshold)

    def parameters(self) -> Parameters:
        """The decision thresholds as the core's :class:`~solvers.Parameters`."""
        return Parameters(
            communication_radius=self.communication_radius,
            rho_m=self.rho_m,
            c_max=self.c_max,
            alpha=self.alpha,
            p=self.p,
            diameter_bound=self.diameter_bound,
            cost_threshold=self.c_bar,
            budget_margin=self.budget_margin,
            budget=self.budget,
        )

    def estimator(self) -> EstimatorParameters:
        """The position estimator's constants."""
        return EstimatorParameters(
            gain=self.gain,
            disturbance_bound=self.disturbance_bound,
            signal_speed=self.signal_speed,
            communication_radius=self.communication_radius,
        )

    # --- checks and (de)serialisation --------------------------------------------------------

    def validate(self) -> None:
        """Raise :class:`InvalidProblemError` naming the first constant out of range."""
        _int_at_least("n_robots", self.n_robots, 2)
        if self.dimension not in (2, 3):
            raise InvalidProblemError("dimension", f"must be 2 or 3, got {self.dimension!r}")
        _int_at_least("steps", self.steps, 1)
        _int_at_least("decision_period", self.decision_period, 1)
        _int_at_least("disturbance_modes", self.disturbance_modes, 1)
        _int_at_least("projection_iterations", self.projection_iterations, 0)
        _int_at_least("diameter_bound", self.diameter_bound, 1)
        for name in (
            "dt",
            "hop_delay",
            "signal_speed",
            "communication_radius",
            "c_max",
            "reference_speed",
            "start_radius",
            "goal_spread",
        ):
            _positive(name, getattr(self, name))
        for name in ("disturbance_bound", "goal_jitter", "budget_margin"):
            _non_negative(name, getattr(self, name))
        if not self.gain > 0.5 or not math.isfinite(self.gain):
            raise InvalidProblemError(
                "gain", f"lambda must be a finite number > 1/2, got {self.gain!r}"
            )
        if abs(self.hop_delay / self.dt - self.hop_steps) > 1e-9 or self.hop_steps < 1:
            raise InvalidProblemError("hop_delay", "must be a positive multiple of dt")
        reach = self.signal_speed * self.hop_delay
        if reach < self.communication_radius * (1 - 1e-9):  # equal is sound; 3 * 0.3 < 0.9
            # Every hop takes hop_delay whatever its length, so a link of up to R must be
            # crossable by the signal in that time; else the estimator's premise (the next
            # robot on the path lies within v * delay) is false and regions miss robots.
            raise InvalidProblemError(
                "signal_speed",
                f"signal_speed * hop_delay = {reach:g} m is below communication_radius ="
                f" {self.communication_radius:g} m: a message would cross a link faster than"
                " the signal travels, and the regions would not contain the robots; raise"
                " signal_speed or hop_delay",
            )
        if not 0.0 <= self.margin < self.communication_radius:
            raise InvalidProblemError("link_margin", "must lie in [0, communication_radius)")
        for name in ("disturbance_wavelength", "disturbance_period"):
            low, high = getattr(self, name)
            if not (0.0 < low <= high and math.isfinite(high)):
                raise InvalidProblemError(name, "must be a range (low, high) with 0 < low <= high")
        if self.goal_rule not in ("spread", "scatter"):
            raise InvalidProblemError(
                "goal_rule", f"must be 'spread' or 'scatter', got {self.goal_rule!r}"
            )
        if self.backend not in ("numba", "numpy"):
            raise InvalidProblemError(
                "backend", f"must be 'numba' or 'numpy', got {self.backend!r}"
            )
        self.parameters().validate()
        specs: dict[str, list[OptionSpec]] = {}
        for m in METHODS:
            for n, spec in method_options(m).items():
                specs.setdefault(n, []).append(spec)
        for name, value in self.decision_options.items():
            if name not in specs:
                raise InvalidProblemError(
                    f"decision_options.{name}",
                    f"no method takes this option; options: {sorted(specs)}",
                )
            # the value too, before any run (a study of a method that ignores the option ran
            # silently with it, one that takes it failed at its first decision): a value no
            # method takes is refused; one that only some take is checked by the method
            errors = [spec.check(value) for spec in specs[name]]
            if all(errors):
                raise InvalidProblemError(f"decision_options.{name}", str(errors[0]))
        self.estimator().validate()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (``inf`` budget as the string ``"inf"``)."""
        out = dataclasses.asdict(self)
        out["decision_options"] = dict(self.decision_options)
        for name in ("disturbance_wavelength", "disturbance_period"):
            out[name] = list(out[name])
        if math.isinf(self.budget):
            out["budget"] = "inf"
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SimConfig:
        """Inverse of :meth:`to_dict`; unknown keys raise :class:`InvalidProblemError`."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise InvalidProblemError(unknown[0], "unknown simulation constant")
        values = dict(data)
        if values.get("budget") == "inf":
            values["budget"] = math.inf
        return cls(**values)


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


# What each annotation of SimConfig admits: a value of another kind (a string for the gain,
# 2.0 for the dimension, 5 for a range) is an InvalidProblemError naming the constant, not
# a TypeError from deep inside the run
_KINDS: dict[str, tuple[str, Callable[[object], bool]]] = {
    "int": ("an integer", lambda v: isinstance(v, int) and not isinstance(v, bool)),
    "float": ("a number", _is_number),
    "float | None": ("a number or null", lambda v: v is None or _is_number(v)),
    "bool": ("true or false", lambda v: isinstance(v, bool)),
    "Mapping[str, Any]": ("an object of options", lambda v: isinstance(v, Mapping)),
    "tuple[float, float]": (
        "a range [low, high] of two numbers",
        lambda v: isinstance(v, list | tuple) and len(v) == 2 and all(map(_is_number, v)),
    ),
    "GoalRule": ("a string", lambda v: isinstance(v, str)),
    "Backend": ("a string", lambda v: isinstance(v, str)),
}


def _check_kinds(config: SimConfig) -> None:
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        what, admits = _KINDS[str(f.type)]
        if not admits(value):
            raise InvalidProblemError(f.name, f"must be {what}, got {value!r}")


def _int_at_least(name: str, value: object, low: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise InvalidProblemError(name, f"must be an integer >= {low}, got {value!r}")


def _positive(name: str, value: float) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
        raise InvalidProblemError(name, f"must be a finite number > 0, got {value!r}")


def _non_negative(name: str, value: float) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0.0):
        raise InvalidProblemError(name, f"must be a finite number >= 0, got {value!r}")
