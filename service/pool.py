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
Workers start from multiprocessing's fork server, which imports ``solvers`` and ``cvxpy``
once, so a replacement is a fork plus the warm-up: about 0.3 s from the crash until the
slot serves again, against 1.1-1.2 s with "spawn" (a new interpreter re-imports numpy,
scipy, numba, cvxpy). Most of the remaining time is numba loading its cached kernels on the
first decision, which happens after the fork: the fork server stays a plain importer, never
a process that has run a solver. The first start costs the same (about 1.2 s) either way.

Workers ignore SIGINT (the server owns Ctrl-C and stops the pool), exempt the libraries'
objects from the garbage collector after warm-up (a full collection over them costs
~50 ms), and exit by themselves when the server process ends, even mid-solve (a pidfd
watched by a thread). As with any "spawn"/"forkserver" program, a script that starts a
pool must guard its entry point with ``if __name__ == "__main__":``.
"""

from __future__ import annotations

import asyncio
import contextlib
import gc
import logging
import math
import multiprocessing
import multiprocessing.forkserver as mp_forkserver
import multiprocessing.resource_tracker as mp_tracker
import os
import pickle
import select
import signal
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection
from multiprocessing.context import ForkServerContext, SpawnContext
from multiprocessing.process import BaseProcess
from typing import Any, TypeVar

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

_OK, _ERROR, _READY = 0, 1, 2
_KILL_GRACE = 1.0  # seconds between SIGTERM and SIGKILL
_RESPAWN_DELAYS = (0.1, 0.5, 1.0, 2.0, 5.0)  # back-off while replacements keep failing
_Reply = tuple[int, Any, str]


class PoolError(RuntimeError):
    """The pool could not run the call (base class of the pool's own errors)."""


class PoolBusy(PoolError):
    """Every solver slot is busy and the waiting line is full: retry later."""


class DeadlineExceeded(PoolError):
    """No result within the hard deadline; the worker running the call was replaced."""


class WorkerCrashed(PoolError):
    """The worker process died while running the call; it was replaced."""


class _RemoteTraceback(Exception):
    """Carries the worker-side traceback as the ``__cause__`` of a re-raised exception."""

    def __init__(self, text: str) -> None:
        super().__init__(text)
        self.text = text

    def __str__(self) -> str:
        return "\n" + self.text


def warm_up() -> None:
    """Import the decision core and run one tiny greedy decision.

    Loads the cached numba kernels and cvxpy in the worker so that the first real request
    is as fast as the others.

    Examples
    --------
    >>> warm_up()
    """
    import cvxpy  # noqa: F401

    import solvers
    from solvers.examples import random_problem

    solvers.decide(random_problem(8, seed=0)[0], "greedy")


# ----------------------------------------------------------------------------- worker side


def _exit_with_parent(parent_pid: int) -> None:
    """Exit at once when ``parent_pid`` ends, even while the main thread is solving."""
    try:
        fd = os.pidfd_open(parent_pid)
    except ProcessLookupError:
        os._exit(0)
    except OSError:  # no pidfd (old kernel or filtered syscall): poll the pid instead
        fd = -1

    def watch() -> None:
        if fd >= 0:
            select.select([fd], [], [])
        else:
            # Not os.getppid(): under the fork server the parent is the fork server, which
            # itself lives as long as any worker does.
            with contextlib.suppress(ProcessLookupError):
                while True:
                    os.kill(parent_pid, 0)
                    time.sleep(0.5)
        os._exit(0)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _portable(exc: BaseException) -> BaseException:
    """``exc`` if it survives a pickle round trip, else a PoolError describing it."""
    try:
        pickle.loads(pickle.dumps(exc))
    except Exception:
        return PoolError(f"{type(exc).__name__}: {exc} (the exception could not be pickled)")
    return exc


def _worker_main(conn: Connection, parent_pid: int, warmup: Callable[[], object] | None) -> None:
    """Body of a worker process: warm up, then answer ``(fn, args)`` requests until told."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _exit_with_parent(parent_pid)
    try:
        if warmup is not None:
            warmup()
    except BaseException as exc:
        conn.send((_ERROR, _portable(exc), traceback.format_exc()))
        return
    # The imported libraries hold a few hundred thousand long-lived objects; a full
    # collection that scans them takes ~50 ms, a latency spike. Exempt them from the GC.
    gc.collect()
    gc.freeze()
    conn.send((_READY, os.getpid(), ""))
    while True:
        try:
            request = conn.recv()
        except (EOFError, OSError):
            return  # the server closed its end
        except BaseException as exc:  # the request arrived whole but did not unpickle here
            conn.send((_ERROR, _portable(exc), traceback.format_exc()))
            continue
        if request is None:
            return
        fn, args = request
        try:
            reply: _Reply = (_OK, fn(*args), "")
        except BaseException as exc:
            reply = (_ERROR, _portable(exc), traceback.format_exc())
        try:
            conn.send(reply)
        except OSError:
            return  # the server is gone
        except Exception as exc:  # pickling fails before anything is written
            error = PoolError(f"the result of {fn!r} could not be pickled: {exc!r}")
            conn.send((_ERROR, error, traceback.format_exc()))


# ----------------------------------------------------------------------------- server side


class _Job:
    """One call: its pickled request, the future of its reply, the worker running it."""

    __slots__ = ("future", "payload", "worker")

    def __init__(self, payload: bytes, future: asyncio.Future[_Reply]) -> None:
        self.payload = payload
        self.future = future
        self.worker: _Worker | None = None


class _Worker:
    """One worker process, its end of the pipe and the job it runs (or its warm-up)."""

    __slots__ = ("conn", "fd", "gone", "job", "pid", "proc")

    def __init__(self, proc: BaseProcess, conn: Connection, job: _Job) -> None:
        self.proc = proc
        self.conn = conn
        self.fd = conn.fileno()
        self.pid = proc.pid or 0
        self.job: _Job | None = job
        self.gone = False


def _reap(proc: BaseProcess) -> None:
    """Terminate ``proc`` (SIGKILL after the grace period) and wait for it (blocking)."""
    if proc.is_alive():
        proc.terminate()
        proc.join(_KILL_GRACE)
    if proc.is_alive():
        proc.kill()
    proc.join()
    proc.close()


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
        preload: Sequence[str] = ("solvers", "cvxpy"),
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
        self._workers: set[_Worker] = set()  # alive and warm
        self._free: deque[_Worker] = deque()
        self._queue: deque[_Job] = deque()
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
    def ready(self) -> bool:
        """True from a completed :meth:`start` until :meth:`stop`, unless replacements fail."""
        return self._running and self._warm and self._failing == 0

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
        # multiprocessing keeps one fork server and one resource tracker per process; note
        # whether we launch them, so that stop() leaves no child process behind.
        server = getattr(mp_forkserver, "_forkserver", None)
        tracker = getattr(mp_tracker, "_resource_tracker", None)
        forkserver = isinstance(self._ctx, ForkServerContext)
        self._own_helpers = (
            forkserver and getattr(server, "_forkserver_pid", 0) is None,
            getattr(tracker, "_fd", 0) is None,
        )
        if forkserver:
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
            assert isinstance(worker, _Worker)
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
        own_server, own_tracker = self._own_helpers
        self._own_helpers = (False, False)
        for own, helper in (
            (own_server, getattr(mp_forkserver, "_forkserver", None)),
            (own_tracker, getattr(mp_tracker, "_resource_tracker", None)),
        ):
            stop_helper = getattr(helper, "_stop", None)
            if own and stop_helper is not None:
                # Each waits for its process, which ends once every worker has exited.
                try:
                    await asyncio.wait_for(asyncio.to_thread(stop_helper), timeout=10.0)
                except TimeoutError:
                    logger.warning("a multiprocessing helper process did not stop in 10 s")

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
        job = _Job(pickle.dumps((fn, args), pickle.HIGHEST_PROTOCOL), self._loop.create_future())
        if self._free:
            self._send(self._free.popleft(), job)
        elif len(self._queue) >= self._max_queue:
            raise PoolBusy(f"all {self._size} solver slots are busy and {self.waiting} calls wait")
        else:
            self._queue.append(job)
        try:
            async with asyncio.timeout_at(end):
                kind, payload, remote_tb = await job.future
        except TimeoutError:
            self._abandon(job, "its deadline passed")
            raise DeadlineExceeded(f"no result within the deadline of {deadline:g} s") from None
        except asyncio.CancelledError:
            self._abandon(job, "its caller was cancelled")
            raise
        if kind == _OK:
            return payload
        if remote_tb:
            payload.__cause__ = _RemoteTraceback(remote_tb)
        raise payload

    def _send(self, worker: _Worker, job: _Job) -> None:
        job.worker, worker.job = worker, job
        try:
            worker.conn.send_bytes(job.payload)
        except OSError:  # the worker is gone and its EOF not yet seen
            self._lost(worker)

    def _abandon(self, job: _Job, why: str) -> None:
        """Give up ``job``: drop it from the line, or kill the worker still running it."""
        if job.worker is None:
            with contextlib.suppress(ValueError):
                self._queue.remove(job)
        elif job.worker.job is job:
            logger.warning("replacing solver worker %d: %s", job.worker.pid, why)
            self._discard(job.worker)

    # -- worker management ---------------------------------------------------------------

    def _on_readable(self, worker: _Worker) -> None:
        """Called by the event loop when a reply (or EOF) is in ``worker``'s pipe."""
        try:
            data = worker.conn.recv_bytes()
        except (EOFError, OSError):
            self._lost(worker)
            return
        try:
            reply: _Reply = pickle.loads(data)
        except Exception as exc:  # the whole message was read, so the pipe stays in step
            reply = (_ERROR, PoolError(f"the worker's reply could not be read: {exc!r}"), "")
        job, worker.job = worker.job, None
        if job is not None and not job.future.done():
            job.future.set_result(reply)
        if worker in self._workers:  # else it is still warming up: _spawn takes over
            self._release(worker)

    def _release(self, worker: _Worker) -> None:
        """Give ``worker`` the first waiting call at once (no task switch), or mark it free."""
        while self._queue and not worker.gone:
            job = self._queue.popleft()
            if not job.future.done():
                self._send(worker, job)
                return
        if not worker.gone:
            self._free.append(worker)

    def _lost(self, worker: _Worker) -> None:
        job, worker.job = worker.job, None
        if job is not None and not job.future.done():
            code = worker.proc.exitcode
            job.future.set_exception(
                WorkerCrashed(f"solver worker {worker.pid} died (exit code {code})")
            )
        if worker in self._workers:
            logger.warning("solver worker %d died; replacing it", worker.pid)
        self._discard(worker)

    def _discard(self, worker: _Worker, replace: bool = True) -> None:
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
            worker.proc.terminate()  # free the core now; _reap escalates to SIGKILL
        self._background(asyncio.to_thread(_reap, worker.proc))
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

    async def _spawn(self) -> _Worker:
        """Start one worker and wait for its warm-up; raise PoolError if it fails."""
        loop = asyncio.get_running_loop()
        conn, child_conn = self._ctx.Pipe(duplex=True)
        proc = self._ctx.Process(
            target=_worker_main,
            args=(child_conn, os.getpid(), self._warmup),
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
                    await asyncio.to_thread(_reap, proc)
            child_conn.close()
            conn.close()
            if isinstance(exc, Exception):
                raise PoolError(f"could not start a solver worker: {exc!r}") from exc
            raise
        child_conn.close()
        warm = _Job(b"", loop.create_future())
        worker = _Worker(proc, conn, warm)
        loop.add_reader(worker.fd, self._on_readable, worker)
        try:
            async with asyncio.timeout(self._warmup_timeout):
                kind, payload, remote_tb = await warm.future
        except BaseException as exc:
            self._discard(worker, replace=False)
            if isinstance(exc, TimeoutError | PoolError):
                raise PoolError(f"solver worker {worker.pid} did not warm up: {exc}") from exc
            raise
        if kind != _READY or not self._running:
            self._discard(worker, replace=False)
            why = f"failed its warm-up: {payload!r}\n{remote_tb}" if kind != _READY else "stopped"
            raise PoolError(f"solver worker {worker.pid} {why}")
        self._workers.add(worker)
        return worker
