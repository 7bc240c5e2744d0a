"""Pool workers that end with the process that started them.

The comparison and study pools start their workers from multiprocessing's fork server, so a
worker is the fork server's child, not the main process's. When the main process is killed
(SIGTERM from a scheduler, say) without unwinding, nothing tells its workers: they went on
solving their job, minutes of work that no one would read, and kept the fork server and the
resource tracker alive with them. :func:`exit_with` starts a watcher in the worker that ends
it once the main process is gone.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path

__all__ = ["alive", "exit_with", "stopped_on_error"]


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
        pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        raise
    pool.shutdown(wait=True)
