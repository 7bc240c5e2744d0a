"""The decision problem the central node solves: its graph, regions and thresholds.

A :class:`Problem` holds what Algorithm 1 takes as input: the nodes, the base links E, the
candidate links (pairs of the communication graph the central node believes to be within
reach), the current central node, one position region per node, and the
:class:`Parameters`. Node labels may be any hashable values (robot ids); internally every
method works on indices ``0..n-1`` through :meth:`Problem.indexed`.

Validation is separate from solving: :meth:`Problem.validate` raises
:class:`~solvers.errors.InvalidProblemError` naming the offending field.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import InvalidProblemError
from .geometry import PackedRegions, Region, pack_regions
from .graph import bridges, is_connected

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

#: Largest coordinate, radius or communication radius: squared distances stay finite.
MAX_LENGTH = 1e150

#: Largest link cost ``c_max R (1 - rho_m)``: a sum over any graph's links stays finite.
MAX_LINK_COST = 1e150


def budget_slack(link_cost: NDArray[np.float64]) -> float:
    """How far a total may exceed ``budget - budget_margin`` and still fit: rounding only.

    ``1e-9`` of the largest link cost: relative to the costs' scale (an absolute ``1e-9``
    let a graph costing 8e-10 fit a budget of 0 when ``c_max`` was 1e-9, and refused a
    budget met exactly up to the last bit of a float sum).

    >>> budget_slack(np.array([0.0, 0.5, 0.25]))
    5e-10
    """
    return 1e-9 * float(np.max(link_cost, initial=0.0))


Node = Hashable
Link = tuple[Node, Node]


@dataclass(frozen=True)
class Parameters:
    """Thresholds of the decision (the paper's symbols in brackets).

    Parameters
    ----------
    communication_radius : float
        Communication radius [R], > 0.
    rho_m : float
        Fraction of R above which a link costs [rho_m], in (0, 1).
    c_max : float
        Cost slope of a stretched link [c_max], > 0.
    alpha : float
        Threshold of the risk score P>(alpha) [alpha], in (0, 1); reported per base link by
        :func:`solvers.score_links` (and ``POST /v1/scores``), used by no method.
    p : float
        A candidate link is added when its confidence score is at least ``1 - p`` [p], in [0, 1].
    diameter_bound : int
        Largest admissible hop diameter of the graph after deletion [tau_D], >= 1.
    cost_threshold : float
        Only links whose estimated cost is at least this are deletion candidates [c_bar], >= 0.
    budget_margin : float
        Safety margin subtracted from the budget [delta], >= 0.
    budget : float
        Total cost budget [C], >= 0 (``inf`` for none).
    """

    communication_radius: float = 1.0
    rho_m: float = 0.6
    c_max: float = 1.0
    alpha: float = 0.8
    p: float = 0.1
    diameter_bound: int = 8
    cost_threshold: float = 0.0
    budget_margin: float = 0.0
    budget: float = math.inf

    def __post_init__(self) -> None:
        for f in fields(self):  # numpy scalars (np.int64(3), np.float64(0.5)) as Python numbers
            value = getattr(self, f.name)
            if isinstance(value, np.generic) and isinstance(value.item(), int | float):
                object.__setattr__(self, f.name, value.item())
        bound: Any = self.diameter_bound
        if isinstance(bound, float) and bound.is_integer():  # 3.0 is the hop count 3
            object.__setattr__(self, "diameter_bound", int(bound))

    def validate(self) -> None:
        """Raise :class:`InvalidProblemError` for a parameter out of its range."""
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InvalidProblemError(f"parameters.{f.name}", "must be a number")
            if isinstance(value, int):  # exact (math.isnan overflows past 1e308)
                if f.name != "diameter_bound" and abs(value) > sys.float_info.max:
                    raise InvalidProblemError(f"parameters.{f.name}", "must be a finite number")
                continue
            if math.isnan(value) or (math.isinf(value) and f.name != "budget"):
                raise InvalidProblemError(f"parameters.{f.name}", "must be a finite number")
        _check_range(
            "communication_radius",
            self.communication_radius,
            low=0.0,
            high=MAX_LENGTH,
            open_low=True,
        )
        _check_range("rho_m", self.rho_m, low=0.0, high=1.0, open_low=True, open_high=True)
        _check_range("c_max", self.c_max, low=0.0, open_low=True)
        _check_range("alpha", self.alpha, low=0.0, high=1.0, open_low=True, open_high=True)
        _check_range("p", self.p, low=0.0, high=1.0)
        if int(self.diameter_bound) != self.diameter_bound or self.diameter_bound < 1:
            raise InvalidProblemError("parameters.diameter_bound", "must be an integer >= 1")
        _check_range("cost_threshold", self.cost_threshold, low=0.0)
        _check_range("budget_margin", self.budget_margin, low=0.0)
        _check_range("budget", self.budget, low=0.0)
        largest = self.max_link_cost
        if not (sys.float_info.min <= largest <= MAX_LINK_COST):
            raise InvalidProblemError(
                "parameters.c_max",
                f"c_max * communication_radius * (1 - rho_m), the largest link cost, must be a"
                f" positive number at most {MAX_LINK_COST:g}; it is {largest!r} (c_max"
                f" {self.c_max!r},"
                f" communication_radius {self.communication_radius!r}, rho_m {self.rho_m!r})",
            )

    @property
    def max_link_cost(self) -> float:
        """``c_max R (1 - rho_m)``: the estimated cost of a link certain to be stretched.

        Every estimated cost lies in ``[0, max_link_cost]``; the exact methods solve on costs
        in this unit (their solvers' tolerances are absolute).

        >>> Parameters(communication_radius=2.0, rho_m=0.5, c_max=3.0).max_link_cost
        3.0
        """
        return self.c_max * self.communication_radius * (1.0 - self.rho_m)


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


def _check_range(
    name: str,
    value: float,
    low: float | None = None,
    high: float | None = None,
    open_low: bool = False,
    open_high: bool = False,
) -> None:
    bad_low = low is not None and (value <= low if open_low else value < low)
    bad_high = high is not None and (value >= high if open_high else value > high)
    if bad_low or bad_high:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        interval = (
            f"{'(' if open_low else '['}{lo}, {hi}{')' if open_high or high is None else ']'}"
        )
        raise InvalidProblemError(f"parameters.{name}", f"must lie in {interval}, got {value!r}")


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
