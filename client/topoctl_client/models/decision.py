from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..models.limit import Limit
from ..models.method import Method
from ..models.status import Status

if TYPE_CHECKING:
    from ..models.decision_details import DecisionDetails
    from ..models.decision_options import DecisionOptions
    from ..models.provenance import Provenance
    from ..models.timings import Timings


T = TypeVar("T", bound="Decision")


@_attrs_define
class Decision:
    """What to delete (E_d) and add (E_f), the next central node and the evidence.

    Costs and diameters are null when unknown and diameters are null for a disconnected
    graph. When no solver result comes back the answer is still 200, with nothing deleted
    or added, the central node unchanged and costs, diameters and bounds null: status
    NO_SOLUTION_FOUND with limit TIME when the server's hard deadline passed (the solver
    was stopped; more time may help), and status NUMERICAL_ERROR with limit NONE when the
    solver's worker process died (the solver failed rather than ran out of a limit, which
    is what NUMERICAL_ERROR reports; the worker was replaced). ``message`` says which.

        Attributes:
            added_links (list[list[int | str]]): E_f, candidate links to add.
            bound (float | None): Best known lower bound of the objective; null when unknown or INFEASIBLE.
            budget_met (bool | None): cost_after_deletion <= budget - budget_margin [C - delta]: the budget is tested on E -
                E_d, as in Algorithm 1; the links added (E_f) are not counted (compare cost_after).
            central_node (int | str): A node label: an integer (|label| <= 2**53 - 1) or a string of at most 256 characters.
                1 and "1" are different labels. An integer is written without a fraction or exponent (1, not 1.0, which JSON
                Schema counts as an integer and this service refuses as a number).
            cost_after (float | None): Estimated cost of (E - E_d) + E_f: its links' costs summed; null if not finite (a
                disconnected graph's cost is infinite) or unknown.
            cost_after_deletion (float | None): Estimated cost of E - E_d: its links' costs summed; null if not finite (a
                disconnected graph's cost is infinite) or unknown.
            cost_before (float | None): Estimated cost of E: its links' costs summed; null if not finite (a disconnected
                graph's cost is infinite) or unknown.
            deleted_links (list[list[int | str]]): E_d, a subset of the base links.
            details (DecisionDetails): What the method reports of its own work (nodes as labels): milp its formulation,
                rounds and cuts, presolve ('mst' when no model was built), and per formulation lp_rounds, mip_rounds,
                diameter_cuts, directed_cuts (covering), aggregated, strict, sources (layered), variables, depth, centre
                (center); relaxation its lp_bound, mst_bound, sources, source_mode, rounds, rounding_threshold and
                deletion_order; mst_diameter its swaps; empty for the others and when no solver result came back.
            diameter_after (int | None): Hop diameter of (E - E_d) + E_f; null for a disconnected graph or when unknown.
            diameter_after_deletion (int | None): Hop diameter of E - E_d; null for a disconnected graph or when unknown.
            diameter_before (int | None): Hop diameter of E; null for a disconnected graph or when unknown.
            fallback_central_node (int | str): A node label: an integer (|label| <= 2**53 - 1) or a string of at most 256
                characters. 1 and "1" are different labels. An integer is written without a fraction or exponent (1, not 1.0,
                which JSON Schema counts as an integer and this service refuses as a number).
            gap (float | None): Relative gap (objective - bound) / |objective|; null without both.
            limit (Limit): Which limit stopped a method early (NONE when it ran to completion).
            message (str): What happened, in words (empty when nothing to say).
            method (Method): A registered method.
            objective (float | None): The method's objective value (the kept graph's cost, or the number of deletions for
                milp's keep_most); null when unknown, and for every status but OPTIMAL and FEASIBLE (no solution, no objective
                value).
            options (DecisionOptions): Every option in effect, defaults filled in (they depend on the method).
            provenance (Provenance): What produced an answer, so that it can be reproduced.
            status (Status): How a method ended.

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
            timings (Timings): Seconds spent scoring, building, solving and in total (the core's clock), and the
                server's wall clock for the request (queueing and transfer to the worker included).
    """

    added_links: list[list[int | str]]
    bound: float | None
    budget_met: bool | None
    central_node: int | str
    cost_after: float | None
    cost_after_deletion: float | None
    cost_before: float | None
    deleted_links: list[list[int | str]]
    details: DecisionDetails
    diameter_after: int | None
    diameter_after_deletion: int | None
    diameter_before: int | None
    fallback_central_node: int | str
    gap: float | None
    limit: Limit
    message: str
    method: Method
    objective: float | None
    options: DecisionOptions
    provenance: Provenance
    status: Status
    timings: Timings

    def to_dict(self) -> dict[str, Any]:
        added_links = []
        for added_links_item_data in self.added_links:
            added_links_item = []
            for componentsschemas_link_item_data in added_links_item_data:
                componentsschemas_link_item: int | str
                componentsschemas_link_item = componentsschemas_link_item_data
                added_links_item.append(componentsschemas_link_item)

            added_links.append(added_links_item)

        bound: float | None
        bound = self.bound

        budget_met: bool | None
        budget_met = self.budget_met

        central_node: int | str
        central_node = self.central_node

        cost_after: float | None
        cost_after = self.cost_after

        cost_after_deletion: float | None
        cost_after_deletion = self.cost_after_deletion

        cost_before: float | None
        cost_before = self.cost_before

        deleted_links = []
        for deleted_links_item_data in self.deleted_links:
            deleted_links_item = []
            for componentsschemas_link_item_data in deleted_links_item_data:
                componentsschemas_link_item: int | str
                componentsschemas_link_item = componentsschemas_link_item_data
                deleted_links_item.append(componentsschemas_link_item)

            deleted_links.append(deleted_links_item)

        details = self.details.to_dict()

        diameter_after: int | None
        diameter_after = self.diameter_after

        diameter_after_deletion: int | None
        diameter_after_deletion = self.diameter_after_deletion

        diameter_before: int | None
        diameter_before = self.diameter_before

        fallback_central_node: int | str
        fallback_central_node = self.fallback_central_node

        gap: float | None
        gap = self.gap

        limit = self.limit.value

        message = self.message

        method = self.method.value

        objective: float | None
        objective = self.objective

        options = self.options.to_dict()

        provenance = self.provenance.to_dict()

        status = self.status.value

        timings = self.timings.to_dict()

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "added_links": added_links,
                "bound": bound,
                "budget_met": budget_met,
                "central_node": central_node,
                "cost_after": cost_after,
                "cost_after_deletion": cost_after_deletion,
                "cost_before": cost_before,
                "deleted_links": deleted_links,
                "details": details,
                "diameter_after": diameter_after,
                "diameter_after_deletion": diameter_after_deletion,
                "diameter_before": diameter_before,
                "fallback_central_node": fallback_central_node,
                "gap": gap,
                "limit": limit,
                "message": message,
                "method": method,
                "objective": objective,
                "options": options,
                "provenance": provenance,
                "status": status,
                "timings": timings,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        from ..models.decision_details import DecisionDetails
        from ..models.decision_options import DecisionOptions
        from ..models.provenance import Provenance
        from ..models.timings import Timings

        d = dict(src_dict)
        added_links = []
        _added_links = d.pop("added_links")
        for added_links_item_data in _added_links:
            added_links_item = []
            _added_links_item = added_links_item_data
            for componentsschemas_link_item_data in _added_links_item:

                def _parse_componentsschemas_link_item(data: object) -> int | str:
                    return cast(int | str, data)

                componentsschemas_link_item = _parse_componentsschemas_link_item(
                    componentsschemas_link_item_data
                )

                added_links_item.append(componentsschemas_link_item)

            added_links.append(added_links_item)

        def _parse_bound(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        bound = _parse_bound(d.pop("bound"))

        def _parse_budget_met(data: object) -> bool | None:
            if data is None:
                return data
            return cast(bool | None, data)

        budget_met = _parse_budget_met(d.pop("budget_met"))

        def _parse_central_node(data: object) -> int | str:
            return cast(int | str, data)

        central_node = _parse_central_node(d.pop("central_node"))

        def _parse_cost_after(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        cost_after = _parse_cost_after(d.pop("cost_after"))

        def _parse_cost_after_deletion(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        cost_after_deletion = _parse_cost_after_deletion(d.pop("cost_after_deletion"))

        def _parse_cost_before(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        cost_before = _parse_cost_before(d.pop("cost_before"))

        deleted_links = []
        _deleted_links = d.pop("deleted_links")
        for deleted_links_item_data in _deleted_links:
            deleted_links_item = []
            _deleted_links_item = deleted_links_item_data
            for componentsschemas_link_item_data in _deleted_links_item:

                def _parse_componentsschemas_link_item(data: object) -> int | str:
                    return cast(int | str, data)

                componentsschemas_link_item = _parse_componentsschemas_link_item(
                    componentsschemas_link_item_data
                )

                deleted_links_item.append(componentsschemas_link_item)

            deleted_links.append(deleted_links_item)

        details = DecisionDetails.from_dict(d.pop("details"))

        def _parse_diameter_after(data: object) -> int | None:
            if data is None:
                return data
            return cast(int | None, data)

        diameter_after = _parse_diameter_after(d.pop("diameter_after"))

        def _parse_diameter_after_deletion(data: object) -> int | None:
            if data is None:
                return data
            return cast(int | None, data)

        diameter_after_deletion = _parse_diameter_after_deletion(
            d.pop("diameter_after_deletion")
        )

        def _parse_diameter_before(data: object) -> int | None:
            if data is None:
                return data
            return cast(int | None, data)

        diameter_before = _parse_diameter_before(d.pop("diameter_before"))

        def _parse_fallback_central_node(data: object) -> int | str:
            return cast(int | str, data)

        fallback_central_node = _parse_fallback_central_node(
            d.pop("fallback_central_node")
        )

        def _parse_gap(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        gap = _parse_gap(d.pop("gap"))

        limit = Limit(d.pop("limit"))

        message = d.pop("message")

        method = Method(d.pop("method"))

        def _parse_objective(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        objective = _parse_objective(d.pop("objective"))

        options = DecisionOptions.from_dict(d.pop("options"))

        provenance = Provenance.from_dict(d.pop("provenance"))

        status = Status(d.pop("status"))

        timings = Timings.from_dict(d.pop("timings"))

        decision = cls(
            added_links=added_links,
            bound=bound,
            budget_met=budget_met,
            central_node=central_node,
            cost_after=cost_after,
            cost_after_deletion=cost_after_deletion,
            cost_before=cost_before,
            deleted_links=deleted_links,
            details=details,
            diameter_after=diameter_after,
            diameter_after_deletion=diameter_after_deletion,
            diameter_before=diameter_before,
            fallback_central_node=fallback_central_node,
            gap=gap,
            limit=limit,
            message=message,
            method=method,
            objective=objective,
            options=options,
            provenance=provenance,
            status=status,
            timings=timings,
        )

        return decision
