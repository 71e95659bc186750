"""uvicorn's httptools protocol with the bounds it lacks: time to send the headers, size of
the headers, and how long a client may stall reading an answer.

- Header timeout: from the connection's start, and from the first byte of each request, the
  headers must be complete within ``header_timeout`` s, or the connection is closed. (Idle
  keep-alive connections are closed by uvicorn's own ``timeout_keep_alive``.)
- Header size: the request line and headers may hold at most ``max_header_bytes``; beyond,
  431 and the connection is closed.
- Body timeout: the body must arrive within ``body_timeout`` s of the headers, or the answer
  is 408 ``body_timeout`` and the connection is closed (a timer per request here, not a
  timeout around every read of the body in the application: that cost a twentieth of a
  small request).
- Write timeout: when the client stops reading and the send buffer stays full for
  ``write_timeout`` s, the connection is aborted, which frees the buffered answer.
- Early answers: a request answered before its body has all arrived (415, 413, 404, …) closes
  its connection once the answer is sent, so that no client holds one by trickling, or
  streaming without end, a body that nobody will read.
- One write an answer: an answer's status line and headers leave with its body, in one
  system call and one TCP segment (uvicorn writes them apart).
- Malformed HTTP: the 400 has the service's JSON error body, like every other error.
- Pipelining: at most :data:`PIPELINE_LIMIT` requests may wait behind the one being answered
  on a connection; a client that sends more without reading gets a 503 and the connection
  is closed (one such client once queued 100,000 requests and 340 MB).
- Connections per client: one client address may hold at most
  ``settings.connections_per_client`` of the worker's connections; a connection beyond it is
  answered 503 ``too_many_connections`` and closed as soon as it is made, so that one client
  cannot take every connection the worker has (which made everyone else's ``/healthz`` a 503).

The bounds come from the process's settings (``KINEMATICS_*``).
"""

from __future__ import annotations

import asyncio
from typing import Any

from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol

from service.server.observability import METRICS
from service.settings import get_settings

PIPELINE_LIMIT = 16
"""Requests that may wait, pipelined, behind the one being answered on one connection."""


_CONNECTIONS: dict[str, int] = {}
"""Open connections of this process, by client address."""


def _cancelled(timer: asyncio.TimerHandle | None) -> asyncio.TimerHandle | None:
    """Cancel ``timer``, if there is one, and return None, the timer it leaves:
    ``self._x_timer = _cancelled(self._x_timer)``."""
    if timer is not None:
        timer.cancel()
    return None


class _HeadersTooLargeError(Exception):
    pass


class _PipelineTooDeepError(Exception):
    pass


class _OneWriteAnswer(asyncio.Transport):
    """The connection's transport as one request's cycle sees it: the cycle's first write
    (an answer's status line and headers) is held until its next (the body), and both leave
    in one write: one system call and one TCP segment for a small answer, not two. A first
    write that nothing follows within the event loop's turn (an answer whose body is still
    being made, a ``100 Continue``) leaves on its own then."""

    __slots__ = ("_first", "_held", "_loop", "_transport")

    def __init__(self, transport: asyncio.Transport, loop: asyncio.AbstractEventLoop) -> None:
        super().__init__()
        self._transport, self._loop = transport, loop
        self._held: bytes | None = None
        self._first = True

    def write(self, data: bytes | bytearray | memoryview) -> None:
        held = self._held
        if held is not None:
            self._held = None
            self._transport.writelines((held, data))  # uvloop: one writev, the body not copied
        elif self._first:
            self._first = False
            self._held = bytes(data)
            self._loop.call_soon(self._release)
        else:
            self._transport.write(data)

    def _release(self) -> None:
        held, self._held = self._held, None
        if held is not None and not self._transport.is_closing():
            self._transport.write(held)

    def is_closing(self) -> bool:
        return self._transport.is_closing()

    def close(self) -> None:
        self._release()
        self._transport.close()

    def get_extra_info(self, name: str, default: Any = None) -> Any:
        return self._transport.get_extra_info(name, default)


class GuardedHttpToolsProtocol(HttpToolsProtocol):
    """HttpToolsProtocol plus the bounds above, and one write an answer."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        settings = get_settings()
        self._header_timeout = settings.header_timeout
        self._write_timeout = settings.write_timeout
        self._max_header_bytes = settings.max_header_bytes
        self._header_bytes = 0
        self._too_large = False
        self._too_deep = False
        self._header_timer: asyncio.TimerHandle | None = None
        self._write_timer: asyncio.TimerHandle | None = None
        self._body_timeout = settings.body_timeout
        self._body_timer: asyncio.TimerHandle | None = None
        self._per_client = settings.connections_per_client
        self._headers_pending = False  # a request has begun; its headers are not all in
        self._body_pending = False  # its headers are in; its body is not
        self._client: str | None = None  # the address this connection is counted against

    # --- header timeout --------------------------------------------------------------
    def _start_header_timer(self) -> None:
        _cancelled(self._header_timer)
        self._header_timer = self.loop.call_later(self._header_timeout, self._headers_late)

    def _headers_late(self) -> None:
        self._header_timer = None
        METRICS.refusals.labels("header_timeout").inc()
        if not self.transport.is_closing():
            self.transport.close()

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        peer = transport.get_extra_info("peername")
        address = str(peer[0]) if isinstance(peer, tuple) and peer else "unknown"
        if _CONNECTIONS.get(address, 0) >= self._per_client:
            METRICS.refusals.labels("too_many_connections").inc()
            self._send_and_close(b"503 Service Unavailable", (
                b'{"detail":[{"loc":["request"],"msg":"this client already holds '
                + str(self._per_client).encode() + b' connections to this worker (setting '
                b'KINEMATICS_MAX_CONNECTIONS_PER_CLIENT): reuse one of them",'
                b'"type":"too_many_connections"}]}'))
            return
        self._client = address
        _CONNECTIONS[address] = _CONNECTIONS.get(address, 0) + 1
        self._start_header_timer()

    def data_received(self, data: bytes) -> None:
        """Parse ``data``, then time what it left unfinished: a request whose headers (or
        body) did not all arrive in it gets its header (or body) timer now. A request that
        arrives whole in one read (nearly every one) starts no timer at all: starting and
        cancelling two took 4 µs a request."""
        super().data_received(data)
        if self._headers_pending:
            if self._header_timer is None:  # a trickle of bytes does not restart it
                self._start_header_timer()
        elif self._body_pending and self._body_timer is None:
            self._body_timer = self.loop.call_later(self._body_timeout, self._body_late)

    def on_message_begin(self) -> None:
        super().on_message_begin()
        self._header_bytes = 0
        self._headers_pending = True
        # the idle connection's timer ends: the request's starts after this read, if needed
        self._header_timer = _cancelled(self._header_timer)

    def on_headers_complete(self) -> None:
        self._headers_pending = False
        self._header_timer = _cancelled(self._header_timer)
        before = self.cycle
        super().on_headers_complete()
        if self.cycle is not before and self.cycle is not None:  # a new request's cycle
            self.cycle.transport = _OneWriteAnswer(self.transport, self.loop)
        self._body_pending = True
        if len(self.pipeline) > PIPELINE_LIMIT:
            self._too_deep = True
            raise _PipelineTooDeepError  # httptools stops parsing; send_400_response answers

    # --- body timeout ----------------------------------------------------------------
    def on_message_complete(self) -> None:
        self._body_pending = False
        self._body_timer = _cancelled(self._body_timer)
        super().on_message_complete()

    def _body_late(self) -> None:
        """The body did not arrive in time: 408 if nothing was answered yet, then close."""
        self._body_timer = None
        METRICS.refusals.labels("body_timeout").inc()
        cycle = self.cycle
        if self.transport.is_closing():
            return
        if cycle is not None and not cycle.response_started:
            self._send_and_close(b"408 Request Timeout", (
                b'{"detail":[{"loc":["body"],"msg":"the request body did not arrive within '
                + f"{self._body_timeout:g}".encode() + b' s (setting KINEMATICS_BODY_TIMEOUT)"'
                b',"type":"body_timeout"}]}'))
        else:
            self.transport.close()

    def connection_lost(self, exc: Exception | None) -> None:
        self._header_timer = _cancelled(self._header_timer)
        self._write_timer = _cancelled(self._write_timer)
        self._body_timer = _cancelled(self._body_timer)
        if self._client is not None:
            left = _CONNECTIONS.pop(self._client) - 1
            if left:
                _CONNECTIONS[self._client] = left
            self._client = None
        super().connection_lost(exc)

    # --- header size -----------------------------------------------------------------
    def _count(self, size: int) -> None:
        self._header_bytes += size
        if self._header_bytes > self._max_header_bytes:
            self._too_large = True
            raise _HeadersTooLargeError  # httptools stops parsing; send_400_response answers

    def on_url(self, url: bytes) -> None:
        self._count(len(url))
        super().on_url(url)

    def on_header(self, name: bytes, value: bytes) -> None:
        self._count(len(name) + len(value) + 4)
        super().on_header(name, value)

    def send_400_response(self, msg: str) -> None:
        if self._too_deep:
            METRICS.refusals.labels("pipeline_too_deep").inc()
            self.pipeline.clear()
            self._send_and_close(b"503 Service Unavailable", (
                b'{"detail":[{"loc":["request"],"msg":"more than ' + str(PIPELINE_LIMIT).encode()
                + b' requests pipelined on one connection before their answers were read; read '
                b'the answers, or open another connection","type":"pipeline_too_deep"}]}'))
            return
        if not self._too_large:
            METRICS.refusals.labels("malformed_http").inc()
            self._header_timer = _cancelled(self._header_timer)
            self._send_and_close(b"400 Bad Request", (
                b'{"detail":[{"loc":["request"],"msg":"malformed HTTP: the request line, '
                b'headers or chunked body do not parse as HTTP/1.1","type":"malformed_http"}]}'))
            return
        METRICS.refusals.labels("headers_too_large").inc()
        self._header_timer = _cancelled(self._header_timer)
        self._send_and_close(b"431 Request Header Fields Too Large", (
            b'{"detail":[{"loc":["header"],"msg":"request line and headers exceed '
            + str(self._max_header_bytes).encode()
            + b' bytes (setting KINEMATICS_MAX_HEADER_BYTES)","type":"headers_too_large"}]}'))

    def _send_and_close(self, status: bytes, body: bytes) -> None:
        """A JSON error answer written straight to the socket, then the connection closed."""
        self.transport.write(b"HTTP/1.1 " + status + b"\r\n"
                             b"content-type: application/json\r\nconnection: close\r\n"
                             b"content-length: " + str(len(body)).encode() + b"\r\n\r\n" + body)
        self.transport.close()

    # --- early answers ---------------------------------------------------------------
    def on_response_complete(self) -> None:
        cycle = self.cycle
        if (not self.pipeline and cycle is not None and cycle.more_body
                and not self.transport.is_closing()):
            # answered before its body arrived: nothing will read the rest of it
            METRICS.refusals.labels("early_answer_closed").inc()
            self.server_state.total_requests += 1
            self.transport.close()
            return
        super().on_response_complete()

    # --- write timeout ---------------------------------------------------------------
    def pause_writing(self) -> None:
        super().pause_writing()
        _cancelled(self._write_timer)
        self._write_timer = self.loop.call_later(self._write_timeout, self._reader_stalled)

    def resume_writing(self) -> None:
        self._write_timer = _cancelled(self._write_timer)
        super().resume_writing()

    def _reader_stalled(self) -> None:
        self._write_timer = None
        METRICS.refusals.labels("write_timeout").inc()
        self.transport.abort()  # close() would wait to flush what the client does not read
