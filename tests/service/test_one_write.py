"""An answer leaves in one write: the server's protocol (service.server.protocol) fed HTTP
bytes as a socket would give them, on a real event loop, its writes recorded by the transport
it writes to. uvicorn alone writes an answer's head and body apart (two system calls, two
TCP segments)."""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable
from typing import Any

import uvicorn
import uvloop
from uvicorn.server import ServerState

from service.server.protocol import GuardedHttpToolsProtocol

App = Callable[[dict[str, Any], Any, Any], Awaitable[None]]


class RecordingTransport(asyncio.Transport):
    """A socket's transport that keeps every write call: ``("write", bytes)`` or
    ``("writelines", [bytes, ...])``."""

    def __init__(self) -> None:
        super().__init__()
        self.calls: list[tuple[str, Any]] = []
        self.closing = False

    def write(self, data: Any) -> None:
        self.calls.append(("write", bytes(data)))

    def writelines(self, pieces: Any) -> None:
        self.calls.append(("writelines", [bytes(piece) for piece in pieces]))

    def wire(self) -> bytes:
        """Everything written, in order."""
        return b"".join(data if kind == "write" else b"".join(data)
                        for kind, data in self.calls)

    def is_closing(self) -> bool:
        return self.closing

    def close(self) -> None:
        self.closing = True

    def get_extra_info(self, name: str, default: Any = None) -> Any:
        return {"peername": ("127.0.0.1", 50000), "sockname": ("127.0.0.1", 8000)}.get(
            name, default)

    def pause_reading(self) -> None:
        pass

    def resume_reading(self) -> None:
        pass


def _serve(app: App, request: bytes, *, settle: float = 0.0, then: bytes = b"",
           seen: list[bytes] | None = None) -> RecordingTransport:
    """``request`` given to the protocol as one read (and ``then`` as a second, once the loop
    has turned: what was written by then goes in ``seen``); the loop run until the app is
    done (and ``settle`` seconds more)."""
    async def run() -> RecordingTransport:
        config = uvicorn.Config(app, http="httptools", lifespan="off", log_level="warning",
                                access_log=False)
        config.load()
        protocol = GuardedHttpToolsProtocol(config=config, server_state=ServerState(),
                                            app_state={})
        transport = RecordingTransport()
        protocol.connection_made(transport)
        protocol.data_received(request)
        if then:
            await asyncio.sleep(0.05)
            if seen is not None:
                seen.append(transport.wire())
            protocol.data_received(then)
        for _ in range(200):  # bounded: the app's task, then the loop's turn after it
            await asyncio.sleep(0.005)
            if protocol.cycle is not None and protocol.cycle.response_complete:
                break
        await asyncio.sleep(settle + 0.01)
        protocol.connection_lost(None)
        return transport
    return uvloop.run(run())


def _answering(body: bytes, *, pause: float = 0.0, reads: bool = False) -> App:
    async def app(scope: dict[str, Any], receive: Any, send: Any) -> None:
        if reads:
            while (await receive()).get("more_body"):
                pass
        await send({"type": "http.response.start", "status": 200, "headers": [
            (b"content-type", b"application/json"),
            (b"content-length", str(len(body)).encode())]})
        if pause:
            await asyncio.sleep(pause)
        await send({"type": "http.response.body", "body": body})
    return app


GET = b"GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n"


def test_an_answer_is_written_once_its_head_and_body_together():
    body = b'{"status":"ok"}'
    transport = _serve(_answering(body), GET)
    assert len(transport.calls) == 1, transport.calls
    kind, pieces = transport.calls[0]
    assert kind == "writelines" and pieces[1] == body
    head, _, rest = transport.wire().partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 200 OK\r\n") and b"content-length: 15" in head
    assert rest == body


def test_a_head_whose_body_comes_later_leaves_on_its_own_first():
    """An answer whose body is still being made: its head is not held back until the body."""
    body = b"[1,2,3]"
    transport = _serve(_answering(body, pause=0.2), GET)
    assert [kind for kind, _ in transport.calls] == ["write", "write"], transport.calls
    assert transport.calls[0][1].startswith(b"HTTP/1.1 200 OK\r\n")
    assert transport.calls[1][1] == body


def test_a_100_continue_comes_before_the_answer_and_the_answer_is_whole():
    body = b'{"n":1}'
    request = (b"POST /v1/jacobian HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n"
               b"expect: 100-continue\r\ncontent-length: 2\r\n\r\n{}")
    transport = _serve(_answering(body, reads=True), request)
    wire = transport.wire()
    assert wire.startswith(b"HTTP/1.1 100 Continue\r\n\r\nHTTP/1.1 200 OK\r\n"), wire[:80]
    assert wire.endswith(b"\r\n\r\n" + body)


def test_a_100_continue_is_written_before_the_client_sends_its_body():
    """A client that waits for the 100 Continue before it sends the body gets it (it is not
    held for a write that would follow)."""
    body = b'{"n":1}'
    head = (b"POST /v1/jacobian HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n"
            b"expect: 100-continue\r\ncontent-length: 2\r\n\r\n")
    seen: list[bytes] = []
    transport = _serve(_answering(body, reads=True), head, then=b"{}", seen=seen)
    assert seen == [b"HTTP/1.1 100 Continue\r\n\r\n"]
    assert transport.wire().endswith(b"\r\n\r\n" + body)


def test_pipelined_requests_get_their_answers_in_order_one_write_each():
    answers = iter([b'{"a":1}', b'{"b":22}'])

    async def app(scope: dict[str, Any], receive: Any, send: Any) -> None:
        await _answering(next(answers))(scope, receive, send)

    transport = _serve(app, GET + GET, settle=0.05)
    assert [kind for kind, _ in transport.calls] == ["writelines", "writelines"]
    wire = transport.wire()
    assert wire.index(b'{"a":1}') < wire.index(b"HTTP/1.1", 1) < wire.index(b'{"b":22}')


def test_an_app_that_fails_after_its_head_still_sends_the_head_then_closes():
    async def app(scope: dict[str, Any], receive: Any, send: Any) -> None:
        await send({"type": "http.response.start", "status": 200,
                    "headers": [(b"content-length", b"10")]})
        raise RuntimeError("a defect, after the head")

    transport = _serve(app, GET)
    assert transport.wire().startswith(b"HTTP/1.1 200 OK\r\n")
    assert transport.closing
