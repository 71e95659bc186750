"""The app served in this process, for tests that need no socket: its lifespan (warm-up,
compute processes) runs on an event loop in a thread, and a synchronous ``httpx.Client``
sends each request through httpx's ASGI transport on that loop."""

from __future__ import annotations

import asyncio
import threading
from collections.abc import Coroutine
from types import TracebackType
from typing import Any, TypeVar

import httpx
from fastapi import FastAPI

T = TypeVar("T")
LOOPBACK = ("127.0.0.1", 50000)
"""The client address the app sees."""


class _Loop:
    """An event loop running in a thread of its own."""

    def __init__(self) -> None:
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, daemon=True,
                                       name="in-process-app")
        self.thread.start()

    def run(self, coroutine: Coroutine[Any, Any, T], timeout: float = 300.0) -> T:
        return asyncio.run_coroutine_threadsafe(coroutine, self.loop).result(timeout)

    def stop(self) -> None:
        self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(timeout=10)
        self.loop.close()


class _Transport(httpx.BaseTransport):
    """httpx's ASGI transport, driven from synchronous code."""

    def __init__(self, app: FastAPI, loop: _Loop) -> None:
        self.asgi, self.loop = httpx.ASGITransport(app=app, client=LOOPBACK), loop

    def handle_request(self, request: httpx.Request) -> httpx.Response:
        content = request.read()

        async def send() -> httpx.Response:
            sent = httpx.Request(request.method, request.url, headers=request.headers,
                                 content=content)
            response = await self.asgi.handle_async_request(sent)
            body = await response.aread()
            return httpx.Response(response.status_code, headers=response.headers,
                                  content=body, request=request)

        return self.loop.run(send())


class InProcess:
    """``with InProcess(app) as client:`` the app started (its lifespan entered), a client of
    it, and everything stopped at the end, also when the block fails."""

    def __init__(self, app: FastAPI) -> None:
        self.app = app

    def __enter__(self) -> httpx.Client:
        self._loop = _Loop()
        self._lifespan = self.app.router.lifespan_context(self.app)
        try:
            self._loop.run(self._lifespan.__aenter__())
        except BaseException:
            self._loop.stop()
            raise
        self.client = httpx.Client(transport=_Transport(self.app, self._loop),
                                   base_url="http://127.0.0.1", timeout=60.0)
        if not self._loop.run(self.app.state.preparation.wait()):  # its kernels, as a server
            self.__exit__(None, None, None)
            raise RuntimeError("the app's kernels could not be prepared (its log says why)")
        return self.client

    def run(self, coroutine: Coroutine[Any, Any, T]) -> T:
        """``coroutine`` run to its end on the app's event loop (to call the app as plain ASGI,
        say)."""
        return self._loop.run(coroutine)

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        self.client.close()
        try:
            self._loop.run(self._lifespan.__aexit__(None, None, None))
        finally:
            self._loop.stop()
