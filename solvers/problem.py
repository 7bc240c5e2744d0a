"""The decision problem the central node solves: its graph, regions and thresholds.

A :class:`Problem` holds what Algorithm 1 takes as input: the nodes, the base links E, the
candidate links (pairs of the communication graph the central node believes to be within
reach), the current central node, one position region per node, and the
:class:`~solvers.parameters.Parameters` (re-exported here). Node labels may be any hashable
values (robot ids); internally every method works on indices ``0..n-1`` through
:meth:`Problem.indexed`.

Validation is separate from solving: :meth:`Problem.validate` raises
:class:`~solvers.errors.InvalidProblemError` naming the offending field.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import InvalidProblemError
from .geometry import PackedRegions, Region, pack_regions
from .graph import bridges, is_connected
from .parameters import MAX_LENGTH, MAX_LINK_COST, Parameters, budget_slack

__all__ = [
    "MAX_LENGTH",
    "MAX_LINK_COST",
    "IndexedProblem",
    "Link",
    "Node",
    "Parameters",
    "Problem",
    "budget_slack",
]


Node = Hashable
Link = tuple[Node, Node]


def _as_link_tuples(name: str, links: Any) -> tuple[tuple[Any, ...], ...]:
    """``links`` as a tuple of pairs; anything else is an error naming the entry."""
    try:
        items = list(links)
    except TypeError:
        raise InvalidProblemError(
            name, f"must be a sequence of node pairs, got {links!r}"
        ) from None
    out = []
    for k, e in enumerate(items):
        if isinstance(e, str | bytes) or not isinstance(e, Sequence | np.ndarray):
            raise InvalidProblemError(f"{name}[{k}]", f"must be a pair of nodes, got {e!r}")
        out.append(tuple(e))
    return tuple(out)


@dataclass(frozen=True)
class IndexedProblem:
    """A :class:`Problem` translated to node indices ``0..n-1`` and dense arrays."""

    n: int
    links: NDArray[np.int64]  # (m, 2), each row sorted (i < j)
    candidate_links: NDArray[np.int64]  # (q, 2), sorted rows, disjoint from links
    central_node: int
    regions: PackedRegions
    parameters: Parameters


@dataclass(frozen=True, eq=False)
class Problem:
    """One decision period's input (see the module docstring).

    Examples
    --------
    >>> from solvers.geometry import Region
    >>> regions = [Region.ball([0.0, 0.0, 0.0], 0.05), Region.ball([0.7, 0.0, 0.0], 0.05),
    ...            Region.ball([1.4, 0.0, 0.0], 0.05)]
    >>> pb = Problem(nodes=[0, 1, 2], links=[(0, 1), (1, 2)], candidate_links=[],
    ...              central_node=1, regions=regions)
    >>> pb.validate()
    >>> pb.indexed().links.tolist()
    [[0, 1], [1, 2]]
    """

    nodes: Sequence[Node]
    links: Sequence[Link]
    candidate_links: Sequence[Link]
    central_node: Node
    regions: Sequence[Region]
    parameters: Parameters = field(default_factory=Parameters)

    def __post_init__(self) -> None:
        regions: Any = self.regions
        if isinstance(regions, Mapping):  # also accept {node: region}
            by_node = regions
            try:
                regions = [by_node[v] for v in self.nodes]
            except KeyError as exc:
                raise InvalidProblemError("regions", f"no region for node {exc.args[0]!r}") from exc
        object.__setattr__(self, "nodes", tuple(self.nodes))
        for name in ("links", "candidate_links"):
            object.__setattr__(self, name, _as_link_tuples(name, getattr(self, name)))
        object.__setattr__(self, "regions", tuple(regions))

    @cached_property
    def index_of(self) -> dict[Node, int]:
        """Map from node label to index."""
        return {v: i for i, v in enumerate(self.nodes)}

    def validate(self) -> None:
        """Check the whole problem; raise :class:`InvalidProblemError` on the first defect.

        Checks: parameters in range, unique nodes, one valid non-empty region per node in a
        common dimension, links between known distinct nodes without duplicates, candidate
        links likewise, a known central node, and a connected base graph.
        """
        if not isinstance(self.parameters, Parameters):
            raise InvalidProblemError(
                "parameters", f"must be a Parameters, got {type(self.parameters).__name__}"
            )
        self.parameters.validate()
        if len(self.nodes) == 0:
            raise InvalidProblemError("nodes", "at least one node is required")
        for k, v in enumerate(self.nodes):
            if not isinstance(v, Hashable):
                raise InvalidProblemError(
                    f"nodes[{k}]", f"a node label must be hashable, got {v!r}"
                )
        if len(self.index_of) != len(self.nodes):
            seen: set[Node] = set()
            for k, v in enumerate(self.nodes):
                if v in seen:
                    raise InvalidProblemError(f"nodes[{k}]", f"duplicate node {v!r}")
                seen.add(v)
        if len(self.regions) != len(self.nodes):
            raise InvalidProblemError(
                "regions",
                f"expected one region per node ({len(self.nodes)}), got {len(self.regions)}",
            )
        self._check_region_shapes()
        if not isinstance(self.central_node, Hashable) or self.central_node not in self.index_of:
            raise InvalidProblemError("central_node", f"unknown node {self.central_node!r}")
        idx = self.indexed()  # raises for unknown nodes, self-loops and duplicate links
        self._check_region_values(idx.regions)
        if not is_connected(idx.n, idx.links):
            raise InvalidProblemError("links", "the base graph is not connected")

    def _check_region_shapes(self) -> None:
        """Every region well formed, all in one dimension."""
        regions = self.regions
        for k, reg in enumerate(regions):
            if not isinstance(reg, Region):
                raise InvalidProblemError(
                    f"regions[{k}]", f"must be a Region, got {type(reg).__name__}"
                )
        dim = regions[0].dim
        for k, reg in enumerate(regions):
            c, r = reg.centres, reg.radii
            if c.ndim != 2 or r.ndim != 1 or r.shape[0] != c.shape[0] or r.shape[0] == 0:
                reg.validate(f"regions[{k}]")  # raises, naming the shape defect
            if reg.dim != dim:
                reg.validate(f"regions[{k}]")
                raise InvalidProblemError(
                    f"regions[{k}]", f"dimension {reg.dim} differs from regions[0] ({dim})"
                )
        if dim not in (2, 3):
            raise InvalidProblemError(
                "regions[0].centres", f"regions must be planar or 3-D, got dimension {dim}"
            )

    def _check_region_values(self, packed: PackedRegions) -> None:
        """Finite centres and radii >= 0 (vectorised); non-empty multi-ball regions."""
        regions = self.regions
        bad = ~np.isfinite(packed.centres).all(axis=(1, 2))
        bad |= ~np.isfinite(packed.radii).all(axis=1) | (packed.radii < 0).any(axis=1)
        with np.errstate(invalid="ignore"):
            huge = (np.abs(packed.centres) > MAX_LENGTH).any(axis=(1, 2))
            huge |= (packed.radii > MAX_LENGTH).any(axis=1)
        for k in np.flatnonzero(huge & ~bad)[:1]:
            raise InvalidProblemError(
                f"regions[{int(k)}]",
                f"coordinates and radii must not exceed {MAX_LENGTH:g} in magnitude"
                " (squared distances would overflow)",
            )
        # The per-region check names the defect; non-emptiness matters for several balls only.
        for k in np.flatnonzero(bad | (packed.n_balls > 1)):
            regions[int(k)].validate(f"regions[{int(k)}]")
        # Scores are computed in units of R about the centroid (solvers.scores): the spread
        # of the team in those units must square without overflow too.
        reach = float(self.parameters.communication_radius)
        origin = packed.centres.reshape(-1, packed.dim).mean(axis=0)
        spread = max(float(np.abs(packed.centres - origin).max()), float(packed.radii.max()))
        if spread / reach > MAX_LENGTH:
            raise InvalidProblemError(
                "parameters.communication_radius",
                f"{reach:g} is too small for the regions: positions about their centroid and"
                f" radii reach {spread:g}, more than {MAX_LENGTH:g} times it (scores are"
                " computed in units of it, and squared distances would overflow)",
            )

    def indexed(self) -> IndexedProblem:
        """The problem on node indices (computed once); call :meth:`validate` first."""
        return self._indexed

    @cached_property
    def _indexed(self) -> IndexedProblem:
        index = self.index_of
        links = _link_array("links", self.links, index)
        # A candidate that is already a base link is not an error: it is simply no candidate.
        cands = _link_array("candidate_links", self.candidate_links, index)
        if len(cands) and len(links):
            base_keys = links[:, 0] * len(self.nodes) + links[:, 1]
            cand_keys = cands[:, 0] * len(self.nodes) + cands[:, 1]
            cands = cands[~np.isin(cand_keys, base_keys)]
        return IndexedProblem(
            n=len(self.nodes),
            links=links,
            candidate_links=cands,
            central_node=index.get(self.central_node, -1),
            regions=pack_regions(list(self.regions)),
            parameters=self.parameters,
        )

    def link_labels(
        self, rows: NDArray[np.int64], oriented_as: Sequence[Link] | None = None
    ) -> list[Link]:
        """Translate index links (k, 2) back to label pairs.

        With ``oriented_as`` (e.g. ``self.links``), each pair is written the way that list
        writes it, so that callers can match the answer against their own tuples.
        """
        nodes = self.nodes
        pairs = [(nodes[int(i)], nodes[int(j)]) for i, j in rows]
        if oriented_as is None:
            return pairs
        flipped = {(b, a) for a, b in oriented_as}
        return [(b, a) if (a, b) in flipped else (a, b) for a, b in pairs]

    def bridge_links(self) -> list[Link]:
        """The base links whose deletion would disconnect the graph."""
        idx = self.indexed()
        return self.link_labels(idx.links[bridges(idx.n, idx.links)])


def _link_array(name: str, links: Sequence[Link], index: Mapping[Node, int]) -> NDArray[np.int64]:
    """Links as sorted index rows; unknown nodes, self-loops and duplicates raise."""
    if not links:
        return np.zeros((0, 2), dtype=np.int64)
    try:
        arr = np.array([(index[u], index[v]) for u, v in links], dtype=np.int64)
    except (KeyError, TypeError, ValueError):
        for k, link in enumerate(links):
            if len(link) != 2:
                raise InvalidProblemError(
                    f"{name}[{k}]", "a link joins exactly two nodes"
                ) from None
            for end in link:
                if not isinstance(end, Hashable) or end not in index:
                    raise InvalidProblemError(f"{name}[{k}]", f"unknown node {end!r}") from None
        raise
    arr.sort(axis=1)
    loops = np.flatnonzero(arr[:, 0] == arr[:, 1])
    if loops.size:
        k = int(loops[0])
        raise InvalidProblemError(f"{name}[{k}]", f"self-loop at node {links[k][0]!r}")
    keys = arr[:, 0] * len(index) + arr[:, 1]
    _, first = np.unique(keys, return_index=True)
    if first.size != keys.size:
        k = int(np.setdiff1d(np.arange(keys.size), first)[0])
        u, v = links[k]
        raise InvalidProblemError(f"{name}[{k}]", f"duplicate link ({u!r}, {v!r})")
    return arr
