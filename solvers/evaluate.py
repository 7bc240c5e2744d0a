"""Score a decision somebody else proposes: the same bookkeeping :func:`decide` does.

A caller (a simulator, a study, a person) proposes E_d and E_f; :func:`evaluate` scores the
links with the same options as :func:`~solvers.decide.decide` and reports costs,
connectivity, diameters, the central node it would elect and which constraints hold.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .decide import COMMON_OPTIONS, check_options, resolve_options, scored_context
from .decision import graph_cost
from .errors import InvalidProblemError, UnknownOptionError
from .graph import UNREACHABLE, central_node, eccentricities, hop_distances
from .parameters import budget_slack
from .problem import Link, Node, Problem

__all__ = ["Evaluation", "evaluate"]

# The options that change an evaluation: the scoring ones and the central node rule.
_OPTIONS = ("reading", "score_method", "score_samples", "seed", "central_node_rule")


@dataclass(frozen=True)
class Evaluation:
    """What a proposed decision (E_d, E_f) does to the graph.

    Attributes
    ----------
    cost_before, cost_after_deletion, cost_after : float
        Estimated total cost of ``E``, ``E - E_d`` and ``(E - E_d) + E_f``; ``inf`` for a
        disconnected graph (whose cost is infinite, as in the paper's cost model).
    connected_after_deletion, connected_after : bool
        Connectivity of ``E - E_d`` and of ``(E - E_d) + E_f``.
    diameter_before, diameter_after_deletion, diameter_after : int or None
        Hop diameters of the three graphs (None for a disconnected graph).
    central_node, fallback_central_node : node
        Central node of ``(E - E_d) + E_f`` and of ``E - E_d`` (the current one when the
        rule is ``"fixed"``); the current one for a disconnected graph.
    budget_met, diameter_met : bool
        ``cost_after_deletion <= budget - budget_margin``; ``diameter_after_deletion <=
        diameter_bound`` (False when disconnected).
    feasible : bool
        Connected, within the diameter bound and the budget after deletion.
    violations : tuple of str
        Why the decision is not feasible (empty when it is).
    """

    cost_before: float
    cost_after_deletion: float
    cost_after: float
    connected_after_deletion: bool
    connected_after: bool
    diameter_before: int | None
    diameter_after_deletion: int | None
    diameter_after: int | None
    central_node: Node
    fallback_central_node: Node
    budget_met: bool
    diameter_met: bool
    feasible: bool
    violations: tuple[str, ...]


def evaluate(
    problem: Problem,
    deleted_links: Sequence[Link],
    added_links: Sequence[Link] = (),
    method: str | None = None,
    **options: Any,
) -> Evaluation:
    """Evaluate the decision that deletes ``deleted_links`` and adds ``added_links``.

    Parameters
    ----------
    problem : Problem
        The decision period's input (validated here).
    deleted_links : sequence of links
        E_d: base links, each once, in either orientation.
    added_links : sequence of links, default ()
        E_f: candidate links (not base links), each once.
    method : str, optional
        A registered method whose options ``options`` may carry (say a decision's
        ``method`` and ``options``, to score its proposal as it was scored): they are
        checked as :func:`~solvers.decide.decide` checks them, and the five below are used.
    **options
        ``reading``, ``score_method``, ``score_samples``, ``seed`` and ``central_node_rule``,
        as for :func:`~solvers.decide.decide`.

    Raises
    ------
    InvalidProblemError
        For a bad problem, or a proposed link that is unknown, repeated, or of the wrong kind.
    UnknownOptionError
        For an option other than the five above (or than ``method``'s), or a bad value.
    UnknownMethodError
        For a ``method`` that is not registered.

    Examples
    --------
    >>> from solvers.examples import example_problem
    >>> pb = example_problem()
    >>> ev = evaluate(pb, [], [])
    >>> ev.cost_after_deletion == ev.cost_before, ev.connected_after_deletion
    (True, True)
    >>> evaluate(pb, [pb.links[0], pb.links[0]])
    Traceback (most recent call last):
    ...
    solvers.errors.InvalidProblemError: deleted_links[1]: repeats a link
    >>> from solvers import decide
    >>> d = decide(pb, "milp", time_limit=5)
    >>> ev = evaluate(pb, d.deleted_links, d.added_links, method=d.method, **d.options)
    >>> ev.feasible, abs(ev.cost_after_deletion - d.cost_after_deletion) < 1e-12
    (True, True)
    """
    if "validate" in options:  # a method option, but evaluate has no unvalidated path
        raise UnknownOptionError("evaluate", "validate", "evaluate always validates the problem")
    if method is not None:
        chosen = resolve_options(method, options)
        options = {name: chosen[name] for name in _OPTIONS}
    opts = _options(options)
    if not isinstance(problem, Problem):
        raise InvalidProblemError(
            "problem", f"must be a solvers.Problem, got {type(problem).__name__}"
        )
    problem.validate()
    idx = problem.indexed()
    deleted = _select(problem, deleted_links, idx.links, "deleted_links", "a base link")
    added = _select(
        problem, added_links, idx.candidate_links, "added_links", "a candidate link", idx.links
    )
    ctx = scored_context(problem, opts)
    par, n = idx.parameters, idx.n
    cost = ctx.link_cost
    kept = idx.links[~deleted]
    after = np.concatenate([kept, idx.candidate_links[added]])
    d_before = _diameter(eccentricities(hop_distances(n, idx.links)))
    ecc_kept = eccentricities(hop_distances(n, kept))
    ecc_after = eccentricities(hop_distances(n, after))
    d_kept, d_after = _diameter(ecc_kept), _diameter(ecc_after)
    current = idx.central_node
    if opts["central_node_rule"] == "fixed":
        new_central = fallback = current
    else:
        fallback = central_node(ecc_kept, current) if d_kept is not None else current
        new_central = central_node(ecc_after, current) if d_after is not None else current
    # exactly rounded sums (fsum): deleting links never raises a cost, even by one ulp
    cost_kept = graph_cost(math.fsum(cost[~deleted]), d_kept is not None)
    added_cost = ctx.candidate_scores.estimated_cost[added]
    cost_after = math.fsum(np.concatenate([cost[~deleted], added_cost]))
    limit = par.budget - par.budget_margin
    budget_met = math.isfinite(cost_kept) and cost_kept <= limit + budget_slack(cost)
    diameter_met = d_kept is not None and d_kept <= par.diameter_bound
    violations = []
    if d_kept is None:
        violations.append("the graph after deletion is disconnected (its cost is infinite)")
    elif not diameter_met:
        violations.append(
            f"the graph after deletion has diameter {d_kept} > diameter_bound {par.diameter_bound}"
        )
    if not budget_met and d_kept is not None:
        violations.append(
            f"the estimated cost after deletion {cost_kept:.6g} exceeds budget - "
            f"budget_margin ({limit:.6g})"
        )
    return Evaluation(
        cost_before=math.fsum(cost),
        cost_after_deletion=cost_kept,
        cost_after=graph_cost(cost_after, d_after is not None),
        connected_after_deletion=d_kept is not None,
        connected_after=d_after is not None,
        diameter_before=d_before,
        diameter_after_deletion=d_kept,
        diameter_after=d_after,
        central_node=problem.nodes[new_central],
        fallback_central_node=problem.nodes[fallback],
        budget_met=budget_met,
        diameter_met=diameter_met,
        feasible=not violations,
        violations=tuple(violations),
    )


def _options(given: Mapping[str, Any]) -> dict[str, Any]:
    return check_options("evaluate", {name: COMMON_OPTIONS[name] for name in _OPTIONS}, given)


def _select(
    problem: Problem,
    proposed: Sequence[Link],
    rows: NDArray[np.int64],
    field: str,
    kind: str,
    base: NDArray[np.int64] | None = None,
) -> NDArray[np.bool_]:
    """A mask over ``rows`` (sorted index pairs) of the proposed links; errors name the item.

    ``base`` (for additions): the base links, so that proposing one says why it cannot be added.
    """
    index, n = problem.index_of, len(problem.nodes)
    keys = {int(i) * n + int(j): k for k, (i, j) in enumerate(rows)}
    base_keys = set() if base is None else {int(i) * n + int(j) for i, j in base}
    mask = np.zeros(len(rows), dtype=bool)
    if isinstance(proposed, str | bytes) or not isinstance(proposed, Sequence | np.ndarray):
        raise InvalidProblemError(field, f"must be a sequence of links, got {proposed!r}")
    for k, link in enumerate(proposed):
        where = f"{field}[{k}]"
        if isinstance(link, np.ndarray) and link.ndim == 1:  # a row of an (m, 2) array
            link = link.tolist()
        if not isinstance(link, Sequence) or isinstance(link, str) or len(link) != 2:
            raise InvalidProblemError(where, "a link is a pair of nodes [u, v]")
        ends = []
        for end in link:
            try:
                ends.append(index[end])
            except (KeyError, TypeError):
                raise InvalidProblemError(where, f"unknown node {end!r}") from None
        i, j = min(ends), max(ends)
        row = keys.get(i * n + j)
        if row is None:
            why = f"({link[0]!r}, {link[1]!r}) is not {kind}"
            if i * n + j in base_keys:
                why += " but a base link: it is in the graph already (a candidate equal to a"
                why += " base link is ignored)"
            raise InvalidProblemError(where, why)
        if mask[row]:
            raise InvalidProblemError(where, "repeats a link")
        mask[row] = True
    return mask


def _diameter(ecc: NDArray[np.integer]) -> int | None:
    if len(ecc) == 0:
        return 0
    d = int(ecc.max())
    return None if d >= UNREACHABLE else d
