"""The ``topoctl compare`` command: its arguments, its input files and its run record."""

from __future__ import annotations

import argparse
import hashlib
import os
import sys
from pathlib import Path
from typing import Any

from solvers import Problem
from solvers.errors import InvalidProblemError
from solvers.interchange import problem_from_dict
from topoctl.arguments import (
    Accumulate,
    UsageError,
    int_at_least,
    int_list,
    name_list,
    output_stem,
    seconds,
)
from topoctl.compare import VARIANTS, InvalidInstanceError, compare, compare_problems
from topoctl.compare_report import (
    format_table,
    output_paths,
    summarise,
    unwritable,
    write_results,
)
from topoctl.json_input import read_json
from topoctl.run_record import run_record

__all__ = [
    "GENERATED",
    "add_parser",
    "overwritten_input",
    "read_problem_files",
    "repeated_file",
    "run",
]

#: The generator's arguments and their defaults.
GENERATED = {"sizes": [20, 50], "tau": [5, 8, 10, 15], "seeds": 3, "first_seed": 0}


# a tree row's gap puzzled a reader (20.9% for an OPTIMAL milp_tree): it is to this bound
_GAP_NOTE = (
    "gap: (cost - L) / cost, L the largest lower bound proven on the instance for the general"
    " problem (by milp or relaxation); an optimal tree's gap is to that bound, not to the best"
    " tree"
)


def _variants_help() -> str:
    def one(name: str) -> str:
        method, options = VARIANTS[name]
        extra = ", ".join(f"{k}={v}" for k, v in options.items())
        return f"{name} = {method}" + (f" ({extra})" if extra else "")

    return "comma-separated variants: " + "; ".join(one(name) for name in VARIANTS)


def add_parser(sub: Any) -> None:
    """Add the ``compare`` subcommand to ``sub`` (an argparse subparsers object)."""
    cmp = sub.add_parser(
        "compare",
        help="run every method on generated instances or on problem files",
        description="Every method on the same instances: a table of cost and diameter after"
        " deletion (E - E_d), gap to the best lower bound (from milp or relaxation: without"
        " either there is none), status and seconds; --out also writes CSV and JSON.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    add = cmp.add_argument
    # the generator's arguments have no parser default, so that one given along with
    # --problems is refused rather than silently unused; run() fills in GENERATED
    for flag, kind, what in (
        # the generator draws whole teams until one is connected: 9 s at N = 2000, and at
        # 5000 it gave up after 50 s; a huge --seeds filled the memory with jobs
        ("--sizes", int_list(2, 2000), "comma-separated team sizes 2 <= N <= 2000"),
        ("--tau", int_list(1), "comma-separated bounds >= 1 (above N - 1 one is N - 1)"),
        ("--seeds", int_at_least(1, 10_000), "instances per (N, tau_D), at most 10000"),
        ("--first-seed", int_at_least(0), "seed of the first instance"),
    ):
        default = GENERATED[flag[2:].replace("-", "_")]
        shown = ",".join(map(str, default)) if isinstance(default, list) else default
        # a list flag given twice joins its lists (argparse would keep the last one only)
        action = Accumulate if isinstance(default, list) else "store"
        add(flag, type=kind, default=argparse.SUPPRESS, action=action,
            help=f"{what} (default: {shown}); not with --problems")  # fmt: skip
    add(
        "--problems",
        nargs="+",
        action=Accumulate,
        metavar="FILE",
        default=argparse.SUPPRESS,
        help="problem JSON files (as for 'topoctl decide'; '-' for standard input, once),"
        " each with its own parameters, compared instead of generated instances; one table"
        " line per file and variant, tau_D as decide reads it (a bound above N - 1 is N - 1)",
    )
    add(
        "--methods",
        type=name_list(list(VARIANTS), "variant"),
        action=Accumulate,
        default=",".join(VARIANTS),  # parsed by the type, shown as typed in --help
        help=_variants_help(),
    )
    add("--workers", type=int_at_least(1), default=2, help="worker processes")
    add("--time-limit", type=seconds, default=10.0, help="seconds per milp or relaxation solve")
    add("--out", type=output_stem, default=None, help="write OUT.csv and OUT.json")


def repeated_file(paths: list[str]) -> str | None:
    """Which file is given more than once (by its real path, or '-' twice), or None.

    >>> repeated_file(["a.json", "b.json"]) is None
    True
    >>> repeated_file(["a.json", "./a.json"])
    "'./a.json' given more than once (as 'a.json')"
    """
    seen: dict[str, str] = {}
    for path in paths:
        key = "-" if path == "-" else os.path.realpath(path)
        if key in seen:
            also = "" if seen[key] == path else f" (as {seen[key]!r})"
            return f"{path!r} given more than once{also}"
        seen[key] = path
    return None


def read_problem_files(paths: list[str]) -> list[tuple[str, Problem, str]]:
    """Each file's problem and the sha256 of its bytes, refusing a file given twice.

    Raises
    ------
    InvalidInstanceError
        For a file whose problem is malformed (its name, the field, the problem).
    InvalidFileError, OSError
        For a file that cannot be read as JSON (the message names it).
    UsageError
        For a file given twice (by its resolved path, or '-' twice), or two files of the
        same content.
    """
    twice = repeated_file(paths)
    if twice:
        raise UsageError(f"argument --problems: {twice}")
    problems = []
    by_content: dict[str, str] = {}
    for path in paths:
        data, raw = read_json(path)
        sha = hashlib.sha256(raw).hexdigest()
        if sha in by_content:  # the same problem would weigh twice in every summary
            same = f"{path!r} has the same content as {by_content[sha]!r}"
            raise UsageError(f"argument --problems: {same}")
        by_content[sha] = path
        try:
            problem = problem_from_dict(data)
        except InvalidProblemError as exc:
            raise InvalidInstanceError(path, exc.field, exc.message) from None
        problems.append((path, problem, sha))
    return problems


def overwritten_input(out: Path, paths: list[str]) -> str | None:
    """Which problem file ``out.csv`` or ``out.json`` would overwrite, or None.

    >>> overwritten_input(Path("runs/team"), ["runs/team.json", "other.json"])
    "--out runs/team would overwrite the problem file 'runs/team.json'"
    >>> overwritten_input(Path("runs/result"), ["runs/team.json"]) is None
    True
    """
    inputs = {os.path.realpath(p): p for p in paths if p != "-"}
    for target in output_paths(out):
        if os.path.realpath(target) in inputs:
            return (
                f"--out {out} would overwrite the problem file {inputs[os.path.realpath(target)]!r}"
            )
    return None


def _refuse(argument: str, why: str) -> int:
    print(f"topoctl: error: argument {argument}: {why}", file=sys.stderr)
    return 2


def run(args: argparse.Namespace) -> int:
    """Run ``topoctl compare`` with parsed ``args``; 2 for arguments refused before any work."""
    if not hasattr(args, "problems"):
        args.problems = None
    given = [name for name in GENERATED if hasattr(args, name)]
    if args.problems is not None and given:
        flag = "--" + given[0].replace("_", "-")
        why = "not allowed with --problems (the problem files carry their own teams and"
        return _refuse(flag, why + " parameters)")
    for name, default in GENERATED.items():
        if not hasattr(args, name):
            setattr(args, name, None if args.problems is not None else default)
    if args.out is not None:  # before the work, not after it
        problem = unwritable(args.out)
        if problem:
            return _refuse("--out", problem)
    twice = repeated_file(args.problems or [])
    if twice:
        return _refuse("--problems", twice)
    clobbered = args.out is not None and overwritten_input(args.out, args.problems or [])
    if clobbered:
        return _refuse("--out", clobbered)
    # every file is read and validated before any worker starts (errors name the file)
    files = read_problem_files(args.problems or [])
    record = run_record("topoctl compare", vars(args))
    if args.problems is not None:
        # enough to tell whether a rerun reads the same problems
        record["working_directory"] = os.getcwd()
        record["problem_files"] = [{"path": p, "sha256": sha} for p, _, sha in files]
        rows = compare_problems(
            [(p, pb) for p, pb, _ in files],
            args.methods,
            workers=args.workers,
            time_limit=args.time_limit,
        )
    else:
        rows = compare(
            args.sizes,
            args.tau,
            range(args.first_seed, args.first_seed + args.seeds),
            args.methods,
            workers=args.workers,
            time_limit=args.time_limit,
        )
    print(format_table(summarise(rows)))
    print(_GAP_NOTE)
    if args.out:
        for path in write_results(rows, args.out, record):
            print(f"wrote {path}")
    return 0
