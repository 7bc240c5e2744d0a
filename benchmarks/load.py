"""Load command: N = 20 greedy decisions from 8 concurrent clients against the real server.

    python -m benchmarks.load --out benchmarks/results/load.json
    python -m benchmarks.load --url http://127.0.0.1:8000   # a server already running

Without ``--url`` it starts ``uvicorn service.main:app`` on 127.0.0.1 (a free port) through
``tests.live_server.running_server``; only loopback addresses are accepted. Two bounded
phases follow a short unmeasured warm-up:

* latency - the clients send at a paced total rate (default 300 requests/s) and report
  p50/p99/max latency, the achieved rate and the errors;
* throughput - the clients send back to back (closed loop) and report requests/s, p50, p99.

An error is a transport failure, a status code other than 200, a decision whose status is
not OPTIMAL/FEASIBLE, or an answer that differs from the first answer to the same body.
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
import itertools
import json
import math
import os
import socket
import sys
import threading
import time
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import httpx

from topoctl.arguments import int_at_least
from topoctl.run_record import run_record, write_strict_json

from .procstats import MemorySampler, machine_busy, server_pid

__all__ = ["PhaseResult", "build_bodies", "main", "run_load"]

TARGETS = {"p50_ms": 5.0, "throughput_rps": 300.0}
_ACCEPTED = ("OPTIMAL", "FEASIBLE")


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
    """``url`` without a trailing slash; SystemExit unless its host is loopback only.

    Examples
    --------
    >>> check_loopback("http://127.0.0.1:8000/")
    'http://127.0.0.1:8000'
    """
    host = urlsplit(url).hostname or ""
    try:
        addresses = {str(info[4][0]) for info in socket.getaddrinfo(host, None)}
        loopback = bool(addresses) and all(
            ipaddress.ip_address(a.split("%")[0]).is_loopback for a in addresses
        )
    except (OSError, ValueError):
        loopback = False
    if not loopback:
        raise SystemExit(f"refusing to load {url!r}: only loopback hosts are allowed")
    return url.rstrip("/")


# ------------------------------------------------------------------------------ client side


@dataclass
class PhaseResult:
    """What one phase measured (latencies in milliseconds)."""

    name: str
    requests: int = 0
    wall_s: float = 0.0
    rate_rps: float = 0.0
    # None when nothing was measured (no answer; no request for the CPU statistics)
    p50_ms: float | None = None
    p99_ms: float | None = None
    max_ms: float | None = None
    errors: dict[str, int] = field(default_factory=dict)
    client_cpu_pct: float | None = None  # of one core
    server_cpu_pct: float | None = None  # of one core, all server processes together
    machine_cpu_pct: float | None = None  # of one core, every process on the machine
    other_cpu_pct: float | None = None  # machine - client - server: a noisy run shows here
    client_ms_per_request: float | None = None  # CPU
    server_main_ms_per_request: float | None = None  # CPU of the uvicorn process
    server_workers_ms_per_request: float | None = None  # CPU of its children (solvers)
    target_rate_rps: float | None = None


def _quantile(sorted_ms: Sequence[float], q: float) -> float:
    return sorted_ms[min(len(sorted_ms) - 1, int(q * len(sorted_ms)))]


class _Tally:
    """Latencies and errors of one phase; the schedule shared by its clients."""

    def __init__(
        self, requests: int, seconds: float, rate: float | None, answers: dict[int, Any]
    ) -> None:
        self.requests, self.seconds, self.rate, self.answers = requests, seconds, rate, answers
        self.latencies: list[float] = []
        self.errors: Counter[str] = Counter()
        self.sent = 0
        self.t0 = time.perf_counter()
        self._slots = itertools.count()
        self._lock = threading.Lock()

    def next_slot(self) -> tuple[int, float] | None:
        """(request index, seconds to wait before sending it), or None when the phase ends.

        With a rate the k-th request (over all clients) is not sent before t0 + k / rate;
        without one a client sends again as soon as its previous answer is in.
        """
        with self._lock:
            k = next(self._slots)
        if k >= self.requests or time.perf_counter() - self.t0 >= self.seconds:
            return None
        wait = 0.0 if self.rate is None else self.t0 + k / self.rate - time.perf_counter()
        return k, max(wait, 0.0)

    def record(self, item: int, latency: float, response: httpx.Response | Exception) -> None:
        """Count one answer (or transport error) to body ``item``."""
        with self._lock:
            self.sent += 1
            if isinstance(response, Exception):
                self.errors[type(response).__name__] += 1
                return
            self.latencies.append(latency)
        if response.status_code != 200:
            self.errors[f"http {response.status_code}"] += 1
            return
        decision = response.json()
        if decision.get("status") not in _ACCEPTED:
            self.errors[f"status {decision.get('status')}"] += 1
        answer = tuple(json.dumps(decision.get(k)) for k in _ANSWER)
        if self.answers.setdefault(item, answer) != answer:
            self.errors["differs from the first answer"] += 1


_ANSWER = ("deleted_links", "added_links", "central_node", "fallback_central_node")
_HEADERS = {"content-type": "application/json"}
_LIMITS = httpx.Limits(max_connections=1, max_keepalive_connections=1)


async def _async_client(http: httpx.AsyncClient, bodies: list[bytes], tally: _Tally) -> None:
    while (slot := tally.next_slot()) is not None:
        k, wait = slot
        if wait > 0:
            await asyncio.sleep(wait)
        item = k % len(bodies)
        start = time.perf_counter()
        try:
            response: httpx.Response | Exception = await http.post(
                "/v1/decisions", content=bodies[item], headers=_HEADERS
            )
        except httpx.HTTPError as exc:
            response = exc
        tally.record(item, time.perf_counter() - start, response)


def _thread_client(http: httpx.Client, bodies: list[bytes], tally: _Tally) -> None:
    while (slot := tally.next_slot()) is not None:
        k, wait = slot
        if wait > 0:
            time.sleep(wait)
        item = k % len(bodies)
        start = time.perf_counter()
        try:
            response: httpx.Response | Exception = http.post(
                "/v1/decisions", content=bodies[item], headers=_HEADERS
            )
        except httpx.HTTPError as exc:
            response = exc
        tally.record(item, time.perf_counter() - start, response)


def _phase(
    name: str,
    clients: Sequence[httpx.Client | httpx.AsyncClient],
    bodies: list[bytes],
    limits: tuple[int, float, float | None],
    answers: dict[int, Any],
    sampler: MemorySampler | None,
) -> PhaseResult:
    """Run every client until ``limits`` = (requests, seconds, rate or None) is reached."""
    cpu0 = time.process_time()
    tree0, main0 = sampler.cpu_seconds() if sampler else (0.0, 0.0)
    machine0 = machine_busy()
    tally = _Tally(*limits, answers)
    async_clients = [c for c in clients if isinstance(c, httpx.AsyncClient)]
    if async_clients:

        async def together() -> None:
            await asyncio.gather(*(_async_client(c, bodies, tally) for c in async_clients))

        asyncio.get_event_loop().run_until_complete(together())
    else:
        threads = [
            threading.Thread(target=_thread_client, args=(c, bodies, tally))
            for c in clients
            if isinstance(c, httpx.Client)
        ]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    wall = time.perf_counter() - tally.t0
    cpu = time.process_time() - cpu0
    machine = machine_busy() - machine0
    tree1, main1 = sampler.cpu_seconds() if sampler else (0.0, 0.0)
    server, main = tree1 - tree0, main1 - main0
    ms = sorted(1000 * x for x in tally.latencies)
    # Without a request the phase ends at once: CPU shares of that instant (thousands of
    # per cent from timer granularity) and CPU per request mean nothing, so they stay None.
    measured = tally.sent > 0 and wall > 0
    share = 100 / wall if measured else None  # seconds in total -> % of one core
    per_request = 1000 / tally.sent if measured else None  # seconds in total -> ms/request
    served = sampler is not None and measured

    def scaled(seconds_total: float, factor: float | None, known: bool = True) -> float | None:
        return seconds_total * factor if factor is not None and known else None

    result = PhaseResult(
        name=name,
        requests=tally.sent,
        wall_s=wall,
        rate_rps=tally.sent / wall if wall > 0 else 0.0,
        errors=dict(tally.errors),
        client_cpu_pct=scaled(cpu, share),
        server_cpu_pct=scaled(server, share, served),
        machine_cpu_pct=scaled(machine, share),
        other_cpu_pct=scaled(machine - cpu - server, share, served),
        client_ms_per_request=scaled(cpu, per_request),
        server_main_ms_per_request=scaled(main, per_request, served),
        server_workers_ms_per_request=scaled(server - main, per_request, served),
        target_rate_rps=limits[2],
    )
    if ms:
        result.p50_ms, result.p99_ms, result.max_ms = (
            _quantile(ms, 0.5),
            _quantile(ms, 0.99),
            ms[-1],
        )
    return result


def run_load(url: str, args: argparse.Namespace, pid: int | None) -> dict[str, Any]:
    """Warm up, then run the latency and the throughput phase; return the report."""
    bodies = build_bodies(args.nodes, args.seeds, args.options)
    answers: dict[int, Any] = {}
    sampler = MemorySampler(pid, args.interval) if pid is not None else None
    # One connection per client, opened once: keep-alive across the phases, and the
    # clients' set-up cost (an SSL context each, even for http) stays out of the timings.
    kind = httpx.AsyncClient if args.mode == "asyncio" else httpx.Client
    clients: list[httpx.Client | httpx.AsyncClient] = [
        kind(base_url=url, timeout=30.0, trust_env=False, limits=_LIMITS)
        for _ in range(args.clients)
    ]
    loop = asyncio.new_event_loop()
    asyncio.set_event_loop(loop)
    try:
        with sampler or contextlib.nullcontext():
            common = (clients, bodies)
            warm = _phase("warm-up", *common, (args.warmup, args.seconds, None), answers, sampler)
            steady_from = sampler.elapsed() if sampler else 0.0
            latency = _phase(
                "latency", *common, (args.requests, args.seconds, args.rate), answers, sampler
            )
            throughput = _phase(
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
        checks["memory flat"] = rss["steady_growth_mib"] < max(4.0, 0.01 * rss["steady_start_mib"])
    return {
        "run": run_record("benchmarks.load", vars(args)),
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
    cols = ("phase", "requests", "wall s", "req/s", "p50 ms", "p99 ms", "max ms", "errors",
            "client CPU %", "server CPU %", "machine CPU %", "other CPU %",
            "CPU ms/req client", "server main", "workers")  # fmt: skip
    print(" | ".join(cols))

    def num(value: float | None, digits: int = 0) -> str:
        return "-" if value is None else f"{value:.{digits}f}"

    for p in report["phases"]:
        row = (p["name"], p["requests"], f"{p['wall_s']:.2f}", f"{p['rate_rps']:.0f}",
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
    add("--out", type=Path, help="write the report as JSON here")
    args = parser.parse_args(argv)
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
