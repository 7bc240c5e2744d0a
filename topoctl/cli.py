"""``topoctl``: take decisions from the command line.

topoctl demo                         decide on the built-in example and print it
topoctl example > problem.json       write the built-in example as JSON
topoctl decide problem.json          decide on a problem file
    [--method greedy] [--option name=value ...] [--json]
topoctl study table1|table2|table3|figure2 [--runs R] [--n 20] [--tau 8] [--methods A,B]
    [--workers W | --scheduler tcp://HOST:PORT] [--via http://127.0.0.1:PORT] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from solvers import METHODS, Decision, decide
from solvers.errors import TopoctlError
from solvers.examples import example_problem
from solvers.interchange import decision_to_dict, problem_from_dict, problem_to_dict
from topoctl import service_commands, study
from topoctl.arguments import name_value
from topoctl.compare import VARIANTS, compare, format_table, summarise, write_results

__all__ = ["main"]


def _hops(diameter: int | None) -> str:
    return "disconnected" if diameter is None else str(diameter)


def _format(decision: Decision) -> str:
    def links(items: Sequence[Sequence[Any]]) -> str:
        return ", ".join(f"({u}, {v})" for u, v in items) or "none"

    t = decision.timings
    rows = [
        f"method            {decision.method}",
        f"status            {decision.status.value}"
        + (f" (limit {decision.limit.value})" if decision.limit.value != "NONE" else ""),
        f"deleted E_d       {len(decision.deleted_links)}: {links(decision.deleted_links)}",
        f"added E_f         {len(decision.added_links)}: {links(decision.added_links)}",
        f"central node      {decision.central_node} (fallback {decision.fallback_central_node})",
        f"estimated cost    {decision.cost_before:.4f} -> {decision.cost_after_deletion:.4f}"
        f" after deletion, {decision.cost_after:.4f} with additions"
        f" (budget met: {'yes' if decision.budget_met else 'no'})",
        f"diameter          {_hops(decision.diameter_before)} ->"
        f" {_hops(decision.diameter_after_deletion)} after deletion,"
        f" {_hops(decision.diameter_after)} with additions",
        f"time              {1e3 * t.total:.2f} ms (scoring {1e3 * t.scoring:.2f} ms,"
        f" solve {1e3 * t.solve:.2f} ms)",
    ]
    if decision.message:
        rows.append(f"message           {decision.message}")
    return "\n".join(rows)


def _decide_and_print(problem: Any, args: argparse.Namespace) -> int:
    options = dict(args.option or [])
    decision = decide(problem, args.method, **options)
    if args.json:
        print(json.dumps(decision_to_dict(decision), indent=2, default=str))
    else:
        print(_format(decision))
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
        p.add_argument("--method", default="greedy", choices=sorted(METHODS))
        p.add_argument(
            "--option",
            action="append",
            type=name_value,
            metavar="NAME=VALUE",
            help="a method option, e.g. candidate_order=paper (repeatable)",
        )
        p.add_argument("--json", action="store_true", help="print the decision as JSON")
    sub.add_parser("example", help="print the built-in example problem as JSON")
    cmp = sub.add_parser("compare", help="run every method on generated instances")
    cmp.add_argument("--sizes", default="20,50", help="comma-separated team sizes N")
    cmp.add_argument("--tau", default="5,8,10,15", help="comma-separated diameter bounds")
    cmp.add_argument("--seeds", type=int, default=3, help="instances per (N, tau_D)")
    cmp.add_argument("--first-seed", type=int, default=0)
    cmp.add_argument("--methods", default=",".join(VARIANTS), help="comma-separated variants")
    cmp.add_argument("--workers", type=int, default=2, help="worker processes")
    cmp.add_argument("--time-limit", type=float, default=10.0, help="seconds per exact solve")
    cmp.add_argument("--out", type=Path, default=None, help="write OUT.csv and OUT.json")
    service_commands.add_parsers(sub)
    study.add_parser(sub)
    return parser


def _compare(args: argparse.Namespace) -> int:
    variants = [v for v in args.methods.split(",") if v]
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        print(
            f"topoctl: error: unknown variant(s) {unknown}; known: {list(VARIANTS)}",
            file=sys.stderr,
        )
        return 2
    rows = compare(
        [int(s) for s in args.sizes.split(",")],
        [int(s) for s in args.tau.split(",")],
        range(args.first_seed, args.first_seed + args.seeds),
        variants,
        workers=args.workers,
        time_limit=args.time_limit,
    )
    print(format_table(summarise(rows)))
    if args.out:
        for path in write_results(rows, args.out):
            print(f"wrote {path}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "example":
            print(json.dumps(problem_to_dict(example_problem()), indent=2))
            return 0
        if args.command == "compare":
            return _compare(args)
        if args.command == "study":
            return study.run(args)
        if args.command in ("serve", "openapi"):
            return service_commands.run(args)
        if args.command == "demo":
            return _decide_and_print(example_problem(), args)
        with sys.stdin if args.file == "-" else open(args.file, encoding="utf-8") as fh:
            data = json.load(fh)
        return _decide_and_print(problem_from_dict(data), args)
    except (TopoctlError, OSError, json.JSONDecodeError) as exc:
        print(f"topoctl: error: {exc}", file=sys.stderr)
        return 2
