"""Server-side handles of the solver pool's worker processes.

:class:`SolverPool <service.pool.SolverPool>` keeps one :class:`Worker` per slot and one
:class:`Job` per call; this module starts a worker process (:func:`start_process`), reaps
one (:func:`reap`), and deals with multiprocessing's per-process helpers (the fork server
and the resource tracker), which a pool stops again when it was the one to launch them.

Examples
--------
>>> from multiprocessing import get_context
>>> own_helpers(get_context("spawn"))[0]  # no fork server with "spawn"
False
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import multiprocessing.forkserver as mp_forkserver
import multiprocessing.resource_tracker as mp_tracker
import os
from collections.abc import Callable
from multiprocessing.connection import Connection
from multiprocessing.context import ForkServerContext, SpawnContext
from multiprocessing.process import BaseProcess

from .pool_worker import PoolError, Reply, worker_main

__all__ = [
    "Job",
    "RemoteTraceback",
    "Worker",
    "own_helpers",
    "reap",
    "start_process",
    "stop_helpers",
]

logger = logging.getLogger(__name__)

_KILL_GRACE = 1.0  # seconds between SIGTERM and SIGKILL


class RemoteTraceback(Exception):
    """Carries the worker-side traceback as the ``__cause__`` of a re-raised exception."""

    def __init__(self, text: str) -> None:
        super().__init__(text)
        self.text = text

    def __str__(self) -> str:
        return "\n" + self.text


class Job:
    """One call: its pickled request, the future of its reply, the worker running it."""

    __slots__ = ("future", "payload", "worker")

    def __init__(self, payload: bytes, future: asyncio.Future[Reply]) -> None:
        self.payload = payload
        self.future = future
        self.worker: Worker | None = None


class Worker:
    """One worker process, its end of the pipe and the job it runs (or its warm-up)."""

    __slots__ = ("conn", "fd", "gone", "job", "pid", "proc")

    def __init__(self, proc: BaseProcess, conn: Connection, job: Job) -> None:
        self.proc = proc
        self.conn = conn
        self.fd = conn.fileno()
        self.pid = proc.pid or 0
        self.job: Job | None = job
        self.gone = False


def reap(proc: BaseProcess) -> None:
    """Terminate ``proc`` (SIGKILL after the grace period) and wait for it (blocking)."""
    if proc.is_alive():
        proc.terminate()
        proc.join(_KILL_GRACE)
    if proc.is_alive():
        proc.kill()
    proc.join()
    proc.close()


async def start_process(
    ctx: ForkServerContext | SpawnContext, warmup: Callable[[], object] | None
) -> tuple[BaseProcess, Connection]:
    """Start one worker process running :func:`~service.pool_worker.worker_main`.

    Returns the process and the server's end of its pipe; the worker is not warm yet (its
    READY reply is still to come). Raises PoolError if the process does not start.
    """
    loop = asyncio.get_running_loop()
    conn, child_conn = ctx.Pipe(duplex=True)
    proc = ctx.Process(
        target=worker_main,
        args=(child_conn, os.getpid(), warmup),
        name="topoctl-solver",
        daemon=True,
    )
    # Process.start blocks (the fork server's first start imports the preload list).
    started = loop.run_in_executor(None, proc.start)
    try:
        await asyncio.shield(started)
    except BaseException as exc:
        if isinstance(exc, asyncio.CancelledError):
            with contextlib.suppress(BaseException):
                await started  # it cannot be cancelled; let it finish, then undo it
                await asyncio.to_thread(reap, proc)
        child_conn.close()
        conn.close()
        if isinstance(exc, Exception):
            raise PoolError(f"could not start a solver worker: {exc!r}") from exc
        raise
    child_conn.close()
    return proc, conn


def own_helpers(ctx: ForkServerContext | SpawnContext) -> tuple[bool, bool]:
    """Whether starting workers from ``ctx`` now launches (fork server, resource tracker).

    multiprocessing keeps one of each per process; a pool notes whether it launches them,
    so that its ``stop()`` leaves no child process behind.
    """
    server = getattr(mp_forkserver, "_forkserver", None)
    tracker = getattr(mp_tracker, "_resource_tracker", None)
    return (
        isinstance(ctx, ForkServerContext) and getattr(server, "_forkserver_pid", 0) is None,
        getattr(tracker, "_fd", 0) is None,
    )


async def stop_helpers(own: tuple[bool, bool]) -> None:
    """Stop the fork server and/or the resource tracker (as flagged by ``own``)."""
    own_server, own_tracker = own
    for mine, helper in (
        (own_server, getattr(mp_forkserver, "_forkserver", None)),
        (own_tracker, getattr(mp_tracker, "_resource_tracker", None)),
    ):
        stop_helper = getattr(helper, "_stop", None)
        if mine and stop_helper is not None:
            # Each waits for its process, which ends once every worker has exited.
            try:
                await asyncio.wait_for(asyncio.to_thread(stop_helper), timeout=10.0)
            except TimeoutError:
                logger.warning("a multiprocessing helper process did not stop in 10 s")
