"""A bounded pool of warm solver processes with hard deadlines, driven from asyncio.

Each slot is one long-lived worker process joined to the server by a duplex pipe. A call
pickles ``(fn, args)`` at once (so a pickling error is the caller's), writes it to a free
worker or puts it in a bounded first-come-first-served line (:class:`PoolBusy` when full),
and awaits a future. The event loop watches every pipe with ``loop.add_reader``: when a
reply arrives the callback resolves the future and writes the next queued call to the same
worker right there, so a worker never idles while the loop is busy with other requests, and
no thread sits on the hot path. Measured on the 2-core machine (no-op function, one caller
at a time): round trip median 0.09-0.10 ms, p99 0.16-0.25 ms; 8 concurrent callers on 2
workers reach about 30 000 calls/s.

The deadline covers the whole call, waiting included. When it passes, a queued call is
dropped; a running one has its worker terminated (SIGTERM, SIGKILL after a grace second)
and replaced in the background, as is a worker that dies by itself (the pipe reports EOF).
Workers start from multiprocessing's fork server, which imports the ``preload`` modules
(``solvers``, ``cvxpy``, ``service.tasks``) once, so a replacement is a fork plus the
warm-up: about 0.3 s from the crash until the slot serves again, against 1.1-1.2 s with
"spawn". Most of that is numba loading its cached kernels on the first decision, after the
fork: the fork server stays a plain importer, never a process that has run a solver.

The worker loop, the reply protocol and the exceptions live in :mod:`service.pool_worker`
(re-exported here), the process handles in :mod:`service.pool_process`. As with any
"spawn"/"forkserver" program, a script that starts a pool must guard its entry point with
``if __name__ == "__main__":``.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import math
import multiprocessing
import os
import pickle
from collections import deque
from collections.abc import Callable, Sequence
from multiprocessing.context import ForkServerContext, SpawnContext
from typing import Any, TypeVar

from .pool_process import (
    Job,
    RemoteTraceback,
    Worker,
    own_helpers,
    reap,
    start_process,
    stop_helpers,
)
from .pool_worker import (
    ERROR,
    OK,
    READY,
    DeadlineExceeded,
    PoolBusy,
    PoolError,
    Reply,
    WorkerCrashed,
    warm_up,
)

__all__ = [
    "DeadlineExceeded",
    "PoolBusy",
    "PoolError",
    "SolverPool",
    "WorkerCrashed",
    "warm_up",
]

T = TypeVar("T")
logger = logging.getLogger(__name__)

_RESPAWN_DELAYS = (0.1, 0.5, 1.0, 2.0, 5.0)  # back-off while replacements keep failing


class SolverPool:
    """A fixed number of warm solver processes behind an asyncio front.

    Parameters
    ----------
    size : int
        Number of worker processes (solver slots), at least 1.
    max_queue : int
        Calls allowed to wait for a slot; :meth:`run` raises :class:`PoolBusy` at once when
        ``waiting >= max_queue``.
    start_method : {"forkserver", "spawn"}
        How workers start; the fork server (default) replaces a worker about four times
        faster (see the module notes).
    preload : sequence of str
        Modules the fork server imports once for all workers.
    warmup : callable or None
        Module-level function every new worker runs before it takes calls
        (default :func:`warm_up`).
    warmup_timeout : float
        Seconds a new worker may take to warm up before it counts as failed.

    Examples
    --------
    >>> import asyncio, operator
    >>> async def demo() -> int:
    ...     pool = SolverPool(1, max_queue=4, warmup=None)
    ...     await pool.start()
    ...     try:
    ...         return await pool.run(operator.add, 2, 3, deadline=10.0)
    ...     finally:
    ...         await pool.stop()
    >>> asyncio.run(demo())
    5
    """

    def __init__(
        self,
        size: int,
        max_queue: int,
        *,
        start_method: str = "forkserver",
        preload: Sequence[str] = ("solvers", "cvxpy", "service.tasks"),
        warmup: Callable[[], object] | None = warm_up,
        warmup_timeout: float = 120.0,
    ) -> None:
        if size < 1:
            raise ValueError(f"size must be at least 1, got {size}")
        if max_queue < 0:
            raise ValueError(f"max_queue must be non-negative, got {max_queue}")
        if start_method not in ("forkserver", "spawn"):
            raise ValueError(f"start_method must be 'forkserver' or 'spawn', got {start_method!r}")
        self._size = size
        self._max_queue = max_queue
        self._ctx: ForkServerContext | SpawnContext = (
            multiprocessing.get_context("forkserver")
            if start_method == "forkserver"
            else multiprocessing.get_context("spawn")
        )
        self._preload = [*preload, __name__]
        self._warmup = warmup
        self._warmup_timeout = warmup_timeout
        self._loop: asyncio.AbstractEventLoop | None = None
        self._workers: set[Worker] = set()  # alive and warm
        self._free: deque[Worker] = deque()
        self._queue: deque[Job] = deque()
        self._tasks: set[asyncio.Future[Any]] = set()  # replacements and reaping
        self._failing = 0  # replacements that failed at least once and have not recovered
        self._running = False
        self._warm = False
        self._own_helpers = (False, False)  # (fork server, resource tracker) launched by us

    @property
    def size(self) -> int:
        """Number of solver slots."""
        return self._size

    @property
    def busy(self) -> int:
        """Slots running a call now."""
        return sum(1 for w in self._workers if w.job is not None)

    @property
    def waiting(self) -> int:
        """Calls waiting for a free slot."""
        return len(self._queue)

    @property
    def idle(self) -> int:
        """Free warm slots: a call made now (before the next ``await``) goes straight to one."""
        return len(self._free)

    @property
    def replacing(self) -> int:
        """Slots whose worker is being replaced (0 before :meth:`start` completes)."""
        return self._size - len(self._workers) if self._running and self._warm else 0

    @property
    def ready(self) -> bool:
        """True from a completed :meth:`start` until :meth:`stop` while some slot can take a
        call (not while every worker is being replaced) and no replacement keeps failing.

        A replacement takes about 0.3-0.5 s; with other slots warm the pool still serves,
        so a readiness probe should not take the server out of rotation for it.
        """
        if not (self._running and self._warm) or self._failing:
            return False
        return self.replacing < self._size

    @property
    def pids(self) -> tuple[int, ...]:
        """Process ids of the live, warm workers (for diagnostics and tests)."""
        return tuple(sorted(w.pid for w in self._workers))

    # -- life cycle ----------------------------------------------------------------------

    async def start(self) -> None:
        """Start ``size`` workers and wait until every one is warm.

        Raises
        ------
        PoolError
            If the pool already runs, or a worker fails to start or to warm up (the pool is
            then stopped again).
        """
        if self._running:
            raise PoolError("the solver pool is already running")
        self._loop = asyncio.get_running_loop()
        self._own_helpers = own_helpers(self._ctx)
        if isinstance(self._ctx, ForkServerContext):
            self._ctx.set_forkserver_preload(self._preload)
        self._running = True
        results = await asyncio.gather(
            *(self._spawn() for _ in range(self._size)), return_exceptions=True
        )
        errors = [r for r in results if isinstance(r, BaseException)]
        if errors:
            await self.stop()
            raise PoolError(f"{len(errors)} of {self._size} solver workers failed") from errors[0]
        for worker in results:
            assert isinstance(worker, Worker)
            self._release(worker)
        self._warm = True

    async def stop(self) -> None:
        """Stop every worker; calls still waiting or running raise :class:`PoolError`.

        Also stops multiprocessing's fork server and resource tracker when this pool's
        :meth:`start` launched them, so that no child process outlives the pool.
        """
        self._running = False
        self._warm = False
        stopped = PoolError("the solver pool stopped")
        jobs = [*self._queue, *(w.job for w in self._workers if w.job is not None)]
        self._queue.clear()
        for job in jobs:
            if not job.future.done():
                job.future.set_exception(stopped)
        for task in self._tasks:
            task.cancel()
        for worker in list(self._workers):
            self._discard(worker, replace=False)
        while self._tasks:
            await asyncio.gather(*self._tasks, return_exceptions=True)
        self._free.clear()
        own, self._own_helpers = self._own_helpers, (False, False)
        await stop_helpers(own)

    # -- calls ---------------------------------------------------------------------------

    async def run(self, fn: Callable[..., T], *args: Any, deadline: float) -> T:
        """Run ``fn(*args)`` in a free worker and return its result.

        Parameters
        ----------
        fn : callable
            A module-level (picklable) function; its arguments and result must pickle.
        *args
            Positional arguments of ``fn``.
        deadline : float
            Seconds from this call until the result must be back, waiting included.

        Returns
        -------
        object
            What ``fn`` returned.

        Raises
        ------
        PoolBusy
            At once, when every slot is busy and ``max_queue`` calls already wait.
        DeadlineExceeded
            When the result is not back in time (a running worker is killed and replaced).
        WorkerCrashed
            When the worker died during the call (it is replaced).
        PoolError
            When the pool is not running or stops during the call.
        Exception
            Whatever ``fn`` raised, re-raised here with the worker's traceback as cause, or
            the error pickling ``fn`` and ``args`` raised.
        """
        if not (deadline > 0 and math.isfinite(deadline)):
            raise ValueError(f"deadline must be a positive number of seconds, got {deadline}")
        if not self._running or self._loop is None:
            raise PoolError("the solver pool is not running")
        end = self._loop.time() + deadline
        job = Job(pickle.dumps((fn, args), pickle.HIGHEST_PROTOCOL), self._loop.create_future())
        sent = False
        while self._free and not sent:
            sent = self._send(self._free.popleft(), job)
        if not sent:
            if len(self._queue) >= self._max_queue:
                raise self._busy()
            self._queue.append(job)
        try:
            async with asyncio.timeout_at(end):
                kind, payload, remote_tb = await job.future
        except TimeoutError:
            ran = job.worker is not None
            self._abandon(job, "its deadline passed")
            message = f"no result within the deadline of {deadline:g} s"
            raise DeadlineExceeded(message, ran) from None
        except asyncio.CancelledError:
            self._abandon(job, "its caller was cancelled")
            raise
        if kind == OK:
            return payload
        if remote_tb:
            payload.__cause__ = RemoteTraceback(remote_tb)
        raise payload

    def _busy(self) -> PoolBusy:
        """Why a call finds no slot and no room in line."""
        if not self._warm:  # the slots are not busy: they are not up yet
            ready = len(self._workers)
            return PoolBusy(f"the solver pool is starting ({ready} of {self._size} workers warm)")
        if self.replacing:  # a slot is down, not busy: say so (it is back in ~0.3 s)
            return PoolBusy(
                f"{self.busy} of {self._size} solver slots are busy and {self.replacing}"
                f" being replaced; {self.waiting} calls wait"
            )
        return PoolBusy(f"all {self._size} solver slots are busy and {self.waiting} calls wait")

    def _send(self, worker: Worker, job: Job) -> bool:
        """Give ``job`` to the idle ``worker``; False (the job untouched) if it has died."""
        # An idle worker's pipe is readable only at its EOF: it died since its last reply,
        # and the event loop has not yet run the callback that says so. Without this look
        # the call went to the dead worker and came back as a crash of its own.
        if worker.conn.poll():
            self._lost(worker)
            return False
        job.worker, worker.job = worker, job
        try:
            worker.conn.send_bytes(job.payload)
        except OSError:  # it died just now
            self._lost(worker)
        return True

    def _abandon(self, job: Job, why: str) -> None:
        """Give up ``job``: drop it from the line, or kill the worker still running it."""
        if job.worker is None:
            with contextlib.suppress(ValueError):
                self._queue.remove(job)
        elif job.worker.job is job:
            logger.warning("replacing solver worker %d: %s", job.worker.pid, why)
            self._discard(job.worker)

    # -- worker management ---------------------------------------------------------------

    def _on_readable(self, worker: Worker) -> None:
        """Called by the event loop when a reply (or EOF) is in ``worker``'s pipe."""
        try:
            data = worker.conn.recv_bytes()
        except (EOFError, OSError):
            self._lost(worker)
            return
        try:
            reply: Reply = pickle.loads(data)
        except Exception as exc:  # the whole message was read, so the pipe stays in step
            reply = (ERROR, PoolError(f"the worker's reply could not be read: {exc!r}"), "")
        job, worker.job = worker.job, None
        if job is not None and not job.future.done():
            job.future.set_result(reply)
        if worker in self._workers:  # else it is still warming up: _spawn takes over
            self._release(worker)

    def _release(self, worker: Worker) -> None:
        """Give ``worker`` the first waiting call at once (no task switch), or mark it free."""
        while self._queue and not worker.gone:
            job = self._queue.popleft()
            if not job.future.done():
                if not self._send(worker, job):
                    self._queue.appendleft(job)  # its turn stays; the worker is replaced
                return
        if not worker.gone:
            self._free.append(worker)

    def _lost(self, worker: Worker) -> None:
        job, worker.job = worker.job, None
        if job is not None and not job.future.done():
            code = worker.proc.exitcode  # often not known yet: the pipe closes first
            how = "its pipe closed" if code is None else f"exit code {code}"
            job.future.set_exception(WorkerCrashed(f"solver worker {worker.pid} died ({how})"))
        if worker in self._workers:
            logger.warning("solver worker %d died; replacing it", worker.pid)
        self._discard(worker)

    def _discard(self, worker: Worker, replace: bool = True) -> None:
        """Forget ``worker``, kill and reap it in the background, start a replacement."""
        if worker.gone:
            return
        worker.gone = True
        assert self._loop is not None
        self._loop.remove_reader(worker.fd)
        worker.conn.close()
        with contextlib.suppress(ValueError):
            self._free.remove(worker)
        member = worker in self._workers
        self._workers.discard(worker)
        with contextlib.suppress(ValueError):  # ValueError: the process object is closed
            worker.proc.terminate()  # free the core now; reap escalates to SIGKILL
        self._background(asyncio.to_thread(reap, worker.proc))
        if replace and member and self._running:
            self._background(self._replace())

    def _background(self, coro: Any) -> None:
        task = asyncio.ensure_future(coro)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)

    async def _replace(self) -> None:
        failed = False
        attempt = 0
        try:
            while self._running:
                try:
                    worker = await self._spawn()
                except PoolError as exc:
                    if not failed:
                        failed = True
                        self._failing += 1
                    delay = _RESPAWN_DELAYS[min(attempt, len(_RESPAWN_DELAYS) - 1)]
                    attempt += 1
                    logger.error("replacing a solver worker failed (%s); retry in %g s", exc, delay)
                    await asyncio.sleep(delay)
                    continue
                self._release(worker)
                return
        finally:
            if failed:
                self._failing -= 1

    async def _spawn(self) -> Worker:
        """Start one worker and wait for its warm-up; raise PoolError if it fails."""
        loop = asyncio.get_running_loop()
        proc, conn = await start_process(self._ctx, self._warmup)
        warm = Job(b"", loop.create_future())
        worker = Worker(proc, conn, warm)
        loop.add_reader(worker.fd, self._on_readable, worker)
        # uvloop's add_reader (uvicorn's default loop when uvloop is installed) makes the pipe
        # non-blocking, and a message longer than the socket buffer (about 200 kB) then fails
        # half-written with BlockingIOError. Messages are whole pickles read or written at
        # once, to or from a worker that waits for them, so blocking mode costs no latency.
        os.set_blocking(worker.fd, True)
        try:
            async with asyncio.timeout(self._warmup_timeout):
                kind, payload, remote_tb = await warm.future
        except BaseException as exc:
            self._discard(worker, replace=False)
            if isinstance(exc, TimeoutError | PoolError):
                raise PoolError(f"solver worker {worker.pid} did not warm up: {exc}") from exc
            raise
        if kind != READY or not self._running or worker.gone:
            # gone: it died between its READY and now; counted as warm, its slot was lost
            self._discard(worker, replace=False)
            why = f"failed its warm-up: {payload!r}\n{remote_tb}" if kind != READY else "stopped"
            if kind == READY and self._running:
                why = "died right after its warm-up"
            raise PoolError(f"solver worker {worker.pid} {why}")
        self._workers.add(worker)
        return worker
