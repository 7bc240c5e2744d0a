"""The worker side of the solver pool, and what both sides of the pipe share.

A worker process runs :func:`worker_main`: it warms up (imports the decision core, runs
one tiny decision), tells the server it is ready, then answers pickled ``(fn, args)``
requests one at a time with ``(kind, payload, traceback)`` replies until the server closes
the pipe or sends ``None``. The asyncio side that starts, feeds and replaces workers is
:mod:`service.pool`, which re-exports the exceptions defined here.

Workers ignore SIGINT (the server owns Ctrl-C and stops the pool), exempt the libraries'
objects from the garbage collector after warm-up (a full collection over them costs
~50 ms), and exit by themselves when the server process ends, even mid-solve (a pidfd
watched by a thread).

Examples
--------
>>> reply = (OK, 5, "")
>>> reply[0] == OK != ERROR
True
"""

from __future__ import annotations

import contextlib
import gc
import os
import pickle
import select
import signal
import threading
import time
import traceback
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any

__all__ = [
    "ERROR",
    "OK",
    "READY",
    "DeadlineExceeded",
    "PoolBusy",
    "PoolError",
    "Reply",
    "WorkerCrashed",
    "portable",
    "warm_up",
    "worker_main",
]

#: Kinds of reply: a result, an exception, the end of the warm-up (payload: the pid).
OK, ERROR, READY = 0, 1, 2

#: ``(kind, payload, worker traceback or "")``, the only message a worker sends.
Reply = tuple[int, Any, str]


class PoolError(RuntimeError):
    """The pool could not run the call (base class of the pool's own errors)."""


class PoolBusy(PoolError):
    """Every solver slot is busy and the waiting line is full: retry later."""


class DeadlineExceeded(PoolError):
    """No result within the hard deadline: the call left the line, or, when ``ran``, the
    worker running it was replaced."""

    def __init__(self, message: str, ran: bool = True) -> None:
        super().__init__(message)
        self.ran = ran


class WorkerCrashed(PoolError):
    """The worker process died while running the call; it was replaced."""


def warm_up() -> None:
    """Import the decision core and the service's tasks, and run one tiny decision.

    The decision goes through :func:`service.tasks.solve` (the path of every request), so
    that numba's cached kernels, cvxpy and the dict conversions are loaded before the
    first real request and it is as fast as the others. The exact methods' kernels are
    loaded too (compiled, on a machine whose numba cache is empty: 13.5 s measured, which
    a request would otherwise spend inside its hard deadline).

    Examples
    --------
    >>> warm_up()
    """
    from solvers.examples import random_problem
    from solvers.interchange import problem_to_dict
    from solvers.methods.solver_stack import load_solver_stack

    load_solver_stack()

    from . import tasks

    tasks.solve(problem_to_dict(random_problem(8, seed=0)[0]), "greedy", {})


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


def portable(exc: BaseException) -> BaseException:
    """``exc`` if it survives a pickle round trip, else a PoolError describing it.

    Examples
    --------
    >>> type(portable(ValueError("x"))).__name__
    'ValueError'
    """
    try:
        pickle.loads(pickle.dumps(exc))
    except Exception:
        return PoolError(f"{type(exc).__name__}: {exc} (the exception could not be pickled)")
    return exc


def worker_main(conn: Connection, parent_pid: int, warmup: Callable[[], object] | None) -> None:
    """Body of a worker process: warm up, then answer ``(fn, args)`` requests until told.

    Parameters
    ----------
    conn : Connection
        The worker's end of the duplex pipe to the server.
    parent_pid : int
        The server process; the worker exits when it ends.
    warmup : callable or None
        Run once before the first request (its failure is reported and ends the worker).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # Out of the server's process group: a stop sent to the group (a shell's or a service
    # manager's SIGTERM) reaches the server, which stops its workers itself; it killed them
    # first, and the pool logged each as died and started replacing it during shutdown.
    # The worker still ends with the server (below).
    os.setpgrp()
    _exit_with_parent(parent_pid)
    try:
        if warmup is not None:
            warmup()
    except BaseException as exc:
        conn.send((ERROR, portable(exc), traceback.format_exc()))
        return
    # The imported libraries hold a few hundred thousand long-lived objects; a full
    # collection that scans them takes ~50 ms, a latency spike. Exempt them from the GC.
    gc.collect()
    gc.freeze()
    conn.send((READY, os.getpid(), ""))
    while True:
        try:
            request = conn.recv()
        except (EOFError, OSError):
            return  # the server closed its end
        except BaseException as exc:  # the request arrived whole but did not unpickle here
            conn.send((ERROR, portable(exc), traceback.format_exc()))
            continue
        if request is None:
            return
        fn, args = request
        try:
            reply: Reply = (OK, fn(*args), "")
        except BaseException as exc:
            reply = (ERROR, portable(exc), traceback.format_exc())
        try:
            conn.send(reply)
        except OSError:
            return  # the server is gone
        except Exception as exc:  # pickling fails before anything is written
            error = PoolError(f"the result of {fn!r} could not be pickled: {exc!r}")
            conn.send((ERROR, error, traceback.format_exc()))
