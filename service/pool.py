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
(re-exported here), the process handles in :mod:`service.pool_process`, the hand-over of
calls to workers and their replacement in :mod:`service.pool_slots`. As with any
"spawn"/"forkserver" program, a script that starts a pool must guard its entry point with
``if __name__ == "__main__":``.
"""

from __future__ import annotations

import asyncio
import math
import multiprocessing
import pickle
from collections.abc import Callable, Sequence
from multiprocessing.context import ForkServerContext, SpawnContext
from typing import Any, TypeVar

from .pool_process import Job, RemoteTraceback, Worker, own_helpers, stop_helpers
from .pool_slots import WorkerSlots
from .pool_worker import (
    OK,
    DeadlineExceeded,
    PoolBusy,
    PoolError,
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


class SolverPool(WorkerSlots):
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
        ctx: ForkServerContext | SpawnContext = (
            multiprocessing.get_context("forkserver")
            if start_method == "forkserver"
            else multiprocessing.get_context("spawn")
        )
        super().__init__(size, max_queue, ctx, warmup, warmup_timeout)
        self._preload = [*preload, __name__]
        self._own_helpers = (False, False)  # (fork server, resource tracker) launched by us

    @property
    def size(self) -> int:
        """Number of solver slots."""
        return self._size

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
            At once, when every slot is busy and ``max_queue`` calls already wait, or while
            :meth:`start` has not finished warming the workers.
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
        if not self._warm:  # in line, a call would spend its deadline on the warm-up
            raise self._busy()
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
