"""Pool workers that end with the process that started them.

The comparison and study pools start their workers from multiprocessing's fork server, so a
worker is the fork server's child, not the main process's. When the main process is killed
(SIGTERM from a scheduler, say) without unwinding, nothing tells its workers: they went on
solving their job, minutes of work that no one would read, and kept the fork server and the
resource tracker alive with them. :func:`exit_with` starts a watcher in the worker that ends
it once the main process is gone. :func:`forkserver_pool` starts such a pool with its
workers deaf to Ctrl-C: the main process stops them itself.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from multiprocessing import forkserver, resource_tracker
from pathlib import Path
from typing import Any

__all__ = ["alive", "exit_with", "forkserver_pool", "stopped_on_error"]


def alive(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie (one that has exited).

    >>> alive(os.getpid())
    True
    """
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists (another user's process: the pid was reused)
        return True
    try:  # Linux: a zombie has exited but is not yet reaped; its state is "Z"
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return True
    return stat.rpartition(")")[2].split()[:1] != ["Z"]


def exit_with(pid: int, interval: float = 0.5) -> None:
    """End this process (``os._exit(1)``) soon after process ``pid`` has ended.

    A daemon thread checks every ``interval`` seconds; call it from a pool's initializer,
    with the main process's pid taken before the pool starts.
    """

    def watch() -> None:
        while alive(pid):
            time.sleep(interval)
        os._exit(1)

    threading.Thread(target=watch, name=f"exit-with-{pid}", daemon=True).start()


def forkserver_pool(
    workers: int, initializer: Callable[..., object], initargs: tuple[Any, ...]
) -> ProcessPoolExecutor:
    """A process pool on multiprocessing's fork server, whose workers ignore SIGINT.

    A terminal's Ctrl-C goes to the whole process group: workers still importing printed a
    traceback each ("Process ForkServerProcess-1: ... KeyboardInterrupt") beside the main
    process's one-line "interrupted", and the main process ends them anyway
    (:func:`stopped_on_error`). The fork server is started with SIGINT blocked, a signal
    mask that its workers inherit through fork and exec. Blocked, not ignored: in this
    thread it waits until the mask is restored (another thread of the process may take it
    at once, which raises KeyboardInterrupt here as usual); it is never lost.
    """
    context = multiprocessing.get_context("forkserver")
    # the resource tracker first: starting it unblocks SIGINT (it blocks it only for its own
    # start), and the fork server's start would start it inside the window below
    resource_tracker.ensure_running()
    before = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        forkserver.ensure_running()  # a no-op when it runs already
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)
    return ProcessPoolExecutor(
        max_workers=max(1, workers), mp_context=context, initializer=initializer,
        initargs=initargs,
    )  # fmt: skip


@contextmanager
def stopped_on_error(pool: ProcessPoolExecutor) -> Iterator[ProcessPoolExecutor]:
    """Use ``pool``; on any exception (Ctrl-C included) drop its queue and end its workers.

    A plain ``with pool:`` shuts down by running every queued job first: an interrupted
    study went on for 47 s, and a failed run left the others to finish unread. On success
    the pool is shut down as usual (waiting for its workers).
    """
    try:
        yield pool
    except BaseException:
        processes = list((getattr(pool, "_processes", None) or {}).values())  # shutdown drops it
        for process in processes:
            process.terminate()
        # The pool, broken by the terminated workers, fails the queued jobs itself and runs
        # none of them. Cancelling them here as well raced with that and printed a thread's
        # InvalidStateError traceback (CPython gh-107219, not fixed in 3.11).
        pool.shutdown(wait=False)
        raise
    pool.shutdown(wait=True)
