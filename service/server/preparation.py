"""The compiled kernels prepared in the background: the server answers its probes while they
compile (tens of seconds the first time after an install, under a second from the cache),
logs each step, and says in ``/readyz`` what is left."""

from __future__ import annotations

import asyncio
import contextlib
import logging
import threading
import time
from collections.abc import Callable

from kinematics import Progress

log = logging.getLogger("kinematics.service")

WHAT = "preparing the compiled kernels"


class Preparation:
    """``work`` run in a thread of its own (a daemon: a shutdown does not wait for a compiler),
    told its progress; :attr:`done` once it has finished, :attr:`reason` what it is doing
    until then."""

    def __init__(self, work: Callable[[Progress], None]) -> None:
        self._work = work
        self._finished = asyncio.Event()
        self.done = False
        self.reason = WHAT

    def start(self) -> None:
        """Begin (returns at once; await :meth:`wait` for the end)."""
        loop = asyncio.get_running_loop()
        log.info("%s (compiled once after an install, then loaded from the cache)", WHAT)
        threading.Thread(target=self._run, args=(loop,), daemon=True,
                         name="kinematics-prepare").start()

    async def wait(self) -> bool:
        """Until the work has ended: True if it succeeded."""
        await self._finished.wait()
        return self.done

    def _step(self, step: int, steps: int, what: str) -> None:
        self.reason = f"{WHAT}: step {step} of {steps} ({what})"
        log.info(self.reason)

    def _run(self, loop: asyncio.AbstractEventLoop) -> None:
        started = time.monotonic()
        try:
            self._work(self._step)
        except Exception:
            log.exception("%s failed", WHAT)
            self.reason = f"{WHAT} failed (the server's log has the error)"
        else:
            self.done = True
            self.reason = ""
            log.info("the compiled kernels are ready (%.1f s)", time.monotonic() - started)
        with contextlib.suppress(RuntimeError):  # the loop closed meanwhile: nobody waits
            loop.call_soon_threadsafe(self._finished.set)
