"""The worker side of the solver pool: handing calls to worker processes, reading their
replies, and replacing the workers that die or are killed.

:class:`WorkerSlots` holds the pool's state (the warm workers, the free ones, the line of
waiting calls) and everything the event loop calls back; :class:`service.pool.SolverPool`
builds on it with the public life cycle (``start``, ``stop``) and ``run``. Every method
here runs on the event loop's thread, in callbacks or tasks that never wait between
reading and changing the state, so no lock is needed.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import pickle
from collections import deque
from collections.abc import Callable
from multiprocessing.context import ForkServerContext, SpawnContext
from typing import Any

from .pool_process import Job, Worker, reap, start_process
from .pool_worker import ERROR, READY, PoolBusy, PoolError, Reply, WorkerCrashed

__all__ = ["WorkerSlots"]

logger = logging.getLogger("service.pool")

_RESPAWN_DELAYS = (0.1, 0.5, 1.0, 2.0, 5.0)  # back-off while replacements keep failing


class WorkerSlots:
    """A fixed number of worker slots, their line of waiting calls and their replacement.

    Parameters
    ----------
    size : int
        Number of slots.
    max_queue : int
        Calls allowed to wait for a slot.
    ctx : multiprocessing context
        Where worker processes come from ("forkserver" or "spawn").
    warmup : callable or None
        Run by every new worker before it takes calls.
    warmup_timeout : float
        Seconds a new worker may take to warm up.
    """

    def __init__(
        self,
        size: int,
        max_queue: int,
        ctx: ForkServerContext | SpawnContext,
        warmup: Callable[[], object] | None,
        warmup_timeout: float,
    ) -> None:
        self._size = size
        self._max_queue = max_queue
        self._ctx = ctx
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
        """Slots whose worker is being replaced (0 before the pool has started)."""
        return self._size - len(self._workers) if self._running and self._warm else 0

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
