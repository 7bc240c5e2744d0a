"""The one result type every method returns.

Modelled on OR-Tools MathOpt: *why* a method stopped (:class:`Status`) is kept apart from
*which limit* (if any) stopped it (:class:`Limit`); the objective is given with the best
known lower bound and the relative gap between them.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .problem import Link, Node

__all__ = ["Decision", "Limit", "Status", "Timings", "graph_cost", "relative_gap"]


class Status(enum.StrEnum):
    """How a method ended.

    OPTIMAL
        The decision is feasible and proven optimal (within the requested gap).
    FEASIBLE
        The decision meets every constraint (connectivity, diameter bound, budget) but is
        not proven optimal; heuristics always end here when they succeed.
    INFEASIBLE
        No decision can meet the constraints (e.g. the base graph's diameter already exceeds
        the bound, or a minimum spanning tree costs more than the budget; in tree mode, no
        spanning tree meets them); ``message`` says which. A proof: no limit, no bound.
        A method may still return its best effort (the greedy's deletions, which keep
        connectivity and the bound; Method B's tree); ``milp`` deletes nothing.
    NO_SOLUTION_FOUND
        The method found no decision meeting every constraint, without proving that none
        exists. Heuristics and ``relaxation`` still return their best effort (flagged by
        ``budget_met`` and the diameter); ``milp`` returns no deletion.
    NUMERICAL_ERROR
        A solver failed numerically, or the process solving it ended without an answer
        (the service's workers); nothing is deleted.
    """

    OPTIMAL = "OPTIMAL"
    FEASIBLE = "FEASIBLE"
    INFEASIBLE = "INFEASIBLE"
    NO_SOLUTION_FOUND = "NO_SOLUTION_FOUND"
    NUMERICAL_ERROR = "NUMERICAL_ERROR"


class Limit(enum.StrEnum):
    """Which limit stopped a method early (NONE when it ran to completion)."""

    NONE = "NONE"
    TIME = "TIME"
    ITERATION = "ITERATION"
    OTHER = "OTHER"


@dataclass(frozen=True)
class Timings:
    """Wall-clock seconds: scoring the links, building a model, solving, and in total."""

    scoring: float = 0.0
    build: float = 0.0
    solve: float = 0.0
    total: float = 0.0


@dataclass(frozen=True)
class Decision:
    """What the central node broadcasts, with the evidence for it.

    Attributes
    ----------
    deleted_links, added_links : tuple of links
        E_d (a subset of the base links) and E_f (candidate links, disjoint from the base).
    central_node : node
        Central node of ``(E - E_d) + E_f``, the graph once every addition confirms.
    fallback_central_node : node
        Central node of ``E - E_d``, to use if no addition confirms.
    cost_before, cost_after_deletion, cost_after : float
        Estimated total cost of ``E``, ``E - E_d`` and ``(E - E_d) + E_f``; ``inf`` for a
        disconnected graph (see :func:`graph_cost`).
    diameter_before, diameter_after_deletion, diameter_after : int or None
        Hop diameters of the same three graphs; None for a disconnected graph (possible
        only when the problem was not validated, or in a decision that is not feasible).
    budget_met : bool
        Whether ``cost_after_deletion <= budget - budget_margin``.
    objective, bound, gap : float or None
        The method's objective value, the best known lower bound on it, and their
        relative gap (None when unknown). Only a solution (OPTIMAL, FEASIBLE) has an
        objective value, and so a gap; a bound can come with any status but INFEASIBLE.
    options : mapping
        Every option in effect, defaults filled in.
    details : mapping
        What the method reports of its own work, as JSON values (non-finite numbers as
        None, nodes as the problem's labels). ``milp``: ``formulation``, ``rounds``,
        ``cuts``, and ``presolve`` ("mst" when a minimum spanning tree met the bound and no
        model was built); then per formulation: covering ``lp_rounds``, ``mip_rounds``,
        ``diameter_cuts``, ``directed_cuts``; layered ``aggregated``, ``strict``,
        ``sources``; center ``variables``, ``depth``, ``centre`` ("node" or "link").
        ``relaxation``: ``lp_bound``, ``mst_bound``, ``sources``, ``source_mode`` ("all",
        "generate", or None without an LP round), ``rounds``, ``rounding_threshold`` and
        ``deletion_order`` (of the LP rounding that made the answer; None otherwise).
        ``mst_diameter``: ``swaps``. Empty for the others.
    """

    deleted_links: tuple[Link, ...]
    added_links: tuple[Link, ...]
    central_node: Node
    fallback_central_node: Node
    cost_before: float
    cost_after_deletion: float
    cost_after: float
    diameter_before: int | None
    diameter_after_deletion: int | None
    diameter_after: int | None
    budget_met: bool
    method: str
    status: Status
    limit: Limit = Limit.NONE
    message: str = ""
    objective: float | None = None
    bound: float | None = None
    gap: float | None = None
    timings: Timings = field(default_factory=Timings)
    options: Mapping[str, Any] = field(default_factory=dict)
    details: Mapping[str, Any] = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        """Whether the decision meets every constraint."""
        return self.status in (Status.OPTIMAL, Status.FEASIBLE)


def graph_cost(link_cost_sum: float, connected: bool) -> float:
    """The estimated total cost of a graph: its links' costs summed, infinite if disconnected.

    A disconnected team has lost a robot, which no link saving makes up for.

    >>> graph_cost(2.5, True), graph_cost(2.5, False)
    (2.5, inf)
    """
    return link_cost_sum if connected else math.inf


def relative_gap(objective: float | None, bound: float | None) -> float | None:
    """``(objective - bound) / |objective|``, 0 when both are 0, None if unknown.

    Relative whatever the scale of the costs (an objective of 1e-13 with a bound of 0 is a
    gap of 1, not 0). An objective of 0 with a bound below it reports 1.

    >>> relative_gap(2.0, 1.5), relative_gap(4e-13, 2e-13), relative_gap(0.0, 0.0)
    (0.25, 0.5, 0.0)
    """
    if objective is None or bound is None or not math.isfinite(objective):
        return None
    if objective - bound <= 1e-12 * abs(objective):
        return 0.0
    if objective == 0.0:
        return 1.0
    return max(0.0, (objective - bound) / abs(objective))
