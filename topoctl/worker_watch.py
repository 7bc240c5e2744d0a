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
from pathlib import Path

__all__ = ["alive", "exit_with"]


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
