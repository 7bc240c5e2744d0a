"""topoctl's multi-robot simulator: the paper's Section V study, reproducible.

:func:`simulate` runs one team under one decision method and returns a
:class:`RunResult`; :class:`SimConfig` holds every constant. The model is described in
``docs/simulator.md``.
"""

from .config import SimConfig
from .engine import Decider, in_process_decider, simulate
from .protocol import SIM_METHODS
from .result import DecisionRecord, FinalState, RunResult
from .state import Metrics

__all__ = [
    "SIM_METHODS",
    "Decider",
    "DecisionRecord",
    "FinalState",
    "Metrics",
    "RunResult",
    "SimConfig",
    "in_process_decider",
    "simulate",
]
