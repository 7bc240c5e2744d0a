"""topoctl's decision core: the paper's model, exact scores, Algorithm 1 and baselines.

The one entry point is :func:`decide`; every method returns a :class:`Decision`.
:func:`evaluate` scores a proposed decision, and :func:`score_links` reports the per-link
scores (risk, stretch, confidence, estimated cost) a decision is made from.
"""

from .decide import COMMON_OPTIONS, METHODS, decide, method_options, register_method
from .decision import Decision, Limit, Status, Timings
from .errors import InvalidProblemError, TopoctlError, UnknownMethodError, UnknownOptionError
from .evaluate import Evaluation, evaluate
from .geometry import Region
from .link_report import LinkScoreTable, score_links
from .problem import Link, Node, Parameters, Problem

__all__ = [
    "COMMON_OPTIONS",
    "METHODS",
    "Decision",
    "Evaluation",
    "InvalidProblemError",
    "Limit",
    "Link",
    "LinkScoreTable",
    "Node",
    "Parameters",
    "Problem",
    "Region",
    "Status",
    "Timings",
    "TopoctlError",
    "UnknownMethodError",
    "UnknownOptionError",
    "decide",
    "evaluate",
    "method_options",
    "register_method",
    "score_links",
]
