"""One measured phase of the load command: clients, their shared schedule and tally.

A phase sends ``requests`` bodies over every client until its count or its seconds run out,
paced at a total rate or back to back, and reports latencies, errors and the CPU of the
clients, the server and the machine (see :mod:`benchmarks.load`).
"""

from __future__ import annotations

import asyncio
import itertools
import json
import math
import statistics
import threading
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import httpx

from .procstats import MemorySampler, machine_busy

__all__ = ["LIMITS", "PhaseResult", "run_phase"]

_ACCEPTED = ("OPTIMAL", "FEASIBLE")
# one connection per client: its latencies are then the server's, not a pool's queue
LIMITS = httpx.Limits(max_connections=1, max_keepalive_connections=1)


@dataclass
class PhaseResult:
    """What one phase measured (latencies in milliseconds)."""

    name: str
    requests: int = 0  # sent
    good: int = 0  # good answers (see _Tally.record); the latencies and the rate are theirs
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
    """The median for q = 0.5 (the mean of the two middle values for an even count), else
    the nearest-rank quantile (the smallest value with at least q of the values at or
    below it)."""
    if q == 0.5:
        return float(statistics.median(sorted_ms))
    return sorted_ms[max(0, math.ceil(q * len(sorted_ms)) - 1)]


class _Tally:
    """Latencies and errors of one phase; the schedule shared by its clients."""

    def __init__(
        self, requests: int, seconds: float, rate: float | None, answers: dict[int, Any]
    ) -> None:
        self.requests, self.seconds, self.rate, self.answers = requests, seconds, rate, answers
        self.latencies: list[float] = []  # of the good answers only
        self.errors: Counter[str] = Counter()
        self.sent = 0
        self.good = 0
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
        if self.rate is not None and k / self.rate >= self.seconds:
            return None  # its turn would come after the phase's end: a paced phase stops too
        wait = 0.0 if self.rate is None else self.t0 + k / self.rate - time.perf_counter()
        return k, max(wait, 0.0)

    def record(self, item: int, latency: float, response: httpx.Response | Exception) -> None:
        """Count one answer (or transport error) to body ``item``: a good answer (200, an
        accepted status, the same decision as the first good answer to the body) adds its
        latency; anything else is one error, under its first reason."""
        why, decision = _read(response)
        answer = None if decision is None else tuple(json.dumps(decision.get(k)) for k in _ANSWER)
        with self._lock:
            self.sent += 1
            if answer is not None and self.answers.setdefault(item, answer) != answer:
                why = "differs from the first answer"
            if why is not None:
                self.errors[why] += 1
                return
            self.good += 1
            self.latencies.append(latency)


def _read(response: httpx.Response | Exception) -> tuple[str | None, dict[str, Any] | None]:
    """(why the answer is no good answer, None) or (None, the decision it carries)."""
    if isinstance(response, Exception):
        return type(response).__name__, None
    if response.status_code != 200:
        return f"http {response.status_code}", None
    try:
        decision = response.json()
    except ValueError:
        return "a 200 whose body is not JSON", None
    if not isinstance(decision, dict):
        return "a 200 whose body is no decision", None
    if decision.get("status") not in _ACCEPTED:
        return f"status {decision.get('status')}", None
    return None, decision


_ANSWER = ("deleted_links", "added_links", "central_node", "fallback_central_node")
_HEADERS = {"content-type": "application/json"}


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


def run_phase(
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
        good=tally.good,
        wall_s=wall,
        rate_rps=tally.good / wall if wall > 0 else 0.0,  # good answers: a 503 is no work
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
