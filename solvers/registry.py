"""The registry of decision methods and the options every call is checked against.

:data:`METHODS` maps a method's name to its function, summary and own options;
:data:`COMMON_OPTIONS` are the scoring and bookkeeping options every method takes.
:func:`resolve_options` checks what a caller passes (names, types, ranges, how the scoring
options combine) before any work is done; :func:`~solvers.decide.decide` and
:func:`~solvers.evaluate.evaluate` go through it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from .errors import UnknownMethodError, UnknownOptionError
from .methods.base import MethodFn, MethodSpec, OptionSpec
from .methods.greedy import GREEDY_OPTIONS, greedy
from .methods.milp import MILP_OPTIONS, check_milp_options, milp
from .methods.mst import MST_DIAMETER_OPTIONS, mst, mst_diameter
from .methods.relaxation import RELAXATION_OPTIONS, relaxation
from .scores import READINGS, SCORE_METHODS

__all__ = [
    "COMMON_OPTIONS",
    "METHODS",
    "check_options",
    "check_scoring",
    "method_options",
    "register_method",
    "resolve_options",
]

COMMON_OPTIONS: dict[str, OptionSpec] = {
    "reading": OptionSpec(
        "uniform", str, "Reading of the score measure: 'uniform' or 'interval'.", READINGS
    ),
    "score_method": OptionSpec(
        "exact",
        str,
        "'exact' closed forms (balls) / smoothed QMC estimates (intersections of balls), or "
        "the paper's 'montecarlo'; reading='uniform' only (the interval reading needs no "
        "samples: closed forms for balls, certified d_min and best-found d_max for "
        "intersections).",
        SCORE_METHODS,
    ),
    "score_samples": OptionSpec(
        512,
        int,
        "Samples per region (exact, intersections) or per link (montecarlo).",
        minimum=1,
        maximum=2**20,  # memory grows as samples x links: 2**20 is ~25 MB a link
    ),
    "seed": OptionSpec(
        0, int, "Seed of every random choice; same input and seed, same answer.", minimum=0
    ),
    "central_node_rule": OptionSpec(
        "reelect",
        str,
        "'reelect' the central node after the decision (Method A) or keep it 'fixed' (Method D).",
        ("reelect", "fixed"),
    ),
    "validate": OptionSpec(True, bool, "Validate the problem before solving."),
}

#: The registry: method name -> specification. Later methods register beside these.
METHODS: dict[str, MethodSpec] = {}


def register_method(
    name: str,
    fn: MethodFn,
    summary: str,
    options: Mapping[str, OptionSpec] | None = None,
    check: Callable[[Mapping[str, Any]], None] | None = None,
) -> None:
    """Add a method to the registry under ``name`` (replacing one of the same name).

    Parameters
    ----------
    name : str
        The name :func:`decide` takes as ``method``.
    fn : callable
        ``fn(ctx: DecisionContext) -> MethodResult``: receives the scored, indexed problem
        and the resolved options, and returns which base links it deletes and which
        candidates it adds. ``decide`` checks the claimed status (a FEASIBLE or OPTIMAL
        claim that misses the diameter bound or the budget is downgraded).
    summary : str
        One line describing the method (``GET /v1/methods`` lists it).
    options : mapping of str to OptionSpec, optional
        The method's own options, beside :data:`COMMON_OPTIONS`.
    check : callable, optional
        ``check(options)`` on the resolved options: raises :class:`UnknownOptionError` for
        values that do not go together (each alone is checked by its OptionSpec).

    Examples
    --------
    >>> import numpy as np
    >>> from solvers import Problem, decide
    >>> from solvers.geometry import Region
    >>> from solvers.methods.base import MethodResult
    >>> def keep_all(ctx):
    ...     return MethodResult(deleted=np.zeros(len(ctx.problem.links), dtype=bool),
    ...                         added=np.zeros(0, dtype=np.int64))
    >>> register_method("keep_all", keep_all, "Delete nothing, add nothing.")
    >>> pb = Problem(nodes=[0, 1, 2], links=[(0, 1), (1, 2), (0, 2)], candidate_links=[],
    ...              central_node=1,
    ...              regions=[Region.ball([x, 0.0], 0.05) for x in (0.0, 0.5, 0.95)])
    >>> d = decide(pb, "keep_all")
    >>> d.method, d.status.value, d.deleted_links, d.cost_after_deletion == d.cost_before
    ('keep_all', 'FEASIBLE', (), True)
    >>> del METHODS["keep_all"]
    """
    METHODS[name] = MethodSpec(name, fn, summary, dict(options or {}), check)


register_method(
    "greedy",
    greedy,
    "Algorithm 1: greedy deletions under connectivity, diameter and budget "
    "tests, then confident additions.",
    GREEDY_OPTIONS,
)
register_method("mst", mst, "Method B: minimum spanning tree of the estimated costs.")
register_method(
    "mst_diameter",
    mst_diameter,
    "Method C: MST repaired to meet the diameter bound.",
    MST_DIAMETER_OPTIONS,
)
register_method(
    "milp",
    milp,
    "Exact MILP (HiGHS via CVXPY): least cost (or fewest deletions) meeting the diameter bound.",
    MILP_OPTIONS,
    check_milp_options,
)
register_method(
    "relaxation",
    relaxation,
    "LP relaxation of the layered model (Clarabel): a lower bound, rounded and repaired.",
    RELAXATION_OPTIONS,
)


def method_options(method: str) -> dict[str, OptionSpec]:
    """Every option ``method`` accepts (common ones first) with its specification.

    Parameters
    ----------
    method : str
        A registered method (see :data:`METHODS`).

    Returns
    -------
    dict of str to OptionSpec
        :data:`COMMON_OPTIONS`, then the method's own options.

    Raises
    ------
    UnknownMethodError
        When ``method`` is not registered.

    Examples
    --------
    >>> sorted(set(method_options("greedy")) - set(COMMON_OPTIONS))
    ['budget_rule', 'candidate_order']
    >>> spec = method_options("greedy")["candidate_order"]
    >>> spec.default, spec.choices
    ('cost', ('cost', 'paper'))
    >>> "time_limit" in method_options("milp"), "time_limit" in method_options("greedy")
    (True, False)
    """
    if not isinstance(method, str) or method not in METHODS:
        raise UnknownMethodError(method, sorted(METHODS))
    return {**COMMON_OPTIONS, **METHODS[method].options}


def resolve_options(method: str, given: Mapping[str, Any]) -> dict[str, Any]:
    """Check ``given`` against ``method``'s options and fill in the defaults.

    Parameters
    ----------
    method : str
        A registered method.
    given : mapping
        Option values set by the caller (numpy scalars are taken as Python's).

    Returns
    -------
    dict
        Every option of :func:`method_options` (``method``), given or default.

    Raises
    ------
    UnknownMethodError
        When ``method`` is not registered.
    UnknownOptionError
        For an option ``method`` does not take, a bad value, or scoring options that do
        not fit together; the error names the option.

    Examples
    --------
    >>> opts = resolve_options("greedy", {"seed": 3})
    >>> opts["seed"], opts["candidate_order"], opts["reading"]
    (3, 'cost', 'uniform')
    >>> resolve_options("greedy", {"time_limit": 5.0})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    solvers.errors.UnknownOptionError: method 'greedy', option 'time_limit': not an option; ...
    """
    options = check_options(method, method_options(method), given)
    spec = METHODS[method]
    if spec.check is not None:
        spec.check(options)
    return options


def check_options(
    who: str, specs: Mapping[str, OptionSpec], given: Mapping[str, Any]
) -> dict[str, Any]:
    """``given`` checked against ``specs`` (errors name ``who`` and the option), defaults filled.

    >>> check_options("evaluate", {"seed": COMMON_OPTIONS["seed"]}, {"seed": np.int64(3)})
    {'seed': 3}
    """
    options: dict[str, Any] = {}
    for name, value in given.items():
        if isinstance(value, np.generic):  # numpy scalars (np.bool_, np.float64) as Python's
            value = value.item()
        if name not in specs:
            raise UnknownOptionError(who, name, f"not an option; accepted: {sorted(specs)}")
        error = specs[name].check(value)
        if error:
            raise UnknownOptionError(who, name, error)
        options[name] = value
    for name, spec in specs.items():
        options.setdefault(name, spec.default)
    check_scoring(who, options)
    return options


def check_scoring(who: str, options: Mapping[str, Any]) -> None:
    """The scoring options must fit together (raises :class:`UnknownOptionError`).

    Parameters
    ----------
    who : str
        The method (or entry point) named in the error.
    options : mapping
        Resolved options; ``reading`` and ``score_method`` are read.

    Raises
    ------
    UnknownOptionError
        For the interval reading with any ``score_method`` but ``"exact"``.

    Examples
    --------
    >>> check_scoring("greedy", {"reading": "interval", "score_method": "exact"})
    >>> try:
    ...     check_scoring("greedy", {"reading": "interval", "score_method": "montecarlo"})
    ... except UnknownOptionError as exc:
    ...     print(exc.option, "|", exc.message[:53])
    score_method | the interval reading is computed from d_min and d_max
    """
    if options.get("reading") == "interval" and options.get("score_method") != "exact":
        raise UnknownOptionError(
            who,
            "score_method",
            "the interval reading is computed from d_min and d_max, without samples;"
            " score_method 'montecarlo' (with score_samples and seed) applies to"
            " reading='uniform'",
        )
