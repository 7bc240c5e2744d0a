"""topoctl: take topology decisions from the command line.

  topoctl demo                        decide on the built-in example and print it
  topoctl example > problem.json      write the built-in example as JSON
  topoctl decide problem.json         decide on a problem file ('-': standard input)
      [--method greedy] [--option NAME=VALUE ...] [--json]
  topoctl compare [--sizes 20,50] [--tau 5,8,10,15] [--seeds 3] [--out DIR/NAME]
                                      every method on generated instances
  topoctl compare --problems a.json b.json [--methods ...] [--out DIR/NAME]
                                      every method on your own problem files
  topoctl study table1|table2|table3|figure2 [--runs R] [--n 20] [--tau 8] [--methods A,B]
      [--workers W | --scheduler tcp://HOST:PORT] [--via http://127.0.0.1:PORT] [--out DIR]
  topoctl serve [--host 127.0.0.1] [--port 8000]    run the HTTP service
  topoctl openapi [--check]           write (or check) openapi/openapi.json

Exit codes: 0 when the command ran (a decision's status, INFEASIBLE or NO_SOLUTION_FOUND
included, is in its output: read it), 1 for `openapi --check` finding a difference,
2 for bad arguments or input (one line on standard error naming the argument or field;
a flag argparse refuses also prints the command's usage first),
3 when the server cannot start (e.g. the port is taken).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import select
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from solvers import METHODS, Decision, Parameters, decide
from solvers.decide import resolve_options
from solvers.errors import InvalidProblemError, TopoctlError
from solvers.examples import example_problem
from solvers.interchange import decision_to_dict, problem_from_dict, problem_to_dict
from topoctl import compare_command, service_commands, study
from topoctl.arguments import UsageError, name_value
from topoctl.compare import InvalidInstanceError
from topoctl.json_input import read_json

__all__ = ["main"]


def _hops(diameter: int | None) -> str:
    return "disconnected" if diameter is None else str(diameter)


def _digits(cost: float, limit: float) -> int:
    """Decimals that tell ``cost`` from ``limit`` (4 unless they round alike)."""
    for places in range(4, 17):
        if f"{cost:.{places}f}" != f"{limit:.{places}f}":
            return places
    return 4


def _budget(decision: Decision, par: Parameters, places: int) -> str:
    if not math.isfinite(par.budget):
        return "no budget"
    limit = f"budget {par.budget:.{places}f}"
    if par.budget_margin:
        limit += f" - margin {par.budget_margin:.{places}f}"
    return f"{limit}: {'met' if decision.budget_met else 'not met'}"


def _bound_and_gap(decision: Decision) -> str | None:
    if decision.objective is None and decision.bound is None:
        return None
    if decision.objective is None:  # no solution: only a bound can be known
        return f"none, no solution (lower bound {decision.bound:.6g})"
    value = f"{decision.objective:.6g}"
    if decision.bound is None:
        return f"{value} (no lower bound known)"
    gap = "" if decision.gap is None else f", gap {100 * decision.gap:.2f}%"
    return f"{value} (lower bound {decision.bound:.6g}{gap})"


def _diameter_bound(par: Parameters, n: int) -> str:
    loosest = max(n - 1, 1)
    if par.diameter_bound > loosest:  # what decide() reads it as
        return f"{loosest}, read from {par.diameter_bound} as n - 1"
    return str(par.diameter_bound)


def _format(decision: Decision, par: Parameters, n: int) -> str:
    def links(items: Sequence[Sequence[Any]]) -> str:
        return ", ".join(f"({u}, {v})" for u, v in items) or "none"

    over = par.budget - par.budget_margin
    places = 4
    if (
        math.isfinite(over)
        and not decision.budget_met
        and math.isfinite(decision.cost_after_deletion)
    ):
        places = _digits(decision.cost_after_deletion, over)
    t = decision.timings
    rows = [
        f"method            {decision.method}",
        f"status            {decision.status.value}"
        + (f" (limit {decision.limit.value})" if decision.limit.value != "NONE" else ""),
        f"deleted E_d       {len(decision.deleted_links)}: {links(decision.deleted_links)}",
        f"added E_f         {len(decision.added_links)}: {links(decision.added_links)}",
        f"central node      {decision.central_node} (fallback {decision.fallback_central_node})",
        f"estimated cost    {decision.cost_before:.4f} ->"
        f" {decision.cost_after_deletion:.{places}f} after deletion,"
        f" {decision.cost_after:.4f} with additions ({_budget(decision, par, places)})",
        f"diameter          {_hops(decision.diameter_before)} ->"
        f" {_hops(decision.diameter_after_deletion)} after deletion,"
        f" {_hops(decision.diameter_after)} with additions"
        f" (bound {_diameter_bound(par, n)})",
        f"time              {1e3 * t.total:.2f} ms (scoring {1e3 * t.scoring:.2f} ms,"
        f" solve {1e3 * t.solve:.2f} ms; a first call in a process includes loading the"
        " compiled kernels)",
    ]
    objective = _bound_and_gap(decision)
    if objective is not None:
        rows.insert(7, f"objective         {objective}")
    if decision.message:
        rows.append(f"message           {decision.message}")
    return "\n".join(rows)


def first_run_notice(cache: Path | None = None) -> None:
    """Say on a terminal that the first run compiles the kernels (half a minute, silent).

    ``cache`` is numba's cache folder of the decision core (its ``__pycache__``).
    """
    if not sys.stderr.isatty() or os.environ.get("NUMBA_CACHE_DIR"):
        return
    if cache is None:
        import solvers

        cache = Path(solvers.__file__).parent / "__pycache__"
    if not os.access(cache if cache.exists() else cache.parent, os.W_OK):
        return  # numba then caches under the user's home: we cannot tell, so say nothing
    if not any(cache.glob("_decremental_kernels.*.nbi")):  # numba's cache index files
        print(
            "topoctl: compiling the numerical kernels on first use (about half a minute;"
            " cached for later runs)...",
            file=sys.stderr,
            flush=True,
        )


def _decide_and_print(problem: Any, args: argparse.Namespace) -> int:
    options = dict(args.option or [])
    # names are checked before decide(), whose own keywords (finish_by) are no options
    resolve_options(args.method, options)
    first_run_notice()
    decision = decide(problem, args.method, **options)
    if args.json:
        print(json.dumps(decision_to_dict(decision), indent=2, default=str, allow_nan=False))
    else:
        print(_format(decision, problem.parameters, len(problem.nodes)))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="topoctl", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for name, helptext in (
        ("demo", "decide on the built-in example"),
        ("decide", "decide on a problem given as a JSON file"),
    ):
        p = sub.add_parser(name, help=helptext)
        if name == "decide":
            p.add_argument("file", help="problem JSON file ('-' for standard input)")
        p.add_argument(
            "--method",
            default="greedy",
            choices=sorted(METHODS),
            help="the method (default: greedy, the paper's Algorithm 1)",
        )
        p.add_argument(
            "--option",
            action="append",
            type=name_value,
            metavar="NAME=VALUE",
            help="a method option, e.g. candidate_order=paper or tree=true (repeatable; a"
            " repeated name takes its last value); VALUE is read as JSON (true, 2.5, null),"
            " else as text; every method's options, defaults and ranges: docs/options.md",
        )
        p.add_argument("--json", action="store_true", help="print the decision as JSON")
    sub.add_parser("example", help="print the built-in example problem as JSON")
    compare_command.add_parser(sub)
    service_commands.add_parsers(sub)
    study.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:  # name the subcommand's usage, not the top level's
        commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        commands.choices[args.command].error(f"unrecognized arguments: {' '.join(extra)}")
    try:
        code = _run(args)
        if sys.stdout is not None:  # None when started with stdout closed (>&-)
            sys.stdout.flush()  # inside the try: a closed pipe shows here, not at exit
        return code
    except BrokenPipeError:
        if sys.stdout is None or not _stdout_broken():
            raise
        # the reader stopped reading (`topoctl decide f.json | head`): not an error of the
        # command; later writes, and the flush at exit, go nowhere
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (TopoctlError, OSError) as exc:
        print(f"topoctl: error: {_said(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # Ctrl-C in a long study or comparison: no traceback
        print("topoctl: interrupted", file=sys.stderr)
        return 130


def _stdout_broken() -> bool:
    """Whether standard output is a pipe whose reader is gone (the BrokenPipeError's source
    then; a broken pipe of a worker process in compare or study is an error)."""
    try:
        poll = select.poll()
        poll.register(sys.stdout.fileno(), select.POLLOUT)
        return any(event & select.POLLERR for _, event in poll.poll(0))
    except (AttributeError, OSError, ValueError):  # no poll here, or stdout has no descriptor
        return True  # the usual source: do as before the check


def _said(exc: BaseException) -> str:
    """An error in one line; a file the system refused as ``name: reason`` (not
    ``[Errno 2] No such file or directory: 'name'``)."""
    if isinstance(exc, OSError) and exc.strerror and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror[:1].lower()}{exc.strerror[1:]}"
    return str(exc)


def _run(args: argparse.Namespace) -> int:
    if args.command == "example":
        print(json.dumps(problem_to_dict(example_problem()), indent=2, allow_nan=False))
        return 0
    if args.command == "compare":
        return compare_command.run(args)
    if args.command == "study":
        return study.run(args)
    if args.command in ("serve", "openapi"):
        return service_commands.run(args)
    if args.command == "demo":
        return _decide_and_print(example_problem(), args)
    return _decide_and_print(_problem_file(args.file), args)


def _problem_file(path: str) -> Any:
    """The problem in the JSON file ``path``; errors name the file."""
    data = read_json(path)[0]
    if isinstance(data, dict) and ("problem" in data or "items" in data) and "nodes" not in data:
        # the body of a POST /v1/decisions (saved from /docs, say), not a problem
        raise UsageError(
            f"{path}: this is a request body (a problem is in its 'problem'); give one"
            " problem alone, and its method and options as --method and --option"
        )
    try:
        problem = problem_from_dict(data)
        problem.validate()
        return problem
    except InvalidProblemError as exc:
        raise InvalidInstanceError(path, exc.field, exc.message) from None
