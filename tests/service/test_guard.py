"""The body guard: a body is refused by its Content-Length before it is read, a chunked one
as soon as it passes the bound; a body whose length is given and within the bound reaches
the app through the server's own ``receive`` (the HTTP parser delivers that many bytes)."""

from __future__ import annotations

import asyncio
from typing import Any

from service.server.guard import BodyGuard

LIMIT = 100


def _run(headers: list[tuple[bytes, bytes]], chunks: list[bytes]) -> tuple[Any, list[Any]]:
    """The guard in front of an app that reads the whole body: what the app was given as
    ``receive`` and read (or the exception it raised), and what was sent."""
    messages = [{"type": "http.request", "body": chunk, "more_body": i < len(chunks) - 1}
                for i, chunk in enumerate(chunks)]
    sent: list[Any] = []
    seen: dict[str, Any] = {}

    async def receive() -> dict[str, Any]:
        return messages.pop(0)

    async def send(message: Any) -> None:
        sent.append(message)

    async def app(scope: Any, given: Any, send: Any) -> None:
        seen["receive"] = given
        body = b""
        try:
            while True:
                message = await given()
                body += message["body"]
                if not message["more_body"]:
                    break
        except Exception as exc:  # the guard's 413
            seen["raised"] = exc
        seen["body"] = body

    scope = {"type": "http", "method": "POST", "path": "/", "headers": headers}
    asyncio.run(BodyGuard(app, LIMIT)(scope, receive, send))
    return (receive, seen), sent


def test_a_body_of_a_given_length_within_the_bound_is_not_wrapped():
    (receive, seen), sent = _run([(b"content-length", b"100")], [b"x" * 60, b"y" * 40])
    assert seen["receive"] is receive and seen["body"] == b"x" * 60 + b"y" * 40
    assert sent == []


def test_a_given_length_over_the_bound_is_refused_before_reading():
    (_, seen), sent = _run([(b"content-length", b"101")], [b"x" * 101])
    assert seen == {}  # the app never ran
    assert sent[0]["status"] == 413


def test_a_chunked_body_is_counted_and_refused_once_past_the_bound():
    headers = [(b"transfer-encoding", b"chunked")]
    (receive, seen), _ = _run(headers, [b"x" * 60, b"y" * 40])
    assert seen["receive"] is not receive and seen["body"] == b"x" * 60 + b"y" * 40
    (_, seen), _ = _run(headers, [b"x" * 60, b"y" * 41, b"z"])
    assert getattr(seen["raised"], "status_code", None) == 413
    assert seen["body"] == b"x" * 60  # the chunk that passed the bound was not handed on


def test_a_length_with_a_chunked_encoding_is_still_counted():
    headers = [(b"content-length", b"10"), (b"transfer-encoding", b"chunked")]
    (_, seen), _ = _run(headers, [b"x" * 60, b"y" * 41])
    assert getattr(seen["raised"], "status_code", None) == 413
