"""What a run returns: per-step metrics, per-decision records, a summary, the final state."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .state import Metrics

__all__ = ["DecisionRecord", "FinalState", "RunResult"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class DecisionRecord:
    """One decision of the central node.

    ``status`` is the core's status, or ``"SKIPPED"`` when the central node's graph was
    disconnected (after a break) so that no decision could be posed. ``region_excess`` is the
    largest distance by which a true position lay outside its region (``<= 0``: every region
    contained its robot). ``decision_time`` is the wall time of the decider call [s].
    ``reused``: an idealised method met exactly the scored problem of its previous decision
    and the simulator reused that decision (``decision_time`` is then the time measured when
    it was taken; see :attr:`sim.SimConfig.reuse_decisions`).
    """

    step: int
    central_node: int
    status: str
    deleted: int
    added: int
    diameter_after_deletion: int
    decision_time: float
    region_excess: float
    reused: bool = False


@dataclass(frozen=True)
class FinalState:
    """The last step, for figures: positions, real links, central node, one ball per region.

    ``region_centres`` / ``region_radii`` give, for every robot, the smallest ball of the
    region the central node would estimate at the end (radius 0 for the idealised methods).
    """

    positions: FloatArray
    links: list[tuple[int, int]]
    central_node: int
    region_centres: FloatArray
    region_radii: FloatArray
    goals: FloatArray


@dataclass
class RunResult:
    """Result of :func:`sim.simulate`.

    Attributes
    ----------
    method, seed : the run's method and seed.
    metrics : :class:`~sim.state.Metrics`
        Per-step arrays: ``real_links``, ``central_links``, ``stressed_links`` (cost > 0),
        ``cost`` (sum of ``c_ij`` over the real links), ``broken_links`` (failures at this
        step), ``diameter`` (real graph, ``-1`` when disconnected), ``central_node``,
        ``decision_time`` (NaN except at decision steps).
    decisions : list of :class:`DecisionRecord`
    final : :class:`FinalState`
    wall_time, cpu_time : float
        Seconds for the whole run (not part of the deterministic result).
    """

    method: str
    seed: Any
    metrics: Metrics
    decisions: list[DecisionRecord]
    final: FinalState
    wall_time: float = 0.0
    cpu_time: float = 0.0
    config: dict[str, Any] = field(default_factory=dict)

    @property
    def cumulative_cost(self) -> float:
        """C = sum over steps and real links of c_ij (finite: breaks are counted apart)."""
        return float(self.metrics.cost.sum())

    @property
    def total_broken(self) -> int:
        return int(self.metrics.broken_links.sum())

    @property
    def mean_decision_time(self) -> float:
        times = [d.decision_time for d in self.decisions if d.status != "SKIPPED"]
        return float(np.mean(times)) if times else math.nan

    def summary(self) -> dict[str, Any]:
        """Scalars of the run (JSON-ready)."""
        m = self.metrics
        return {
            "method": self.method,
            "seed": self.seed,
            "cumulative_cost": self.cumulative_cost,
            "total_broken": self.total_broken,
            "mean_decision_time": _json_float(self.mean_decision_time),
            "total_decision_time": float(sum(d.decision_time for d in self.decisions)),
            "decisions": len(self.decisions),
            "mean_links": float(m.real_links.mean()),
            "mean_stressed_links": float(m.stressed_links.mean()),
            "max_diameter": int(m.diameter.max()),
            "final_links": len(self.final.links),
            "wall_time": self.wall_time,
            "cpu_time": self.cpu_time,
        }

    def deterministic_dict(self) -> dict[str, Any]:
        """Everything that depends on the seed only (timings left out); for comparisons."""
        out = self.to_dict()
        for key in ("wall_time", "cpu_time", "mean_decision_time", "total_decision_time"):
            out["summary"].pop(key)
        out["metrics"].pop("decision_time")
        for d in out["decisions"]:
            d.pop("decision_time")
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (NaN as ``None``)."""
        m = self.metrics
        metrics = {name: value.tolist() for name, value in vars(m).items()}
        metrics["decision_time"] = [_json_float(x) for x in m.decision_time.tolist()]
        f = self.final
        return {
            "method": self.method,
            "seed": self.seed,
            "config": self.config,
            "summary": self.summary(),
            "metrics": metrics,
            "decisions": [
                {**vars(d), "decision_time": d.decision_time, "region_excess": d.region_excess}
                for d in self.decisions
            ],
            "final": {
                "positions": f.positions.tolist(),
                "links": [list(e) for e in f.links],
                "central_node": f.central_node,
                "region_centres": f.region_centres.tolist(),
                "region_radii": f.region_radii.tolist(),
                "goals": f.goals.tolist(),
            },
        }


def _json_float(x: float) -> float | None:
    return None if math.isnan(x) else float(x)
