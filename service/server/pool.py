"""Compute processes: where the requests too large for the event loop are computed and
encoded (and parsed, when their body was too large to parse on the loop), so that the loop
stays free for every other client.

Each process is spawned fresh with the app's settings, limits its own address space, warms
the kernels, then answers ``(operation, body)`` or ``(operation, plan)`` messages (a plan is
a request the loop parsed and costed already) with the answer's bytes. A request waits at most
``request_timeout`` seconds in all; past it, its process is killed and replaced and the
client gets 504. At most ``max_in_flight`` requests may wait or run; beyond that, 503 at
once with ``Retry-After``.

Each process leads a process group of its own and keeps its temporary files in a folder of
its own: killing it kills every program it started (a TeX run) and removes that folder, so a
request that times out leaves no child process and no temporary file behind.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import mmap
import multiprocessing
import os
import pickle
import resource
import shutil
import signal
import tempfile
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess

import orjson

from service.api.answer import Answer
from service.api.errors import RequestError
from service.api.pipeline import Plan
from service.server import scratch
from service.settings import Settings

log = logging.getLogger("kinematics.service")

_SPAWN = multiprocessing.get_context("spawn")
CLOSE_WAIT = 30.0
"""Seconds :meth:`ComputePool.close` waits for processes still being made (spawning one
takes well under a second)."""
SCRATCH_PREFIX = "kinematics-compute"
"""Each compute process's temporary folder: ``/tmp/kinematics-compute-<server pid>-…``."""
COMPUTE_NICENESS = 10
"""How much lower the compute processes' CPU priority is than the event loop's."""


class _EndedError(Exception):
    """The process had ended before it was sent a request (killed while idle): the request
    never ran, and may go to another."""


class _Worker:
    """One compute process and the parent's end of its pipe."""

    def __init__(self, settings: Settings) -> None:
        parent, child = _SPAWN.Pipe()
        self.conn: Connection = parent
        self.scratch = scratch.make(SCRATCH_PREFIX)
        self.process: BaseProcess = _SPAWN.Process(
            target=serve, args=(child, settings.model_dump(mode="json"), self.scratch),
            daemon=True, name="kinematics-compute")
        try:
            self.process.start()
        except BaseException:  # no process: its folder and pipe go now (the pool retries)
            shutil.rmtree(self.scratch, ignore_errors=True)
            parent.close()
            raise
        finally:
            child.close()

    def wait_ready(self) -> None:
        """Block until the process has warmed up (raises EOFError if it died)."""
        if self.conn.recv_bytes() != b"ready":
            raise EOFError("compute process did not start")

    def call(self, name: str, job: bytes | Plan) -> Answer:
        """Send one request, its body or its plan, and wait for its answer (blocking: run it
        in a thread).

        The answer's bytes are read straight from the pipe into fresh anonymous memory, with
        the GIL released: no copy of a large answer holds up the event loop."""
        planned = isinstance(job, Plan)
        try:
            if not self.process.is_alive():
                raise _EndedError
            self.conn.send_bytes(orjson.dumps({"name": name, "plan": planned}))
            self.conn.send_bytes(pickle.dumps(job, protocol=pickle.HIGHEST_PROTOCOL)
                                 if isinstance(job, Plan) else job)
        except OSError as exc:  # EPIPE: nobody reads the pipe
            raise _EndedError from exc
        meta = orjson.loads(self.conn.recv_bytes())
        size = meta.pop("size")
        memory = mmap.mmap(-1, max(size, 1))
        view = memoryview(memory)[:size]
        got, fd = 0, self.conn.fileno()
        while got < size:
            count = os.readv(fd, [view[got:]])
            if count == 0:
                raise EOFError("compute process ended mid-answer")
            got += count
        return Answer(body=view, **meta)

    def kill(self) -> None:
        """End the process and everything it started, and remove its temporary files."""
        pid = self.process.pid
        with contextlib.suppress(OSError):
            if pid is not None and os.getpgid(pid) == pid:  # its own group: all of it
                os.killpg(pid, signal.SIGKILL)
            else:
                self.process.kill()
        self.conn.close()
        self.process.join(timeout=5)
        shutil.rmtree(self.scratch, ignore_errors=True)


class ComputePool:
    """``settings.compute_processes`` compute processes, started in the background."""

    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self._idle: asyncio.Queue[_Worker] = asyncio.Queue()
        self._all: set[_Worker] = set()
        self._launching: set[_Worker] = set()  # started, not yet warm
        self._starts: set[asyncio.Task[None]] = set()
        self._starting = 0
        self._in_flight = 0
        self._closed = False

    @property
    def ready(self) -> bool:
        """True once every process is up and warm."""
        return not self._starting and len(self._all) == self.settings.compute_processes

    @property
    def reason(self) -> str:
        """What readiness waits for ("" once :attr:`ready`)."""
        if self.ready:
            return ""
        return (f"starting the compute processes: {len(self._all)} of "
                f"{self.settings.compute_processes} ready")

    @property
    def in_flight(self) -> int:
        return self._in_flight

    def start(self) -> None:
        """Start every process (returns at once; :attr:`ready` tells when they are warm), after
        removing the folders left by servers that were killed."""
        for path in scratch.sweep(SCRATCH_PREFIX):
            log.info("removed %s, left by a server that no longer runs", path)
        for _ in range(self.settings.compute_processes):
            self._replace()

    def _replace(self) -> None:
        self._starting += 1
        start = asyncio.get_running_loop().create_task(self._start_one())
        self._starts.add(start)
        start.add_done_callback(self._starts.discard)

    async def _start_one(self) -> None:
        try:
            try:
                worker = await asyncio.to_thread(_Worker, self.settings)
            except Exception:
                log.exception("a compute process could not be started; trying again")
                await self._retry()
                return
            if self._closed:  # closed while it was being made
                await asyncio.to_thread(worker.kill)
                return
            self._launching.add(worker)
            try:
                await asyncio.to_thread(worker.wait_ready)
            except Exception:  # EOFError or OSError: it died, or close() ended it
                if self._closed:
                    return
                log.error("a compute process died while starting; trying again")
                worker.kill()
                await self._retry()
                return
            finally:
                self._launching.discard(worker)
            if self._closed:
                worker.kill()
                return
            self._all.add(worker)
            self._idle.put_nowait(worker)
            log.info("compute process %d of %d ready", len(self._all),
                     self.settings.compute_processes)
        finally:
            self._starting -= 1

    async def _retry(self) -> None:
        await asyncio.sleep(1.0)
        if not self._closed:
            self._replace()

    def admit(self) -> None:
        """Take one of the ``max_in_flight`` places for a large request (its body still to be
        read, or its answer to compute), or refuse at once with a 503; :meth:`release` gives
        it back."""
        if self._in_flight >= self.settings.max_in_flight:
            raise RequestError((), f"the server is busy with {self._in_flight} large requests "
                               "(setting KINEMATICS_MAX_IN_FLIGHT); retry shortly",
                               "overloaded", status=503, headers={"retry-after": "1"})
        self._in_flight += 1

    def release(self) -> None:
        self._in_flight -= 1

    async def run(self, name: str, job: bytes | Plan, *, admitted: bool = False) -> Answer:
        """The answer of operation ``name`` for ``job`` (a body, or the plan the loop made of
        one), computed in a compute process; with ``admitted``, the caller already holds its
        place (:meth:`admit`)."""
        if not admitted:
            self.admit()
        try:
            return await self._run(name, job)
        finally:
            if not admitted:
                self.release()

    async def _run(self, name: str, job: bytes | Plan) -> Answer:
        loop = asyncio.get_running_loop()
        deadline = loop.time() + self.settings.request_timeout
        while True:  # a process found ended is replaced, the request sent to the next one
            try:
                return await self._run_once(name, job, deadline)
            except _EndedError:
                log.warning("a compute process had ended while idle; replaced, and %s sent "
                            "to another", name)

    async def _run_once(self, name: str, job: bytes | Plan, deadline: float) -> Answer:
        """One try of :meth:`_run` by ``deadline`` (the loop's time); raises :class:`_EndedError`
        (the process discarded) if the process it took had ended."""
        loop = asyncio.get_running_loop()
        try:
            worker = await asyncio.wait_for(self._idle.get(), max(deadline - loop.time(), 0.001))
        except TimeoutError:
            raise self._timeout() from None
        try:
            answer = await asyncio.wait_for(asyncio.to_thread(worker.call, name, job),
                                            max(deadline - loop.time(), 0.001))
        except _EndedError:
            self._discard(worker)
            raise
        except TimeoutError:
            self._discard(worker)
            raise self._timeout() from None
        except (EOFError, OSError) as exc:
            log.error("a compute process died answering %s: %r", name, exc)
            self._discard(worker)
            raise RequestError((), "the computation failed (its process ended); retry, "
                               "or ask for less", "compute_failed", status=503,
                               headers={"retry-after": "1"}) from None
        self._idle.put_nowait(worker)
        return answer

    def _timeout(self) -> RequestError:
        return RequestError((), f"the request did not finish within "
                            f"{self.settings.request_timeout:g} s (setting "
                            "KINEMATICS_REQUEST_TIMEOUT); ask for less", "timeout", status=504)

    def _discard(self, worker: _Worker) -> None:
        self._all.discard(worker)
        worker.kill()
        if not self._closed:
            self._replace()

    async def close(self) -> None:
        """End every compute process, those still starting too: their starts are awaited
        (briefly: a process being made is ended as soon as it exists), so that none outlives
        the pool, nor its temporary folder."""
        self._closed = True
        for worker in list(self._all | self._launching):
            await asyncio.to_thread(worker.kill)
        self._all.clear()
        if self._starts:
            await asyncio.wait(set(self._starts), timeout=CLOSE_WAIT)


def serve(conn: Connection, settings: dict[str, object], folder: str
          ) -> None:  # pragma: no cover (child)
    """The compute process: lead a process group, keep temporary files in ``folder``, limit
    memory, yield the CPU to the event loop (so that small requests and probes stay fast
    while large ones compute), warm up, then answer requests until the pipe ends."""
    os.setpgid(0, 0)
    os.environ["TMPDIR"] = tempfile.tempdir = folder
    limit = int(settings["compute_memory_bytes"])  # type: ignore[call-overload]
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    os.nice(COMPUTE_NICENESS)
    import kinematics as K
    from service.api import pipeline
    from service.api.answer import internal_error
    from service.api.chains import ChainCache, ChainResolver
    from service.settings import Settings

    current = Settings.model_validate(settings)  # every field given: the app's own
    K.set_threads(current.threads)
    K.warm_up(parallel=current.threads > 1)
    resolver = ChainResolver(current, ChainCache(current.chain_cache_size))
    pipeline.warm(resolver)
    pipeline.answer("jacobian", b'{"robot": "assignment2"}', resolver)  # warm pydantic, orjson
    conn.send_bytes(b"ready")
    while True:
        try:
            message = orjson.loads(conn.recv_bytes())
            payload = conn.recv_bytes()
        except (EOFError, OSError):
            return
        name = message["name"]
        try:
            result = (pipeline.finish(pickle.loads(payload), resolver) if message["plan"]
                      else pipeline.answer(name, payload, resolver))
        except Exception:  # a defect (the plan did not load, say): say so, keep serving
            log.exception("internal error answering %s", name)
            result = internal_error()
        meta = {"status": result.status, "media_type": result.media_type,
                "headers": result.headers, "configurations": result.configurations,
                "refusal": result.refusal, "work_bytes": result.work_bytes,
                "size": len(result.body)}
        conn.send_bytes(orjson.dumps(meta))
        view, fd = memoryview(result.body), conn.fileno()
        while view:  # the body follows raw: the parent reads it into memory of its own
            view = view[os.write(fd, view):]
