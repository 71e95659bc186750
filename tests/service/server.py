"""Run the real service (uvicorn in a subprocess) on a free loopback port."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import httpx


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


@dataclass(frozen=True)
class Server:
    url: str
    process: subprocess.Popen[bytes]
    port: int
    log: Path | None = None

    def rss_bytes(self) -> int:
        """Resident memory of the server and every process below it (compute processes)."""
        return sum(_rss(pid) for pid in _tree(self.process.pid))

    def pss_bytes(self) -> int:
        """Proportional memory of the server's tree: each page shared by k processes counted
        1/k in each (what the tree adds to the machine, shared libraries shared)."""
        return sum(_rss(pid, "Pss:", "smaps_rollup") for pid in _tree(self.process.pid))

    def peak_bytes(self) -> int:
        """The sum of each process's peak resident memory (VmHWM) over the server's tree: an
        upper bound of the tree's peak, however briefly it lasted."""
        return sum(_rss(pid, "VmHWM:") for pid in _tree(self.process.pid))

    def log_lines(self) -> list[str]:
        assert self.log is not None, "start the server with log=... to read its log"
        return self.log.read_text().splitlines()


def _tree(pid: int) -> list[int]:
    pids, stack = [], [pid]
    while stack:
        current = stack.pop()
        pids.append(current)
        for task in Path(f"/proc/{current}/task").glob("*"):  # children of every thread
            try:
                stack.extend(int(child) for child in (task / "children").read_text().split())
            except OSError:
                continue
    return pids


def _rss(pid: int, field: str = "VmRSS:", table: str = "status") -> int:
    try:
        for line in Path(f"/proc/{pid}/{table}").read_text().splitlines():
            if line.startswith(field):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def wait_until(url: str, path: str, process: subprocess.Popen[bytes], timeout: float,
               status: int = 200, interval: float = 0.1) -> None:
    """Poll ``url + path`` until it answers ``status`` (bounded by ``timeout``)."""
    deadline = time.monotonic() + timeout
    while True:
        if process.poll() is not None:
            raise RuntimeError(f"the server exited with {process.returncode} before serving")
        try:
            if httpx.get(f"{url}{path}", timeout=1.0).status_code == status:
                return
        except httpx.TransportError:
            pass
        if time.monotonic() > deadline:
            raise RuntimeError(f"{path} did not answer {status} within {timeout} s")
        time.sleep(interval)


@contextmanager
def running_server(
    command: Sequence[str] | None = None,
    env: Mapping[str, str] | None = None,
    timeout: float = 60.0,
    log: Path | None = None,
    ready: bool = True,
) -> Iterator[Server]:
    """Start ``command`` (default: ``python -m service``) on 127.0.0.1 and wait for /healthz
    (and /readyz when ``ready``); its stderr goes to ``log`` when given."""
    port = free_port()
    full_env = {**os.environ, "KINEMATICS_HOST": "127.0.0.1", "KINEMATICS_PORT": str(port),
                "KINEMATICS_LOG_LEVEL": "warning", **(env or {})}
    argv = list(command) if command is not None else [sys.executable, "-m", "service"]
    stderr = open(log, "wb") if log is not None else None  # noqa: SIM115 (closed below)
    process = subprocess.Popen(argv, env=full_env, stderr=stderr)
    url = f"http://127.0.0.1:{port}"
    try:
        wait_until(url, "/healthz", process, timeout, interval=0.02)
        if ready:
            wait_until(url, "/readyz", process, timeout)
        yield Server(url=url, process=process, port=port, log=log)
    finally:
        process.terminate()
        try:  # a graceful stop may wait for compute processes still warming (pool.CLOSE_WAIT)
            process.wait(timeout=45)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
        if stderr is not None:
            stderr.close()
