"""Every link's scores, as :func:`~solvers.decide.decide` sees them: :func:`score_links`.

A decision rests on per-link numbers the :class:`~solvers.decision.Decision` does not carry:
the risk score ``P>(alpha)`` of each base link, the stretch probability ``P>(rho_m)`` that
prices it, the confidence score ``P<(rho_m)`` that admits a candidate, and the estimated cost
``c_max R (1 - rho_m) P>(rho_m)``. :func:`score_links` reports them, computed by the very call
``decide`` makes (:func:`~solvers.decide.scored_context`), so that a decision can be checked
against them: the greedy deletes only links whose estimated cost reaches ``cost_threshold``
and adds exactly the candidates whose confidence score is at least ``1 - p``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .decide import COMMON_OPTIONS, check_options, scored_context
from .errors import InvalidProblemError
from .problem import Link, Problem

__all__ = ["SCORE_OPTIONS", "LinkScoreTable", "score_links"]

#: The options that change a link's scores (the common scoring options of every method).
SCORE_OPTIONS = ("reading", "score_method", "score_samples", "seed")

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class LinkScoreTable:
    """Per-link scores of one problem; arrays are read-only, aligned with their links.

    Attributes
    ----------
    links : tuple of links
        The base links E, in the problem's order and orientation.
    risk_score : float array (m,)
        The paper's risk score ``P>(alpha)``: the share of the distance set in
        ``(alpha R, R]`` over its share in ``[0, R]`` (1 when no distance ``<= R`` is
        possible). Reported only; no method uses it.
    stretch_probability : float array (m,)
        ``P>(rho_m)``, the same share above ``rho_m R``: the probability-like weight of the
        estimated cost.
    confidence_score : float array (m,)
        ``P<(rho_m)``: the share of the distance set below ``rho_m R``.
    estimated_cost : float array (m,)
        ``c_max R (1 - rho_m) P>(rho_m)``, the cost every method minimises or tests.
    candidate_links : tuple of links
        The candidate links, in the problem's order and orientation, without those equal to
        a base link (the core ignores them: they are in the graph already).
    candidate_confidence_score, candidate_stretch_probability, candidate_estimated_cost : \
float arrays (q,)
        The same scores of the candidates; the greedy adds those whose confidence score is
        at least ``1 - p``.
    alpha, rho_m : float
        The thresholds the scores were computed at (the problem's parameters).
    options : mapping
        The scoring options used, defaults filled in.
    """

    links: tuple[Link, ...]
    risk_score: FloatArray
    stretch_probability: FloatArray
    confidence_score: FloatArray
    estimated_cost: FloatArray
    candidate_links: tuple[Link, ...]
    candidate_confidence_score: FloatArray
    candidate_stretch_probability: FloatArray
    candidate_estimated_cost: FloatArray
    alpha: float
    rho_m: float
    options: Mapping[str, Any]


def score_links(problem: Problem, **options: Any) -> LinkScoreTable:
    """Risk score, stretch probability, confidence score and estimated cost of every link.

    Parameters
    ----------
    problem : Problem
        The decision period's input (validated here).
    **options
        ``reading``, ``score_method``, ``score_samples`` and ``seed``, as for
        :func:`~solvers.decide.decide`; the same options give the numbers ``decide`` uses.

    Returns
    -------
    LinkScoreTable
        Scores of the base links and of the candidate links, and the thresholds and
        options used.

    Raises
    ------
    InvalidProblemError
        For a bad problem (the field named).
    UnknownOptionError
        For an option other than the four above, a bad value, or a combination the
        scores do not take (``reading="interval"`` with ``score_method="montecarlo"``).

    Examples
    --------
    >>> from solvers import Parameters, Problem, Region
    >>> pb = Problem(nodes=["a", "b"], links=[("a", "b")], candidate_links=[],
    ...              central_node="a",
    ...              regions=[Region.ball([0, 0, 0], 0.25), Region.ball([0.8, 0, 0], 0.25)],
    ...              parameters=Parameters(rho_m=0.5, alpha=0.8))
    >>> table = score_links(pb)
    >>> table.links, round(float(table.risk_score[0]), 3)
    ((('a', 'b'),), 0.508)
    >>> round(float(table.confidence_score[0]), 3), table.options["reading"]
    (0.015, 'uniform')
    """
    specs = {name: COMMON_OPTIONS[name] for name in SCORE_OPTIONS}
    opts = check_options("score_links", specs, options)
    if not isinstance(problem, Problem):
        raise InvalidProblemError(
            "problem", f"must be a solvers.Problem, got {type(problem).__name__}"
        )
    problem.validate()
    ctx = scored_context(problem, opts)
    idx = ctx.problem
    base, cand = ctx.link_scores, ctx.candidate_scores
    par = idx.parameters
    return LinkScoreTable(
        links=tuple(problem.link_labels(idx.links, problem.links)),
        risk_score=_frozen(base.risk_score_alpha),
        stretch_probability=_frozen(base.risk_score),
        confidence_score=_frozen(base.confidence_score),
        estimated_cost=_frozen(base.estimated_cost),
        candidate_links=tuple(problem.link_labels(idx.candidate_links, problem.candidate_links)),
        candidate_confidence_score=_frozen(cand.confidence_score),
        candidate_stretch_probability=_frozen(cand.risk_score),
        candidate_estimated_cost=_frozen(cand.estimated_cost),
        alpha=float(par.alpha),
        rho_m=float(par.rho_m),
        options={name: opts[name] for name in SCORE_OPTIONS},
    )


def _frozen(values: FloatArray) -> FloatArray:
    """A read-only float copy: a report must not be changed behind its links' backs."""
    out = np.array(values, dtype=np.float64)
    out.flags.writeable = False
    return out
