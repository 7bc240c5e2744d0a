"""Load command: N = 20 greedy decisions from 8 concurrent clients against the real server.

    python -m benchmarks.load --out benchmarks/results/load.json
    python -m benchmarks.load --url http://127.0.0.1:8000   # a server already running

Without ``--url`` it starts ``uvicorn service.main:app`` on 127.0.0.1 (a free port) through
``tests.live_server.running_server``; only loopback addresses are accepted. Two bounded
phases follow a short unmeasured warm-up:

* latency - the clients send at a paced total rate (default 300 requests/s) and report
  p50/p99/max latency, the achieved rate and the errors;
* throughput - the clients send back to back (closed loop) and report requests/s, p50, p99.

An error is a transport failure, a status code other than 200, a 200 that is no decision,
a decision whose status is not OPTIMAL/FEASIBLE, or one that differs from the first good
answer to the same body; each bad answer counts once. Latencies and rates are those of the
good answers only (a server refusing every request with 503 serves nothing). A phase
stops at ``--requests`` or ``--seconds``, whichever comes first (paced turns past
``--seconds`` are not taken); a request in flight then may take its timeout (30 s) more.
The server's memory (RSS and PSS of the uvicorn process and all its descendants, i.e. the
solver workers) is sampled every 0.5 s; its start/peak/end and its growth and slope after
the warm-up are reported, and "flat" is judged on RSS (see ``run_load``). The
clients share the machine's cores with the server, so their own CPU use is reported too,
and the whole machine's ("other" = machine - client - server: other processes' load during
the run, which makes it noisy). CPU is also given in milliseconds per request: the clients,
the server process (HTTP, validation, dispatch) and its children (the solver workers).
A statistic with nothing to measure (latencies of a phase without answers, CPU shares of a
phase without requests) is null in the JSON and "-" in the table.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import ipaddress
import json
import math
import os
import socket
import sys
from collections.abc import Iterator, Sequence
from dataclasses import asdict
from typing import Any
from urllib.parse import urlsplit

import httpx

from topoctl.arguments import int_at_least, results_file
from topoctl.run_record import run_record, write_strict_json

from .load_phases import LIMITS, PhaseResult, run_phase
from .procstats import MemorySampler, server_pid

__all__ = ["PhaseResult", "build_bodies", "main", "run_load"]

TARGETS = {"p50_ms": 5.0, "throughput_rps": 300.0}


def build_bodies(n: int, seeds: int, options: dict[str, Any]) -> list[bytes]:
    """JSON bodies of ``POST /v1/decisions`` for ``random_problem(n, seed=k)``, k < seeds."""
    from solvers.examples import random_problem
    from solvers.interchange import problem_to_dict

    return [
        json.dumps(
            {
                "problem": problem_to_dict(random_problem(n, seed=k)[0]),
                "method": "greedy",
                "options": options,
            }
        ).encode()
        for k in range(seeds)
    ]


def check_loopback(url: str) -> str:
    """``url`` without a trailing slash; ValueError unless it is http(s) to loopback only.

    Examples
    --------
    >>> check_loopback("http://127.0.0.1:8000/")
    'http://127.0.0.1:8000'
    """
    parts = urlsplit(url)
    if parts.scheme not in ("http", "https"):
        raise ValueError(f"{url!r}: expected an http:// or https:// URL")
    host = parts.hostname or ""
    try:
        parts.port  # noqa: B018 - raises ValueError for a port that is no port number
        addresses = {str(info[4][0]) for info in socket.getaddrinfo(host, None)}
        loopback = bool(addresses) and all(
            ipaddress.ip_address(a.split("%")[0]).is_loopback for a in addresses
        )
    except ValueError as exc:  # a bad port or address
        raise ValueError(f"{url!r}: {exc}") from None
    except OSError:
        loopback = False
    if not loopback:
        raise ValueError(f"refusing to load {url!r}: only loopback hosts are allowed")
    return url.rstrip("/")


# ------------------------------------------------------------------------------ client side


def run_load(url: str, args: argparse.Namespace, pid: int | None) -> dict[str, Any]:
    """Warm up, then run the latency and the throughput phase; return the report."""
    record = run_record("benchmarks.load", vars(args))  # its "started" is the start
    bodies = build_bodies(args.nodes, args.seeds, args.options)
    answers: dict[int, Any] = {}
    sampler = MemorySampler(pid, args.interval) if pid is not None else None
    # One connection per client, opened once: keep-alive across the phases, and the
    # clients' set-up cost (an SSL context each, even for http) stays out of the timings.
    kind = httpx.AsyncClient if args.mode == "asyncio" else httpx.Client
    clients: list[httpx.Client | httpx.AsyncClient] = [
        kind(base_url=url, timeout=30.0, trust_env=False, limits=LIMITS)
        for _ in range(args.clients)
    ]
    loop = asyncio.new_event_loop()
    asyncio.set_event_loop(loop)
    try:
        with sampler or contextlib.nullcontext():
            common = (clients, bodies)
            warm = run_phase(
                "warm-up", *common, (args.warmup, args.seconds, None), answers, sampler
            )
            steady_from = sampler.elapsed() if sampler else 0.0
            paced = (args.requests, args.seconds, args.rate)
            latency = run_phase("latency", *common, paced, answers, sampler)
            throughput = run_phase(
                "throughput", *common, (args.requests, args.seconds, None), answers, sampler
            )
    finally:
        for client in clients:
            if isinstance(client, httpx.AsyncClient):
                loop.run_until_complete(client.aclose())
            else:
                client.close()
        loop.close()
        asyncio.set_event_loop(None)
    phases = [warm, latency, throughput]
    memory = sampler.summary(steady_from) if sampler else None
    errors = sum(sum(p.errors.values()) for p in phases)
    checks = {
        "p50 <= 5 ms (latency phase)": (
            latency.p50_ms is not None and latency.p50_ms <= TARGETS["p50_ms"]
        ),
        ">= 300 requests/s (throughput phase)": throughput.rate_rps >= TARGETS["throughput_rps"],
        "0 errors": errors == 0,
    }
    if memory and "pss" in memory:
        # Flat: after the warm-up RSS grows by less than 1 % (at least 4 MiB) to the end.
        # Not PSS: it also rises as the forked workers copy pages they shared with the fork
        # server (copy on write), which is bounded and no leak; RSS counts a page the same
        # whether shared or copied.
        rss = memory["rss"]
        # a server that died shows as a fall to 0, which is no leak but no flat memory either
        alive = rss["end_mib"] > 0
        checks["memory flat"] = alive and (
            rss["steady_growth_mib"] < max(4.0, 0.01 * rss["steady_start_mib"])
        )
    return {
        "run": record,
        "url": url,
        "mode": args.mode,
        "server_pid": pid,
        "nodes": args.nodes,
        "bodies": len(bodies),
        "body_bytes": [len(b) for b in bodies],
        "clients": args.clients,
        "cpus": os.cpu_count(),
        "phases": [asdict(p) for p in phases],
        "memory": memory,
        "checks": checks,
    }


def print_report(report: dict[str, Any]) -> None:
    """The phases as a table, then memory and the targets."""
    cols = ("phase", "requests", "good", "wall s", "good/s", "p50 ms", "p99 ms", "max ms", "errors",
            "client CPU %", "server CPU %", "machine CPU %", "other CPU %",
            "CPU ms/req client", "server main", "workers")  # fmt: skip
    print(" | ".join(cols))

    def num(value: float | None, digits: int = 0) -> str:
        return "-" if value is None else f"{value:.{digits}f}"

    for p in report["phases"]:
        row = (p["name"], p["requests"], p["good"], f"{p['wall_s']:.2f}", f"{p['rate_rps']:.0f}",
               num(p["p50_ms"], 2), num(p["p99_ms"], 2), num(p["max_ms"], 2),
               sum(p["errors"].values()), num(p["client_cpu_pct"]), num(p["server_cpu_pct"]),
               num(p["machine_cpu_pct"]), num(p["other_cpu_pct"]),
               num(p["client_ms_per_request"], 2), num(p["server_main_ms_per_request"], 2),
               num(p["server_workers_ms_per_request"], 2))  # fmt: skip
        print(" | ".join(str(x) for x in row))
        for kind, count in p["errors"].items():
            print(f"    {count} x {kind}")
    memory = report["memory"]
    if memory and "pss" in memory:
        for name in ("rss", "pss"):
            m = memory[name]
            print(
                f"server {name.upper()} MiB ({memory['samples']} samples): "
                f"start {m['start_mib']:.1f}, peak {m['peak_mib']:.1f}, end {m['end_mib']:.1f}; "
                f"after warm-up {m['steady_start_mib']:.1f} -> {m['steady_growth_mib']:+.1f} "
                f"({m['steady_slope_mib_per_min']:+.2f} MiB/min)"
            )
    elif memory:
        print(
            f"server memory: {memory['samples']} samples, fewer than 2 after the warm-up "
            "(a longer run or a shorter --interval gives a trend)"
        )
    else:
        print("server memory: not sampled (server process not found)")
    for check, ok in report["checks"].items():
        print(f"{'PASS' if ok else 'FAIL'}  {check}")


@contextlib.contextmanager
def _server(url: str | None, env: dict[str, str]) -> Iterator[str]:
    if url is not None:
        yield check_loopback(url)
        return
    from tests.live_server import running_server

    with running_server(env) as started:
        yield started


def _json_object(text: str) -> dict[str, Any]:
    """A type for a JSON object (the options of every request)."""
    with contextlib.suppress(json.JSONDecodeError):
        if isinstance(value := json.loads(text), dict):
            return value
    raise argparse.ArgumentTypeError(f"expected a JSON object, got {text!r}")


def _setting(text: str) -> str:
    """A type for ``KEY=VALUE`` (a setting of the started server)."""
    if not text.split("=", 1)[0].strip() or "=" not in text:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return text


def _positive(text: str, at_most: float = math.inf) -> float:
    """A type for a positive finite number, at most ``at_most``."""
    with contextlib.suppress(ValueError):
        if math.isfinite(value := float(text)) and 0 < value <= at_most:
            return value
    limit = "" if at_most == math.inf else f" at most {at_most:g}"
    raise argparse.ArgumentTypeError(f"expected a positive finite number{limit}, got {text!r}")


def _phase_cap(text: str) -> float:
    return _positive(text, at_most=600)


def main(argv: Sequence[str] | None = None) -> int:
    """Parse the command line, run the load, print the table, write ``--out``."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add = parser.add_argument
    add("--url", help="a running server (loopback only); default: start one")
    add("--env", action="append", type=_setting, default=[], metavar="KEY=VALUE",
        help="setting of the started server, e.g. TOPOCTL_POOL_SIZE=2")  # fmt: skip
    add("--clients", type=int_at_least(1), default=8)
    add("--mode", choices=("asyncio", "threads"), default="asyncio",
        help="clients as threads (sync httpx) or asyncio tasks")  # fmt: skip
    add("--rate", type=_positive, default=300.0, help="latency phase, requests/s (> 0)")
    add("--requests", type=int_at_least(1), default=3000, help="cap per phase")
    add("--seconds", type=_phase_cap, default=10.0, help="cap per phase (at most 600)")
    add("--warmup", type=int_at_least(0), default=200, help="unmeasured requests first")
    add("--nodes", type=int_at_least(2), default=20)
    add("--seeds", type=int_at_least(1), default=4, help="distinct problems")
    add("--options", type=_json_object, default={}, help="JSON options of every request")
    add("--interval", type=_positive, default=0.5, help="memory sampling, s")
    add("--out", type=results_file, help="write the report as JSON here")
    args = parser.parse_args(argv)
    if args.url is not None:
        try:
            check_loopback(args.url)
        except ValueError as exc:
            parser.error(f"argument --url: {exc}")
    env = dict(item.split("=", 1) for item in args.env)
    with _server(args.url, env) as url:
        pid = server_pid(urlsplit(url).port or 80)
        report = run_load(url, args, pid)
    print_report(report)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        write_strict_json(args.out, report)
    return 0 if all(report["checks"].values()) else 1


if __name__ == "__main__":
    sys.exit(main())
