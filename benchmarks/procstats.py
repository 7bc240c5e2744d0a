"""Process statistics from /proc for the load command: who listens on a port, a process
tree's memory (RSS, PSS) and CPU time, and the whole machine's busy time.

Linux only (the load command runs on the CI machines, which are Linux).
"""

from __future__ import annotations

import contextlib
import os
import statistics
import threading
import time
from pathlib import Path
from typing import Any

__all__ = ["MemorySampler", "machine_busy", "process_tree", "server_pid", "tree_usage"]


def server_pid(port: int) -> int | None:
    """Pid of the process listening on TCP ``port`` (from /proc), or None."""
    inodes = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with contextlib.suppress(OSError):
            for line in Path(table).read_text().splitlines()[1:]:
                cols = line.split()
                if cols[3] == "0A" and int(cols[1].rsplit(":", 1)[1], 16) == port:
                    inodes.add(f"socket:[{cols[9]}]")
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        with contextlib.suppress(OSError):
            for fd in (proc / "fd").iterdir():
                with contextlib.suppress(OSError):
                    if os.readlink(fd) in inodes:
                        return int(proc.name)
    return None


def process_tree(pid: int) -> list[int]:
    """``pid`` and all its descendants (children read from /proc/<pid>/task/*/children)."""
    tree, todo = [], [pid]
    while todo:
        current = todo.pop()
        tree.append(current)
        with contextlib.suppress(OSError):
            for task in Path(f"/proc/{current}/task").iterdir():
                with contextlib.suppress(OSError):
                    todo += [int(c) for c in (task / "children").read_text().split()]
    return tree


def tree_usage(pid: int) -> tuple[float, float, float, float]:
    """(RSS MiB, PSS MiB, CPU seconds) summed over the process tree of ``pid``, and the CPU
    seconds of ``pid`` alone."""
    rss_kib = pss_kib = 0
    ticks = own = 0
    for member in process_tree(pid):
        with contextlib.suppress(OSError, ValueError, IndexError):
            for line in Path(f"/proc/{member}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    rss_kib += int(line.split()[1])
            for line in Path(f"/proc/{member}/smaps_rollup").read_text().splitlines():
                if line.startswith("Pss:"):
                    pss_kib += int(line.split()[1])
            stat = Path(f"/proc/{member}/stat").read_text().rsplit(")", 1)[1].split()
            used = int(stat[11]) + int(stat[12])  # utime, stime
            ticks += used
            own += used if member == pid else 0
    tck = os.sysconf("SC_CLK_TCK")
    return rss_kib / 1024, pss_kib / 1024, ticks / tck, own / tck


class MemorySampler:
    """Samples the server tree's memory every ``interval`` seconds in a thread."""

    def __init__(self, pid: int, interval: float = 0.5) -> None:
        self.pid = pid
        self.interval = interval
        self.samples: list[tuple[float, float, float]] = []  # (t, rss MiB, pss MiB)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="memory", daemon=True)
        self._t0 = time.monotonic()

    def cpu_seconds(self) -> tuple[float, float]:
        """CPU seconds used so far by the live processes of the server tree, and by the
        server process alone (the rest is the solver workers and multiprocessing's
        helpers)."""
        return tree_usage(self.pid)[2:]

    def _loop(self) -> None:
        while not self._stop.is_set():
            rss, pss, _, _ = tree_usage(self.pid)
            self.samples.append((time.monotonic() - self._t0, rss, pss))
            self._stop.wait(self.interval)

    def __enter__(self) -> MemorySampler:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()

    def elapsed(self) -> float:
        """Seconds since the sampler was made (the clock of the samples)."""
        return time.monotonic() - self._t0

    def summary(self, steady_from: float) -> dict[str, Any]:
        """Start/peak/end of RSS and PSS (MiB) over the run, and for the samples taken from
        ``steady_from`` on (after the warm-up): the first value, the growth to the end and
        the least-squares slope (MiB/min)."""
        steady = [s for s in self.samples if s[0] >= steady_from]
        if len(steady) < 2:
            return {"samples": len(self.samples)}
        out: dict[str, Any] = {
            "samples": len(self.samples),
            "interval_s": self.interval,
            "steady_from_s": steady_from,
        }
        t = [s[0] for s in steady]
        for k, name in ((1, "rss"), (2, "pss")):
            v = [s[k] for s in steady]
            out[name] = {
                "start_mib": self.samples[0][k],
                "peak_mib": max(s[k] for s in self.samples),
                "end_mib": self.samples[-1][k],
                "steady_start_mib": v[0],
                "steady_growth_mib": v[-1] - v[0],
                "steady_slope_mib_per_min": 60 * statistics.linear_regression(t, v).slope,
            }
        return out


def machine_busy() -> float:
    """CPU seconds the whole machine has spent busy (all cores, from /proc/stat)."""
    fields = [int(x) for x in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    idle = fields[3] + fields[4]  # idle, iowait
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")
