"""SolverPool with real worker processes: results, slots, deadlines, crashes, back-pressure."""

from __future__ import annotations

import asyncio
import os
import signal
import subprocess
import sys
import time
from collections.abc import Coroutine, Iterator
from pathlib import Path
from typing import Any, TypeVar

import pytest

from service.pool import DeadlineExceeded, PoolBusy, PoolError, SolverPool, WorkerCrashed
from tests import pool_tasks
from tests.live_server import ROOT

T = TypeVar("T")
SIZE = 2
MAX_QUEUE = 2


class LoopPool:
    """A pool living on its own event loop, shared by the tests of this module."""

    def __init__(self) -> None:
        self.loop = asyncio.new_event_loop()
        self.pool = SolverPool(SIZE, MAX_QUEUE)
        self.go(self.pool.start())

    def go(self, coro: Coroutine[Any, Any, T]) -> T:
        return self.loop.run_until_complete(coro)

    def whole(self, without: int = 0, timeout: float = 20.0) -> tuple[int, ...]:
        """Wait until every slot has a live warm worker again (none of them ``without``)."""

        async def wait() -> tuple[int, ...]:
            end = time.monotonic() + timeout
            while time.monotonic() < end:
                if len(self.pool.pids) == SIZE and without not in self.pool.pids:
                    break
                await asyncio.sleep(0.02)
            return self.pool.pids

        pids = self.go(wait())
        assert len(pids) == SIZE and self.pool.ready
        return pids


@pytest.fixture(scope="module")
def lp() -> Iterator[LoopPool]:
    lp = LoopPool()
    yield lp
    lp.go(lp.pool.stop())
    lp.loop.close()


def gone(pid: int, timeout: float = 5.0) -> bool:
    """True once ``pid`` no longer runs (absent, or a zombie nobody reaped yet)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except FileNotFoundError:
            return True
        if state in ("Z", "X"):
            return True
        time.sleep(0.02)
    return False


def test_results_come_back(lp: LoopPool) -> None:
    assert lp.pool.ready and lp.pool.size == SIZE and len(lp.pool.pids) == SIZE
    assert lp.go(lp.pool.run(pool_tasks.add, 2, 3, deadline=5.0)) == 5
    assert lp.go(lp.pool.run(pool_tasks.add, [1], [2, {"a": None}], deadline=5.0)) == [
        1,
        2,
        {"a": None},
    ]
    from solvers import decide
    from solvers.examples import random_problem
    from solvers.interchange import decision_to_dict

    for seed in (0, 1):
        expected = decision_to_dict(decide(random_problem(12, seed=seed)[0], "greedy"))
        got = lp.go(lp.pool.run(pool_tasks.greedy_decision, seed, deadline=10.0))
        assert got.pop("timings").keys() == expected.pop("timings").keys()
        assert got == expected
    assert lp.pool.busy == 0 and lp.pool.waiting == 0


@pytest.mark.parametrize("loop_name", ["asyncio", "uvloop"])
def test_messages_larger_than_the_pipe_buffer_go_both_ways(loop_name: str) -> None:
    # uvicorn runs on uvloop when it is installed (uvicorn[standard]); its add_reader made the
    # pipes non-blocking, so any call or reply over about 200 kB killed a healthy worker
    import uvloop

    factory = {"asyncio": asyncio.new_event_loop, "uvloop": uvloop.new_event_loop}[loop_name]
    half = os.urandom(1 << 20)

    async def go() -> tuple[Any, tuple[int, ...], tuple[int, ...]]:
        pool = SolverPool(1, 1, warmup=None)
        await pool.start()
        try:
            before = pool.pids
            out = [await pool.run(pool_tasks.add, half, half, deadline=60.0) for _ in range(3)]
            return out, before, pool.pids
        finally:
            await pool.stop()

    with asyncio.Runner(loop_factory=factory) as runner:
        replies, before, after = runner.run(go())
    assert all(reply == half + half for reply in replies)
    assert before == after  # the same worker served all three: none was lost


def test_concurrent_calls_use_every_slot(lp: LoopPool) -> None:
    seen: list[tuple[int, int]] = []

    async def go() -> list[int]:
        calls = [
            asyncio.ensure_future(lp.pool.run(pool_tasks.sleep_then_pid, 0.4, deadline=10.0))
            for _ in range(SIZE + 1)
        ]
        await asyncio.sleep(0.1)
        seen.append((lp.pool.busy, lp.pool.waiting))
        return list(await asyncio.gather(*calls))

    pids = lp.go(go())
    assert seen == [(SIZE, 1)]
    assert set(pids) == set(lp.pool.pids) and len(set(pids)) == SIZE
    assert lp.pool.busy == 0 and lp.pool.waiting == 0


def test_deadline_kills_and_replaces_the_worker(lp: LoopPool, tmp_path: Path) -> None:
    before = lp.whole()
    marker = tmp_path / "pid"
    start = time.monotonic()
    with pytest.raises(DeadlineExceeded):
        lp.go(lp.pool.run(pool_tasks.write_pid_then_sleep, str(marker), 30.0, deadline=0.5))
    assert time.monotonic() - start < 0.5 + 1.0
    # until its replacement is warm one slot is down; the other still serves
    assert lp.pool.replacing == 1 and lp.pool.ready
    victim = int(marker.read_text())
    assert victim in before
    assert gone(victim)
    after = lp.whole()
    assert victim not in after and len(set(before) & set(after)) == SIZE - 1
    assert lp.go(lp.pool.run(pool_tasks.add, 1, 1, deadline=5.0)) == 2


def test_deadline_counts_the_wait_for_a_slot(lp: LoopPool) -> None:
    lp.whole()

    async def go() -> list[Any]:
        holders = [lp.pool.run(pool_tasks.sleep_then_pid, 1.0, deadline=10.0) for _ in range(SIZE)]
        late = lp.pool.run(pool_tasks.pid, deadline=0.3)
        return list(await asyncio.gather(*holders, late, return_exceptions=True))

    results = lp.go(go())
    assert all(isinstance(r, int) for r in results[:SIZE])
    assert isinstance(results[SIZE], DeadlineExceeded)
    assert lp.pool.waiting == 0


def test_crash_raises_and_the_worker_is_replaced(lp: LoopPool) -> None:
    before = lp.whole()
    with pytest.raises(WorkerCrashed):
        lp.go(lp.pool.run(pool_tasks.crash, 3, deadline=5.0))
    after = lp.whole()
    assert len(set(before) - set(after)) == 1
    assert all(gone(pid) for pid in set(before) - set(after))
    assert lp.go(lp.pool.run(pool_tasks.add, 2, 2, deadline=5.0)) == 4
    # A worker killed while idle is noticed (its pipe closes) and replaced as well.
    idle = after[0]
    os.kill(idle, signal.SIGKILL)
    assert gone(idle)
    assert idle not in lp.whole(without=idle)


def test_a_call_after_an_idle_worker_died_unnoticed_goes_to_a_live_worker() -> None:
    # The worker dies while idle and the event loop, busy elsewhere, has not yet run the
    # callback that reads its EOF: the next call used to be written to the dead pipe and
    # come back as a crash of its own (a reviewer's request 10 ms after a kill).
    async def go() -> tuple[int, int]:
        pool = SolverPool(1, max_queue=1, warmup=None)
        await pool.start()
        try:
            (dead,) = pool.pids
            os.kill(dead, signal.SIGKILL)
            end = time.monotonic() + 10.0
            # blocking the loop (the EOF waits unread) until the fork server has reaped it:
            # by then every thread has exited and its end of the pipe is closed
            while Path(f"/proc/{dead}").exists() and time.monotonic() < end:
                time.sleep(0.01)
            served = await pool.run(pool_tasks.pid, deadline=20.0)
            return dead, served
        finally:
            await pool.stop()

    loop = asyncio.new_event_loop()
    try:
        dead, served = loop.run_until_complete(go())
    finally:
        loop.close()
    assert served != dead  # the replacement took it


def test_a_slot_being_replaced_is_named_as_such_when_a_call_is_refused() -> None:
    # it was refused as "all 1 solver slots are busy" while no call ran
    async def go() -> str:
        pool = SolverPool(1, max_queue=0, warmup=None)
        await pool.start()
        try:
            with pytest.raises(WorkerCrashed):
                await pool.run(pool_tasks.crash, 3, deadline=5.0)
            assert pool.replacing == 1 and pool.busy == 0 and not pool.ready
            with pytest.raises(PoolBusy) as refused:
                await pool.run(pool_tasks.pid, deadline=5.0)
            return str(refused.value)
        finally:
            await pool.stop()

    loop = asyncio.new_event_loop()
    try:
        message = loop.run_until_complete(go())
    finally:
        loop.close()
    assert "0 of 1 solver slots are busy and 1 being replaced" in message


def test_a_call_while_the_pool_warms_up_is_refused_at_once() -> None:
    # it used to wait in line through the warm-up and spend its deadline there: a decision
    # 2 s after the server's start came back NO_SOLUTION_FOUND instead of a 503 (a reviewer)
    async def go() -> tuple[str, float, int]:
        pool = SolverPool(1, max_queue=4, warmup=pool_tasks.slow_warm_up, warmup_timeout=30.0)
        starting = asyncio.ensure_future(pool.start())
        await asyncio.sleep(0.2)
        try:
            t0 = time.monotonic()
            with pytest.raises(PoolBusy) as refused:
                await pool.run(pool_tasks.pid, deadline=20.0)
            waited = time.monotonic() - t0
            await starting
            return str(refused.value), waited, await pool.run(pool_tasks.pid, deadline=20.0)
        finally:
            await pool.stop()

    loop = asyncio.new_event_loop()
    try:
        message, waited, served = loop.run_until_complete(go())
    finally:
        loop.close()
    assert message == "the solver pool is starting (0 of 1 workers warm)"
    assert waited < 0.5 and served > 0


def test_pool_busy_when_the_line_is_full(lp: LoopPool) -> None:
    lp.whole()

    async def go() -> tuple[list[Any], BaseException | None]:
        calls = [
            asyncio.ensure_future(lp.pool.run(pool_tasks.sleep_then_pid, 0.5, deadline=10.0))
            for _ in range(SIZE + MAX_QUEUE)
        ]
        await asyncio.sleep(0.1)
        assert lp.pool.busy == SIZE and lp.pool.waiting == MAX_QUEUE
        refused: BaseException | None = None
        try:
            await lp.pool.run(pool_tasks.pid, deadline=10.0)
        except PoolBusy as exc:
            refused = exc
        return list(await asyncio.gather(*calls)), refused

    done, refused = lp.go(go())
    assert isinstance(refused, PoolBusy)
    assert len(done) == SIZE + MAX_QUEUE and all(isinstance(p, int) for p in done)


def test_waiting_callers_are_served_in_order(lp: LoopPool) -> None:
    lp.whole()
    order: list[str] = []

    async def one(name: str, seconds: float) -> None:
        await lp.pool.run(pool_tasks.sleep_then_pid, seconds, deadline=10.0)
        order.append(name)

    async def go() -> None:
        # Two holders free their slots at different times; the queued callers then share
        # the slot freed first, one after the other, in the order they arrived.
        held = [asyncio.ensure_future(one(f"hold{k}", 0.2 + 0.4 * k)) for k in range(SIZE)]
        await asyncio.sleep(0.05)
        queued = [asyncio.ensure_future(one(f"queued{k}", 0.0)) for k in range(MAX_QUEUE)]
        await asyncio.gather(*held, *queued)

    assert SIZE == 2
    lp.go(go())
    assert order == ["hold0", *(f"queued{k}" for k in range(MAX_QUEUE)), "hold1"]


def test_exceptions_from_fn_propagate(lp: LoopPool) -> None:
    lp.whole()
    with pytest.raises(ValueError, match="bad input") as info:
        lp.go(lp.pool.run(pool_tasks.raise_value_error, "bad input", deadline=5.0))
    assert "raise_value_error" in str(info.value.__cause__)  # the worker's traceback
    with pytest.raises(PoolError, match="BadError"):
        lp.go(lp.pool.run(pool_tasks.raise_bad, deadline=5.0))
    with pytest.raises(Exception, match="pickle"):
        lp.go(lp.pool.run(lambda: 1, deadline=5.0))
    with pytest.raises(ValueError, match="deadline"):
        lp.go(lp.pool.run(pool_tasks.pid, deadline=0.0))
    # None of these cost a worker.
    assert lp.whole() == lp.pool.pids and lp.go(lp.pool.run(pool_tasks.pid, deadline=5.0)) > 0


def test_workers_ignore_sigint(lp: LoopPool) -> None:
    pids = lp.whole()
    for pid in pids:
        os.kill(pid, signal.SIGINT)

    async def go() -> list[int]:
        calls = (lp.pool.run(pool_tasks.sleep_then_pid, 0.2, deadline=5.0) for _ in pids)
        return list(await asyncio.gather(*calls))

    results = lp.go(go())
    assert set(results) == set(pids) == set(lp.pool.pids)


def descendants_script(body: str) -> list[str]:
    """Run ``body`` in a fresh interpreter with a started pool ``pool``; return its output."""
    script = f"""
import asyncio, os
from pathlib import Path
from service.pool import SolverPool
from tests import pool_tasks

def descendants(pid):
    out = []
    for task in Path(f"/proc/{{pid}}/task").iterdir():
        for child in (task / "children").read_text().split():
            out += [int(child), *descendants(int(child))]
    return out

async def main():
    pool = SolverPool(2, 4)
    await pool.start()
    assert await pool.run(pool_tasks.add, 1, 2, deadline=5.0) == 3
{body}

if __name__ == "__main__":
    asyncio.run(main())
"""
    proc = subprocess.run(
        [sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.split()


def test_stop_leaves_no_child_process() -> None:
    out = descendants_script(
        """
    print(*pool.pids)
    print(len(descendants(os.getpid())))
    await pool.stop()
    print("left", *descendants(os.getpid()))
    try:
        await pool.run(pool_tasks.pid, deadline=1.0)
    except Exception as exc:
        print(type(exc).__name__)
"""
    )
    worker_pids, count_running, left, after = out[:2], out[2], out[3:-1], out[-1]
    assert int(count_running) >= 2  # the workers (plus multiprocessing's helpers)
    assert left == ["left"]
    assert after == "PoolError"
    assert all(gone(int(pid)) for pid in worker_pids)


def test_workers_die_with_the_server_process() -> None:
    out = descendants_script(
        """
    print(*pool.pids, flush=True)
    task = asyncio.ensure_future(pool.run(pool_tasks.sleep_then_pid, 60.0, deadline=90.0))
    await asyncio.sleep(0.2)
    os._exit(0)  # die without stopping the pool, one worker in the middle of a call
"""
    )
    assert len(out) == SIZE
    assert all(gone(int(pid), timeout=10.0) for pid in out)
