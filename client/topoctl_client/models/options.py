from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define

from ..models.budget_rule import BudgetRule
from ..models.candidate_order import CandidateOrder
from ..models.central_node_rule import CentralNodeRule
from ..models.formulation import Formulation
from ..models.kkt_solver import KktSolver
from ..models.lp_sources import LpSources
from ..models.objective import Objective
from ..models.reading import Reading
from ..models.rounding import Rounding
from ..models.score_method import ScoreMethod
from ..types import UNSET, Unset

T = TypeVar("T", bound="Options")


@_attrs_define
class Options:
    """Every option of every method; give only those the chosen method takes.

    Attributes:
        aggregated (bool | None | Unset): Aggregated linking rows (strong); False gives the plain hop-indexed LP.
            Methods: relaxation (default True).
        budget_rule (BudgetRule | None | Unset): 'final': delete while the diameter bound holds and report whether the
            final graph meets the budget; 'paper': accept a deletion only if the remaining estimated cost is within budget -
            budget_margin (the listing's literal test). Methods: greedy (default 'final').
        candidate_order (CandidateOrder | None | Unset): Order of Part A's deletion candidates: 'cost' (descending
            estimated cost, ties in node-index order) or 'paper' (the listing's node-index order: by i, then j). Neither
            depends on the order the links are given in. Methods: greedy (default 'cost').
        central_node_rule (CentralNodeRule | None | Unset): 'reelect' the central node after the decision (Method A) or
            keep it 'fixed' (Method D). All methods; default 'reelect'.
        formulation (Formulation | None | Unset): 'auto' (center_split in tree mode, else covering, the optimal tree,
            covering again), 'covering' (covering cuts and an arborescence, row generation), 'center' (tree mode only:
            centre-based compact model), 'center_split' (tree mode only: the same model once per candidate centre, in the
            order of their LP bounds), 'layered' (hop-indexed, aggregated linking rows) or 'layered_plain' (hop-indexed,
            plain rows). Methods: milp (default 'auto').
        kkt_solver (KktSolver | None | Unset): Clarabel's sparse factorisation of the KKT system, on one thread: 'faer'
            (about a quarter faster on the N = 200 LP) or 'qdldl' (Clarabel's default); same answers. Methods: relaxation
            (default 'faer').
        lp_max_iter (int | None | Unset): Most Clarabel iterations of one LP round (200 is Clarabel's default). Unlike
            time_limit, a cap that stops at the same point on any machine; a round it stops keeps the valid Lagrangian bound
            of its last iterate, and the answer reports limit ITERATION unless that bound proves it (OPTIMAL or INFEASIBLE:
            limit NONE). Methods: relaxation (default 200).
        lp_sources (LpSources | None | Unset): 'all' nodes as sources, 'generate' them from violations, or 'auto': all
            when the LP fits in max_lp_size variables. Methods: relaxation (default 'auto').
        lp_tolerance (float | None | Unset): Clarabel's gap and feasibility tolerance; null: 1e-6 with all sources, 1e-3
            under source generation (the bound stays valid either way, only weaker when loose). Methods: relaxation (default
            None).
        max_lp_size (int | None | Unset): Most layered LP variables (all sources under 'auto', and the cap of source
            generation, which always keeps one source). Methods: relaxation (default 16000).
        max_swaps (int | None | Unset): Most diameter-path swaps Method C tries before falling back. Methods:
            mst_diameter (default 1000).
        mip_rel_gap (float | None | Unset): Relative optimality gap at which the search stops; OPTIMAL then means
            optimal within it (the decision's gap is the proven one). HiGHS meets its rows within 1e-6 and closes on an
            absolute gap of 1e-6 (in units of the largest link cost), so the searches read gaps below that as that: OPTIMAL
            is then optimal within it, and the bound says so. Methods: milp (default 1e-06).
        objective (None | Objective | Unset): 'cost': minimise the estimated cost kept; 'keep_most': delete the fewest
            links within the budget. Methods: milp (default 'cost'; 'cost' or 'keep_most'), relaxation (default 'cost';
            'cost' only).
        reading (None | Reading | Unset): Reading of the score measure: 'uniform' or 'interval'. All methods; default
            'uniform'.
        rounding (None | Rounding | Unset): How the LP answer x is rounded: 'basic' keeps x >= 0.5, 0.25 or 0.75 and
            prunes by cost; 'many' (never costlier) adds thresholds 0.1, 0.4, 0.6, 0.9 and 0.01 and the pruning orders cost
            * (1 - x) and x. The cheapest repaired graph is kept. Methods: relaxation (default 'many').
        score_method (None | ScoreMethod | Unset): 'exact' closed forms (balls) / smoothed QMC estimates (intersections
            of balls), or the paper's 'montecarlo'; reading='uniform' only (the interval reading needs no samples: closed
            forms for balls, certified d_min and best-found d_max for intersections). All methods; default 'exact'.
        score_samples (int | None | Unset): Samples per region (exact, intersections) or per link (montecarlo). All
            methods; default 512.
        seed (int | None | Unset): Seed of every random choice; same input and seed, same answer. All methods; default
            0.
        strict (bool | None | Unset): Exact-layer rows (stronger) instead of cumulative ones. Methods: relaxation
            (default True).
        time_limit (float | None | Unset): Wall-clock limit in seconds over all solver rounds (scoring and a process's
            one-time import of CVXPY excluded). Methods: milp (default 10.0), relaxation (default 10.0). Over HTTP the limit
            counts from the arrival of the whole request body: reading and checking it, waiting for a solver slot and
            scoring the links all come out of it (the answer's message says when they cut the method's time). The server
            caps it at its max_time_limit (listed by GET /v1/methods; default 120 s) and echoes the value used in the
            answer's options.
        tree (bool | None | Unset): Keep exactly n - 1 links: the diameter-constrained minimum spanning tree. Methods:
            milp (default False).
    """

    aggregated: bool | None | Unset = UNSET
    budget_rule: BudgetRule | None | Unset = UNSET
    candidate_order: CandidateOrder | None | Unset = UNSET
    central_node_rule: CentralNodeRule | None | Unset = UNSET
    formulation: Formulation | None | Unset = UNSET
    kkt_solver: KktSolver | None | Unset = UNSET
    lp_max_iter: int | None | Unset = UNSET
    lp_sources: LpSources | None | Unset = UNSET
    lp_tolerance: float | None | Unset = UNSET
    max_lp_size: int | None | Unset = UNSET
    max_swaps: int | None | Unset = UNSET
    mip_rel_gap: float | None | Unset = UNSET
    objective: None | Objective | Unset = UNSET
    reading: None | Reading | Unset = UNSET
    rounding: None | Rounding | Unset = UNSET
    score_method: None | ScoreMethod | Unset = UNSET
    score_samples: int | None | Unset = UNSET
    seed: int | None | Unset = UNSET
    strict: bool | None | Unset = UNSET
    time_limit: float | None | Unset = UNSET
    tree: bool | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        aggregated: bool | None | Unset
        if isinstance(self.aggregated, Unset):
            aggregated = UNSET
        else:
            aggregated = self.aggregated

        budget_rule: None | str | Unset
        if isinstance(self.budget_rule, Unset):
            budget_rule = UNSET
        elif isinstance(self.budget_rule, BudgetRule):
            budget_rule = self.budget_rule.value
        else:
            budget_rule = self.budget_rule

        candidate_order: None | str | Unset
        if isinstance(self.candidate_order, Unset):
            candidate_order = UNSET
        elif isinstance(self.candidate_order, CandidateOrder):
            candidate_order = self.candidate_order.value
        else:
            candidate_order = self.candidate_order

        central_node_rule: None | str | Unset
        if isinstance(self.central_node_rule, Unset):
            central_node_rule = UNSET
        elif isinstance(self.central_node_rule, CentralNodeRule):
            central_node_rule = self.central_node_rule.value
        else:
            central_node_rule = self.central_node_rule

        formulation: None | str | Unset
        if isinstance(self.formulation, Unset):
            formulation = UNSET
        elif isinstance(self.formulation, Formulation):
            formulation = self.formulation.value
        else:
            formulation = self.formulation

        kkt_solver: None | str | Unset
        if isinstance(self.kkt_solver, Unset):
            kkt_solver = UNSET
        elif isinstance(self.kkt_solver, KktSolver):
            kkt_solver = self.kkt_solver.value
        else:
            kkt_solver = self.kkt_solver

        lp_max_iter: int | None | Unset
        if isinstance(self.lp_max_iter, Unset):
            lp_max_iter = UNSET
        else:
            lp_max_iter = self.lp_max_iter

        lp_sources: None | str | Unset
        if isinstance(self.lp_sources, Unset):
            lp_sources = UNSET
        elif isinstance(self.lp_sources, LpSources):
            lp_sources = self.lp_sources.value
        else:
            lp_sources = self.lp_sources

        lp_tolerance: float | None | Unset
        if isinstance(self.lp_tolerance, Unset):
            lp_tolerance = UNSET
        else:
            lp_tolerance = self.lp_tolerance

        max_lp_size: int | None | Unset
        if isinstance(self.max_lp_size, Unset):
            max_lp_size = UNSET
        else:
            max_lp_size = self.max_lp_size

        max_swaps: int | None | Unset
        if isinstance(self.max_swaps, Unset):
            max_swaps = UNSET
        else:
            max_swaps = self.max_swaps

        mip_rel_gap: float | None | Unset
        if isinstance(self.mip_rel_gap, Unset):
            mip_rel_gap = UNSET
        else:
            mip_rel_gap = self.mip_rel_gap

        objective: None | str | Unset
        if isinstance(self.objective, Unset):
            objective = UNSET
        elif isinstance(self.objective, Objective):
            objective = self.objective.value
        else:
            objective = self.objective

        reading: None | str | Unset
        if isinstance(self.reading, Unset):
            reading = UNSET
        elif isinstance(self.reading, Reading):
            reading = self.reading.value
        else:
            reading = self.reading

        rounding: None | str | Unset
        if isinstance(self.rounding, Unset):
            rounding = UNSET
        elif isinstance(self.rounding, Rounding):
            rounding = self.rounding.value
        else:
            rounding = self.rounding

        score_method: None | str | Unset
        if isinstance(self.score_method, Unset):
            score_method = UNSET
        elif isinstance(self.score_method, ScoreMethod):
            score_method = self.score_method.value
        else:
            score_method = self.score_method

        score_samples: int | None | Unset
        if isinstance(self.score_samples, Unset):
            score_samples = UNSET
        else:
            score_samples = self.score_samples

        seed: int | None | Unset
        if isinstance(self.seed, Unset):
            seed = UNSET
        else:
            seed = self.seed

        strict: bool | None | Unset
        if isinstance(self.strict, Unset):
            strict = UNSET
        else:
            strict = self.strict

        time_limit: float | None | Unset
        if isinstance(self.time_limit, Unset):
            time_limit = UNSET
        else:
            time_limit = self.time_limit

        tree: bool | None | Unset
        if isinstance(self.tree, Unset):
            tree = UNSET
        else:
            tree = self.tree

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if aggregated is not UNSET:
            field_dict["aggregated"] = aggregated
        if budget_rule is not UNSET:
            field_dict["budget_rule"] = budget_rule
        if candidate_order is not UNSET:
            field_dict["candidate_order"] = candidate_order
        if central_node_rule is not UNSET:
            field_dict["central_node_rule"] = central_node_rule
        if formulation is not UNSET:
            field_dict["formulation"] = formulation
        if kkt_solver is not UNSET:
            field_dict["kkt_solver"] = kkt_solver
        if lp_max_iter is not UNSET:
            field_dict["lp_max_iter"] = lp_max_iter
        if lp_sources is not UNSET:
            field_dict["lp_sources"] = lp_sources
        if lp_tolerance is not UNSET:
            field_dict["lp_tolerance"] = lp_tolerance
        if max_lp_size is not UNSET:
            field_dict["max_lp_size"] = max_lp_size
        if max_swaps is not UNSET:
            field_dict["max_swaps"] = max_swaps
        if mip_rel_gap is not UNSET:
            field_dict["mip_rel_gap"] = mip_rel_gap
        if objective is not UNSET:
            field_dict["objective"] = objective
        if reading is not UNSET:
            field_dict["reading"] = reading
        if rounding is not UNSET:
            field_dict["rounding"] = rounding
        if score_method is not UNSET:
            field_dict["score_method"] = score_method
        if score_samples is not UNSET:
            field_dict["score_samples"] = score_samples
        if seed is not UNSET:
            field_dict["seed"] = seed
        if strict is not UNSET:
            field_dict["strict"] = strict
        if time_limit is not UNSET:
            field_dict["time_limit"] = time_limit
        if tree is not UNSET:
            field_dict["tree"] = tree

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)

        def _parse_aggregated(data: object) -> bool | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(bool | None | Unset, data)

        aggregated = _parse_aggregated(d.pop("aggregated", UNSET))

        def _parse_budget_rule(data: object) -> BudgetRule | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                budget_rule_type_0 = BudgetRule(data)

                return budget_rule_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(BudgetRule | None | Unset, data)

        budget_rule = _parse_budget_rule(d.pop("budget_rule", UNSET))

        def _parse_candidate_order(data: object) -> CandidateOrder | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                candidate_order_type_0 = CandidateOrder(data)

                return candidate_order_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(CandidateOrder | None | Unset, data)

        candidate_order = _parse_candidate_order(d.pop("candidate_order", UNSET))

        def _parse_central_node_rule(data: object) -> CentralNodeRule | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                central_node_rule_type_0 = CentralNodeRule(data)

                return central_node_rule_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(CentralNodeRule | None | Unset, data)

        central_node_rule = _parse_central_node_rule(d.pop("central_node_rule", UNSET))

        def _parse_formulation(data: object) -> Formulation | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                formulation_type_0 = Formulation(data)

                return formulation_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(Formulation | None | Unset, data)

        formulation = _parse_formulation(d.pop("formulation", UNSET))

        def _parse_kkt_solver(data: object) -> KktSolver | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                kkt_solver_type_0 = KktSolver(data)

                return kkt_solver_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(KktSolver | None | Unset, data)

        kkt_solver = _parse_kkt_solver(d.pop("kkt_solver", UNSET))

        def _parse_lp_max_iter(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        lp_max_iter = _parse_lp_max_iter(d.pop("lp_max_iter", UNSET))

        def _parse_lp_sources(data: object) -> LpSources | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                lp_sources_type_0 = LpSources(data)

                return lp_sources_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(LpSources | None | Unset, data)

        lp_sources = _parse_lp_sources(d.pop("lp_sources", UNSET))

        def _parse_lp_tolerance(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        lp_tolerance = _parse_lp_tolerance(d.pop("lp_tolerance", UNSET))

        def _parse_max_lp_size(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        max_lp_size = _parse_max_lp_size(d.pop("max_lp_size", UNSET))

        def _parse_max_swaps(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        max_swaps = _parse_max_swaps(d.pop("max_swaps", UNSET))

        def _parse_mip_rel_gap(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        mip_rel_gap = _parse_mip_rel_gap(d.pop("mip_rel_gap", UNSET))

        def _parse_objective(data: object) -> None | Objective | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                objective_type_0 = Objective(data)

                return objective_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | Objective | Unset, data)

        objective = _parse_objective(d.pop("objective", UNSET))

        def _parse_reading(data: object) -> None | Reading | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                reading_type_0 = Reading(data)

                return reading_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | Reading | Unset, data)

        reading = _parse_reading(d.pop("reading", UNSET))

        def _parse_rounding(data: object) -> None | Rounding | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                rounding_type_0 = Rounding(data)

                return rounding_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | Rounding | Unset, data)

        rounding = _parse_rounding(d.pop("rounding", UNSET))

        def _parse_score_method(data: object) -> None | ScoreMethod | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                score_method_type_0 = ScoreMethod(data)

                return score_method_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | ScoreMethod | Unset, data)

        score_method = _parse_score_method(d.pop("score_method", UNSET))

        def _parse_score_samples(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        score_samples = _parse_score_samples(d.pop("score_samples", UNSET))

        def _parse_seed(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        seed = _parse_seed(d.pop("seed", UNSET))

        def _parse_strict(data: object) -> bool | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(bool | None | Unset, data)

        strict = _parse_strict(d.pop("strict", UNSET))

        def _parse_time_limit(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        time_limit = _parse_time_limit(d.pop("time_limit", UNSET))

        def _parse_tree(data: object) -> bool | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(bool | None | Unset, data)

        tree = _parse_tree(d.pop("tree", UNSET))

        options = cls(
            aggregated=aggregated,
            budget_rule=budget_rule,
            candidate_order=candidate_order,
            central_node_rule=central_node_rule,
            formulation=formulation,
            kkt_solver=kkt_solver,
            lp_max_iter=lp_max_iter,
            lp_sources=lp_sources,
            lp_tolerance=lp_tolerance,
            max_lp_size=max_lp_size,
            max_swaps=max_swaps,
            mip_rel_gap=mip_rel_gap,
            objective=objective,
            reading=reading,
            rounding=rounding,
            score_method=score_method,
            score_samples=score_samples,
            seed=seed,
            strict=strict,
            time_limit=time_limit,
            tree=tree,
        )

        return options
