"""Loading the solver stack once per process: CVXPY, HiGHS's banner, the compiled kernels.

The exact methods and the relaxation call :func:`load_solver_stack` before their clocks
start, and the service's workers call it before they report ready, so that no time limit
pays for an import or a numba compilation.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from ..graph import bridges

__all__ = ["absorb_highs_banner", "load_kernels", "load_solver_stack", "unpack_solution"]


@functools.cache
def load_solver_stack() -> None:
    """Import CVXPY (and through it HiGHS and Clarabel) and load the compiled graph kernels,
    once per process.

    ``import solvers`` leaves CVXPY unloaded (about 1 s, mostly scipy.stats, which methods
    without a model never need), and numba compiles a kernel at its first call (13.5 s
    for those below, measured on a machine whose cache was empty; 0.02 s from the cache). The
    methods that build models call this before their clocks start, so that a process's
    first call does not spend its time limit importing or compiling.

    Examples
    --------
    >>> load_solver_stack()
    >>> import sys
    >>> "cvxpy" in sys.modules
    True
    """
    import cvxpy  # noqa: F401

    load_kernels()


@functools.cache
def load_kernels() -> None:
    """Run every numba kernel the exact methods call under their clocks once, on a 4-cycle
    with a chord: all-pairs hops, bridges, the decremental deletions of the repairs and the
    greedy, and the covering model's cut shrinking (each in the argument types it gets).

    Examples
    --------
    >>> load_kernels()
    """
    from ..decremental import DecrementalEccentricity
    from .cut_shrinking import minimal_cuts

    links = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], dtype=np.int64)
    bridges(4, links)
    one = DecrementalEccentricity(4, links)
    one.deletion_keeps(0, 2, 2)
    one.try_delete(0, 2, 2)
    DecrementalEccentricity(4, links).try_delete_many(links[:2], 3)
    keep = np.array([True, True, True, False, False])
    minimal_cuts(4, links, keep, np.array([[0, 3]], dtype=np.int64), 2)


@functools.cache
def absorb_highs_banner() -> None:
    """Let HiGHS write its once-per-process banner with console logging off.

    HiGHS prints its version banner to stdout the first time an instance whose
    ``output_flag`` is on logs anything, and ``highspy.Highs()`` logs while registering its
    callbacks, before CVXPY can pass ``output_flag=False``. A throwaway bare instance with
    ``log_to_console`` off takes that first banner (to no stream), so later instances stay
    quiet. No model is solved and no option of later solves changes.
    """
    try:
        from highspy._core import _Highs  # the bare class: no logging on construction

        quiet = _Highs()
        quiet.setOptionValue("log_to_console", False)
        quiet.setCallback(None, None)  # the first logging call: writes the banner nowhere
    except (ImportError, AttributeError, TypeError, RuntimeError):  # banner only, never results
        return


def unpack_solution(problem: Any, solution: Any, chain: Any, inverse: Any) -> None:
    """``problem.unpack_results``, with a solution CVXPY cannot read raised as a SolverError.

    HiGHS can end an LP with the model status ``kUnknown`` (no status, no point: seen with
    its presolve on an infeasible covering LP that it proves infeasible without presolve),
    and CVXPY then raises a bare ``ValueError("Cannot unpack invalid solution")``. Every
    caller handles ``cvxpy.error.SolverError`` (a retry, or a status in the answer); a
    ValueError escaped them all and ended the request as an internal error.
    """
    import cvxpy as cp

    try:
        problem.unpack_results(solution, chain, inverse)
    except ValueError as exc:
        status = solution.get("model_status") if isinstance(solution, dict) else None
        raise cp.error.SolverError(
            f"the solver's answer could not be read (status {status or 'unknown'}): {exc}"
        ) from exc
