from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Self, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.decision_details_centre import DecisionDetailsCentre
from ..types import UNSET, Unset

T = TypeVar("T", bound="DecisionDetails")


@_attrs_define
class DecisionDetails:
    """What the method reports of its own work (nodes as labels): milp its formulation, rounds and cuts, presolve ('mst'
    when no model was built), and per formulation lp_rounds, mip_rounds, diameter_cuts, directed_cuts (covering),
    aggregated, strict, sources (layered), variables, depth, centre (center); relaxation its lp_bound, mst_bound,
    sources, source_mode, rounds, rounding_threshold and deletion_order; mst_diameter its swaps; empty for the others
    and when no solver result came back.

        Attributes:
            aggregated (bool | Unset): milp layered: aggregated linking rows.
            centre (DecisionDetailsCentre | Unset): milp center: a central node or link.
            cuts (int | Unset): milp: rows generated (diameter and directed cuts).
            deletion_order (None | str | Unset): relaxation: the pruning order of that rounding ('cost', 'lp_weighted_cost',
                'lp_value'); null when the answer came from the spanning tree or the base graph.
            depth (int | Unset): milp center: the tree's depth from its centre.
            diameter_cuts (int | Unset): milp covering: diameter (covering) rows.
            directed_cuts (int | Unset): milp covering: directed-cut rows.
            formulation (str | Unset): milp: the formulation that ran.
            groups (int | Unset): milp center_split: candidate-centre groups (one per node).
            lp_bound (float | None | Unset): relaxation: the LP's (Lagrangian) bound.
            lp_rounds (int | Unset): milp covering: LP rounds.
            lp_solved (int | Unset): milp center_split: LP bounds computed (groups, then links).
            mip_rounds (int | Unset): milp covering: MIP rounds.
            mip_solved (int | Unset): milp center_split: MIPs solved (groups or links).
            mst_bound (float | None | Unset): relaxation: the spanning-tree bound.
            presolve (str | Unset): milp: 'mst' when no model was built.
            pruned (int | Unset): milp center_split: groups and links closed by their LP bound.
            rounding_threshold (float | None | Unset): relaxation: the threshold of the rounding that made the answer.
            rounds (int | Unset): milp, relaxation: solver rounds (LP and MIP).
            source_mode (None | str | Unset): relaxation: 'all' or 'generate'.
            sources (list[int | str] | Unset): milp layered, relaxation: the BFS sources of the model (labels).
            strict (bool | Unset): milp layered: exact-layer rows.
            swaps (int | Unset): mst_diameter: swaps made.
            variables (int | Unset): milp center: the model's variables.
    """

    aggregated: bool | Unset = UNSET
    centre: DecisionDetailsCentre | Unset = UNSET
    cuts: int | Unset = UNSET
    deletion_order: None | str | Unset = UNSET
    depth: int | Unset = UNSET
    diameter_cuts: int | Unset = UNSET
    directed_cuts: int | Unset = UNSET
    formulation: str | Unset = UNSET
    groups: int | Unset = UNSET
    lp_bound: float | None | Unset = UNSET
    lp_rounds: int | Unset = UNSET
    lp_solved: int | Unset = UNSET
    mip_rounds: int | Unset = UNSET
    mip_solved: int | Unset = UNSET
    mst_bound: float | None | Unset = UNSET
    presolve: str | Unset = UNSET
    pruned: int | Unset = UNSET
    rounding_threshold: float | None | Unset = UNSET
    rounds: int | Unset = UNSET
    source_mode: None | str | Unset = UNSET
    sources: list[int | str] | Unset = UNSET
    strict: bool | Unset = UNSET
    swaps: int | Unset = UNSET
    variables: int | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        aggregated = self.aggregated

        centre: str | Unset = UNSET
        if not isinstance(self.centre, Unset):
            centre = self.centre.value

        cuts = self.cuts

        deletion_order: None | str | Unset
        if isinstance(self.deletion_order, Unset):
            deletion_order = UNSET
        else:
            deletion_order = self.deletion_order

        depth = self.depth

        diameter_cuts = self.diameter_cuts

        directed_cuts = self.directed_cuts

        formulation = self.formulation

        groups = self.groups

        lp_bound: float | None | Unset
        if isinstance(self.lp_bound, Unset):
            lp_bound = UNSET
        else:
            lp_bound = self.lp_bound

        lp_rounds = self.lp_rounds

        lp_solved = self.lp_solved

        mip_rounds = self.mip_rounds

        mip_solved = self.mip_solved

        mst_bound: float | None | Unset
        if isinstance(self.mst_bound, Unset):
            mst_bound = UNSET
        else:
            mst_bound = self.mst_bound

        presolve = self.presolve

        pruned = self.pruned

        rounding_threshold: float | None | Unset
        if isinstance(self.rounding_threshold, Unset):
            rounding_threshold = UNSET
        else:
            rounding_threshold = self.rounding_threshold

        rounds = self.rounds

        source_mode: None | str | Unset
        if isinstance(self.source_mode, Unset):
            source_mode = UNSET
        else:
            source_mode = self.source_mode

        sources: list[int | str] | Unset = UNSET
        if not isinstance(self.sources, Unset):
            sources = []
            for sources_item_data in self.sources:
                sources_item: int | str
                sources_item = sources_item_data
                sources.append(sources_item)

        strict = self.strict

        swaps = self.swaps

        variables = self.variables

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({})
        if aggregated is not UNSET:
            field_dict["aggregated"] = aggregated
        if centre is not UNSET:
            field_dict["centre"] = centre
        if cuts is not UNSET:
            field_dict["cuts"] = cuts
        if deletion_order is not UNSET:
            field_dict["deletion_order"] = deletion_order
        if depth is not UNSET:
            field_dict["depth"] = depth
        if diameter_cuts is not UNSET:
            field_dict["diameter_cuts"] = diameter_cuts
        if directed_cuts is not UNSET:
            field_dict["directed_cuts"] = directed_cuts
        if formulation is not UNSET:
            field_dict["formulation"] = formulation
        if groups is not UNSET:
            field_dict["groups"] = groups
        if lp_bound is not UNSET:
            field_dict["lp_bound"] = lp_bound
        if lp_rounds is not UNSET:
            field_dict["lp_rounds"] = lp_rounds
        if lp_solved is not UNSET:
            field_dict["lp_solved"] = lp_solved
        if mip_rounds is not UNSET:
            field_dict["mip_rounds"] = mip_rounds
        if mip_solved is not UNSET:
            field_dict["mip_solved"] = mip_solved
        if mst_bound is not UNSET:
            field_dict["mst_bound"] = mst_bound
        if presolve is not UNSET:
            field_dict["presolve"] = presolve
        if pruned is not UNSET:
            field_dict["pruned"] = pruned
        if rounding_threshold is not UNSET:
            field_dict["rounding_threshold"] = rounding_threshold
        if rounds is not UNSET:
            field_dict["rounds"] = rounds
        if source_mode is not UNSET:
            field_dict["source_mode"] = source_mode
        if sources is not UNSET:
            field_dict["sources"] = sources
        if strict is not UNSET:
            field_dict["strict"] = strict
        if swaps is not UNSET:
            field_dict["swaps"] = swaps
        if variables is not UNSET:
            field_dict["variables"] = variables

        return field_dict

    @classmethod
    def from_dict(cls, src_dict: Mapping[str, Any]) -> Self:
        d = dict(src_dict)
        aggregated = d.pop("aggregated", UNSET)

        _centre = d.pop("centre", UNSET)
        centre: DecisionDetailsCentre | Unset
        if isinstance(_centre, Unset):
            centre = UNSET
        else:
            centre = DecisionDetailsCentre(_centre)

        cuts = d.pop("cuts", UNSET)

        def _parse_deletion_order(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        deletion_order = _parse_deletion_order(d.pop("deletion_order", UNSET))

        depth = d.pop("depth", UNSET)

        diameter_cuts = d.pop("diameter_cuts", UNSET)

        directed_cuts = d.pop("directed_cuts", UNSET)

        formulation = d.pop("formulation", UNSET)

        groups = d.pop("groups", UNSET)

        def _parse_lp_bound(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        lp_bound = _parse_lp_bound(d.pop("lp_bound", UNSET))

        lp_rounds = d.pop("lp_rounds", UNSET)

        lp_solved = d.pop("lp_solved", UNSET)

        mip_rounds = d.pop("mip_rounds", UNSET)

        mip_solved = d.pop("mip_solved", UNSET)

        def _parse_mst_bound(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        mst_bound = _parse_mst_bound(d.pop("mst_bound", UNSET))

        presolve = d.pop("presolve", UNSET)

        pruned = d.pop("pruned", UNSET)

        def _parse_rounding_threshold(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        rounding_threshold = _parse_rounding_threshold(
            d.pop("rounding_threshold", UNSET)
        )

        rounds = d.pop("rounds", UNSET)

        def _parse_source_mode(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        source_mode = _parse_source_mode(d.pop("source_mode", UNSET))

        _sources = d.pop("sources", UNSET)
        sources: list[int | str] | Unset = UNSET
        if _sources is not UNSET:
            sources = []
            for sources_item_data in _sources:

                def _parse_sources_item(data: object) -> int | str:
                    return cast(int | str, data)

                sources_item = _parse_sources_item(sources_item_data)

                sources.append(sources_item)

        strict = d.pop("strict", UNSET)

        swaps = d.pop("swaps", UNSET)

        variables = d.pop("variables", UNSET)

        decision_details = cls(
            aggregated=aggregated,
            centre=centre,
            cuts=cuts,
            deletion_order=deletion_order,
            depth=depth,
            diameter_cuts=diameter_cuts,
            directed_cuts=directed_cuts,
            formulation=formulation,
            groups=groups,
            lp_bound=lp_bound,
            lp_rounds=lp_rounds,
            lp_solved=lp_solved,
            mip_rounds=mip_rounds,
            mip_solved=mip_solved,
            mst_bound=mst_bound,
            presolve=presolve,
            pruned=pruned,
            rounding_threshold=rounding_threshold,
            rounds=rounds,
            source_mode=source_mode,
            sources=sources,
            strict=strict,
            swaps=swaps,
            variables=variables,
        )

        decision_details.additional_properties = d
        return decision_details

    @property
    def additional_keys(self) -> list[str]:
        return list(self.additional_properties.keys())

    def __getitem__(self, key: str) -> Any:
        return self.additional_properties[key]

    def __setitem__(self, key: str, value: Any) -> None:
        self.additional_properties[key] = value

    def __delitem__(self, key: str) -> None:
        del self.additional_properties[key]

    def __contains__(self, key: str) -> bool:
        return key in self.additional_properties
