"""The compute pool stops every process it started when it closes, those still starting too
(each with its temporary folder)."""

from __future__ import annotations

import asyncio
import os
import signal
import tempfile

import pytest

from service.server import pool as pool_module
from service.server.pool import ComputePool
from service.settings import Settings


def test_closing_while_processes_start_ends_them_all(monkeypatch: pytest.MonkeyPatch):
    made: list[pool_module._Worker] = []

    class Recorded(pool_module._Worker):
        def __init__(self, settings: Settings) -> None:
            super().__init__(settings)
            made.append(self)

    monkeypatch.setattr(pool_module, "_Worker", Recorded)

    async def start_then_close() -> list[bool]:
        pool = ComputePool(Settings(compute_processes=2))
        pool.start()
        for _ in range(100):  # bounded: until both processes exist (spawning, not yet warm)
            if len(made) == 2:
                break
            await asyncio.sleep(0.02)
        assert not pool.ready  # still warming up
        await pool.close()
        return [worker.process.is_alive() or os.path.exists(worker.scratch) for worker in made]

    left = asyncio.run(start_then_close())
    assert len(left) == 2
    assert not any(left)  # every process ended and its folder removed, before close returned


def test_a_process_that_cannot_be_started_leaves_no_folder(monkeypatch: pytest.MonkeyPatch):
    """Spawning may fail (no memory, no file descriptors left): the worker's temporary
    folder goes with it, and the error reaches the pool, which retries."""
    before = set(os.listdir(tempfile.gettempdir()))

    def refuse(self: object) -> None:
        raise OSError(24, "Too many open files")

    monkeypatch.setattr(pool_module._SPAWN.Process, "start", refuse)
    with pytest.raises(OSError, match="Too many open files"):
        pool_module._Worker(Settings(compute_processes=1))
    left = {name for name in set(os.listdir(tempfile.gettempdir())) - before
            if name.startswith("kinematics-compute-")}
    assert left == set()


def test_a_killed_servers_folders_are_swept_at_the_next_start():
    """A server killed with SIGKILL removes nothing: the next pool removes the compute folders
    of pids that no longer run, and keeps those of live ones (this process's)."""
    import subprocess
    import sys

    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    dead = tempfile.mkdtemp(prefix=f"kinematics-compute-{int(gone.stdout)}-")
    live = tempfile.mkdtemp(prefix=f"kinematics-compute-{os.getpid()}-")
    try:
        async def start_then_close() -> None:
            pool = ComputePool(Settings(compute_processes=1))
            pool.start()
            await pool.close()

        asyncio.run(start_then_close())
        assert not os.path.exists(dead)
        assert os.path.isdir(live)
    finally:
        for path in (dead, live):
            if os.path.exists(path):
                os.rmdir(path)


def test_a_process_killed_while_idle_is_replaced_and_the_request_runs():
    """kill -9 of an idle compute process: the next request found it ended before sending,
    and was refused (503 compute_failed) until the pool noticed; now it goes to a fresh
    process and is answered, and the pool is whole again."""
    async def kill_then_ask() -> tuple[int, bool]:
        pool = ComputePool(Settings(compute_processes=1, request_timeout=60))
        pool.start()
        try:
            for _ in range(1_200):  # bounded: until the process is warm (well under 60 s)
                if pool.ready:
                    break
                await asyncio.sleep(0.05)
            (worker,) = pool._all
            os.kill(worker.process.pid, signal.SIGKILL)
            for _ in range(200):  # bounded: until it is a zombie (ended, not yet reaped)
                if _state(worker.process.pid) in "ZX":
                    break
                await asyncio.sleep(0.01)
            answer = await pool.run("jacobian", b'{"robot": "assignment2"}')
            return answer.status, pool.ready and worker not in pool._all
        finally:
            await pool.close()

    assert asyncio.run(kill_then_ask()) == (200, True)


def _state(pid: int) -> str:
    """The process's state letter in /proc (R, S, Z, ...; X once it is gone)."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return "X"
