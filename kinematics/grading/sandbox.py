"""Run a program with no network, the system read-only and bounded CPU time, memory,
processes, output and wall-clock time (bubblewrap on Linux).

The sandbox sees ``/usr`` (and its ``/bin``, ``/lib`` links), the dynamic linker's cache and
the ``/etc/alternatives`` links, read-only; a private ``/proc`` and ``/dev``; an empty private
``/tmp`` of :attr:`SandboxLimits.tmp_bytes`; and one host folder, read-only, at
:data:`INSIDE`. Nothing else of the host: no ``/etc/passwd``, no home, no ``/work``. It runs
in new user, network, pid, IPC, UTS and cgroup namespaces; as root it first drops to
``nobody``, so the process limit holds. The whole process group is killed at the wall-clock
limit or when the output passes its limit, and the pid namespace dies with it.
"""

from __future__ import annotations

import os
import resource
import selectors
import shutil
import signal
import subprocess
import time
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Literal

__all__ = ["INSIDE", "Outcome", "SandboxLimits", "SandboxUnavailableError", "run",
           "sandbox_problem"]

INSIDE = "/grading"
"""Where the host folder is seen inside the sandbox."""
NOBODY = 65534
"""The uid and gid the sandbox runs as when the grader is root."""
_SYSTEM_LINKS = ("/bin", "/sbin", "/lib", "/lib64", "/lib32", "/libx32")
_SYSTEM_FILES = ("/etc/ld.so.cache", "/etc/alternatives")

Stop = Literal["time", "cpu", "output"]


class SandboxUnavailableError(RuntimeError):
    """No sandbox can be made here (no bubblewrap, or namespaces are not allowed)."""


@dataclass(frozen=True)
class SandboxLimits:
    """Bounds of one run: seconds of wall clock and CPU, bytes of address space, of output
    (stdout and stderr together), of any one file written, and of the private ``/tmp``;
    processes (threads count) of the sandbox's user."""

    wall_seconds: float = 20.0
    cpu_seconds: int = 15
    memory_bytes: int = 1 << 30
    output_bytes: int = 4 << 20
    file_bytes: int = 8 << 20
    tmp_bytes: int = 16 << 20
    processes: int = 64


@dataclass(frozen=True)
class Outcome:
    """What a run printed (cut at the output limit), its exit status (negative: the signal),
    and why it was stopped, if it was: ``time``, ``cpu`` or ``output``."""

    output: str
    returncode: int
    stopped: Stop | None
    seconds: float


def _system_binds() -> list[str]:
    args = ["--ro-bind", "/usr", "/usr"]
    for path in _SYSTEM_LINKS:
        if os.path.islink(path):
            args += ["--symlink", os.readlink(path), path]
        elif os.path.isdir(path):
            args += ["--ro-bind", path, path]
    for path in _SYSTEM_FILES:
        args += ["--ro-bind-try", path, path]
    return args


def _bwrap(folder: Path, argv: Sequence[str], limits: SandboxLimits) -> list[str]:
    bwrap = shutil.which("bwrap")
    if bwrap is None:
        raise SandboxUnavailableError("bubblewrap (bwrap) is not installed")
    return [bwrap, "--unshare-all", "--unshare-user", "--disable-userns", "--die-with-parent",
            "--new-session",
            *_system_binds(), "--proc", "/proc", "--dev", "/dev",
            "--size", str(limits.tmp_bytes), "--tmpfs", "/tmp",
            "--ro-bind", str(folder), INSIDE, "--chdir", INSIDE,
            "--clearenv", "--setenv", "HOME", "/tmp", "--setenv", "PATH", "/usr/bin:/bin",
            "--setenv", "LANG", "C.UTF-8", "--setenv", "OMP_NUM_THREADS", "1",
            "--setenv", "OPENBLAS_NUM_THREADS", "1", "--", *argv]


def _limit(limits: SandboxLimits) -> None:
    """In the child, before exec: the resource limits (inherited by everything it starts)."""
    for kind, value in ((resource.RLIMIT_CPU, limits.cpu_seconds),
                        (resource.RLIMIT_AS, limits.memory_bytes),
                        (resource.RLIMIT_FSIZE, limits.file_bytes),
                        (resource.RLIMIT_NPROC, limits.processes),
                        (resource.RLIMIT_CORE, 0)):
        resource.setrlimit(kind, (value, value))


@cache
def sandbox_problem() -> str | None:
    """Why no sandbox can be made here, or None when one can (tried once per process)."""
    try:
        outcome = run(Path("/"), ["/bin/true"], SandboxLimits(wall_seconds=10.0), sandbox=True)
    except (SandboxUnavailableError, OSError) as exc:
        return str(exc)
    if outcome.returncode != 0:
        return f"bubblewrap cannot make a sandbox here: {outcome.output.strip()[:300]}"
    return None


def run(folder: Path, argv: Sequence[str], limits: SandboxLimits, *, sandbox: bool = True
        ) -> Outcome:
    """Run ``argv`` in ``folder`` (seen at :data:`INSIDE` in the sandbox), bounded by
    ``limits``; without ``sandbox``, only the resource limits and the wall clock bound it."""
    if sandbox:
        command, cwd, env = _bwrap(folder, argv, limits), None, {"PATH": "/usr/bin:/bin"}
    else:
        command, cwd = list(argv), str(folder)
        env = {"PATH": "/usr/bin:/bin", "HOME": str(folder), "OMP_NUM_THREADS": "1",
               "OPENBLAS_NUM_THREADS": "1", "LANG": "C.UTF-8"}
    root = sandbox and os.geteuid() == 0
    start = time.monotonic()
    process = subprocess.Popen(
        command, cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, start_new_session=True, preexec_fn=lambda: _limit(limits),
        user=NOBODY if root else None, group=NOBODY if root else None,
        extra_groups=[] if root else None)
    deadline = start + limits.wall_seconds
    stopped, output = _collect(process, deadline, limits.output_bytes)
    try:  # its output closed: the program ends, else it is stopped at the deadline
        returncode = process.wait(timeout=max(0.1, deadline - time.monotonic()))
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        stopped, returncode = "time", process.wait()
    # the signal that ended it: -n from Python, 128 + n from bubblewrap (its child's); with
    # the soft CPU limit equal to the hard one, the kernel ends it with SIGKILL, not SIGXCPU
    ended_by = -returncode if returncode < 0 else returncode - 128 if returncode > 128 else 0
    if stopped is None and ended_by in (signal.SIGXCPU, signal.SIGKILL):
        stopped = "cpu"
    return Outcome(output.decode("utf-8", "replace"), returncode, stopped,
                   time.monotonic() - start)


def _collect(process: subprocess.Popen[bytes], deadline: float, cap: int
             ) -> tuple[Stop | None, bytes]:
    """The output until the program ends, the deadline passes or ``cap`` bytes are read;
    in the last two cases the process group is killed."""
    assert process.stdout is not None
    chunks: list[bytes] = []
    size = 0
    stopped: Stop | None = None
    with selectors.DefaultSelector() as selector:
        selector.register(process.stdout, selectors.EVENT_READ)
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                stopped = "time"
                break
            if not selector.select(left):
                continue
            chunk = os.read(process.stdout.fileno(), 65536)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
            if size > cap:
                stopped = "output"
                break
    if stopped is not None:
        os.killpg(process.pid, signal.SIGKILL)
    process.stdout.close()
    return stopped, b"".join(chunks)[:cap]
