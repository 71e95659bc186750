"""The computing routes as plain ASGI: a body in several messages is read whole, a client gone
before its body is answered 499, other methods get 405, and the answer's headers state its
length and media type. Called as the server calls them: ASGI messages, no HTTP client."""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from typing import Any

import numpy as np
import orjson
import pytest

import kinematics as K
from service.app import create_app
from service.settings import Settings

from .in_process import InProcess

BODY = orjson.dumps({"robot": "assignment2", "q": [0.1, -0.4, 0.7, 0.2, -0.3, 0.15, 0.6]})


@pytest.fixture(scope="module")
def app() -> Iterator[InProcess]:
    started = InProcess(create_app(Settings(log_level="warning")))
    with started:  # its client is not used: ASGI calls only
        yield started


def _call(app: InProcess, method: str, path: str, messages: list[dict[str, Any]],
          length: int | None) -> tuple[int, dict[bytes, bytes], bytes]:
    """The app called with ``messages`` as what ``receive`` gives, in order: the status, the
    headers and the body it sends."""
    headers = [(b"host", b"127.0.0.1"), (b"content-type", b"application/json")]
    if length is not None:
        headers.append((b"content-length", str(length).encode()))
    scope = {"type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1",
             "method": method, "scheme": "http", "path": path, "raw_path": path.encode(),
             "query_string": b"", "root_path": "", "headers": headers,
             "client": ("127.0.0.1", 50000), "server": ("127.0.0.1", 80)}
    given, sent = iter(messages), []

    async def receive() -> dict[str, Any]:
        return next(given, {"type": "http.disconnect"})

    async def send(message: dict[str, Any]) -> None:
        sent.append(message)

    app.run(app.app(scope, receive, send))
    start, *bodies = sent
    return start["status"], dict(start["headers"]), b"".join(m.get("body", b"") for m in bodies)


def _pieces(body: bytes, n: int) -> list[dict[str, Any]]:
    cuts = np.linspace(0, len(body), n + 1).astype(int)
    return [{"type": "http.request", "body": body[a:b], "more_body": b != len(body)}
            for a, b in itertools.pairwise(cuts)]


@pytest.mark.parametrize("pieces", [1, 3, len(BODY)])
def test_a_body_in_pieces_is_read_whole(app, pieces):
    status, _, body = _call(app, "POST", "/v1/jacobian", _pieces(BODY, pieces),
                                  len(BODY))
    assert status == 200, body
    q = np.array(orjson.loads(BODY)["q"])
    expected = K.numerical_jacobian(K.assignment_arm().chain, q, "e")  # finite differences
    np.testing.assert_allclose(orjson.loads(body)["jacobian"]["matrix"], expected, atol=1e-6)


def test_a_chunked_body_of_unknown_length_is_read_whole(app):
    status, _, body = _call(app, "POST", "/v1/jacobian", _pieces(BODY, 4), None)
    assert status == 200, body
    assert np.array(orjson.loads(body)["jacobian"]["matrix"]).shape == (6, 7)


@pytest.mark.parametrize("length", [len(BODY), None])
def test_a_client_gone_before_its_body_is_answered_499(app, length):
    status, _, body = _call(app, "POST", "/v1/jacobian", _pieces(BODY, 3)[:2], length)
    assert status == 499
    assert orjson.loads(body)["detail"][0]["type"] == "client_disconnected"


def test_another_method_is_refused_405_naming_post(app):
    status, headers, body = _call(app, "GET", "/v1/jacobian", [], None)
    assert status == 405
    assert headers[b"allow"] == b"POST"
    assert orjson.loads(body)["detail"][0]["type"] == "method_not_allowed"


def test_the_answer_states_its_length_and_media_type(app):
    status, headers, body = _call(app, "POST", "/v1/jacobian", _pieces(BODY, 1), len(BODY))
    assert status == 200
    assert headers[b"content-type"] == b"application/json"
    assert int(headers[b"content-length"]) == len(body)
    report = orjson.dumps({"robot": "assignment2", "format": "markdown"})
    status, headers, body = _call(app, "POST", "/v1/report", _pieces(report, 1), len(report))
    assert status == 200
    assert headers[b"content-type"] == b"text/markdown; charset=utf-8"
    assert int(headers[b"content-length"]) == len(body)
    assert body.startswith(b"#")
