"""Where each computing request runs, decided once: a body that is small is parsed, validated
and costed on the event loop, then answered there when its plan is small too, else its plan
(the validated request) goes to a compute process as it is; a large body goes to a compute
process unparsed. Nothing is parsed twice (:mod:`service.api.pipeline` has the steps).

:class:`WorkRoute` is the route class of these endpoints: it reads the body itself (with the
limits above) instead of FastAPI's body handling, which would parse it with the standard
library and validate it without the running settings. FastAPI reads the signature that
:func:`endpoint` gives each path only to document it.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Annotated, Any

from fastapi import Body
from fastapi.routing import APIRoute
from starlette.routing import Match
from starlette.types import Receive, Scope, Send

from service.api import pipeline
from service.api.answer import Answer, error_answer
from service.api.errors import RequestError, error_body
from service.api.operations import OPERATIONS
from service.server.observability import BYTES_IN

INLINE_BODY_BYTES = 64 * 1024
"""Bodies up to this size are parsed on the event loop (well under a millisecond)."""


def endpoint(name: str) -> Callable[..., Any]:
    """A stand-in for operation ``name`` whose signature FastAPI documents: the body, of the
    operation's model (:class:`WorkRoute` answers the requests)."""
    operation = OPERATIONS[name]

    def document(request: Any) -> Any:  # pragma: no cover (never called)
        raise AssertionError("WorkRoute answers this path")

    document.__name__ = name
    document.__doc__ = operation.function.__doc__
    document.__signature__ = inspect.Signature([inspect.Parameter(  # type: ignore[attr-defined]
        "request", inspect.Parameter.POSITIONAL_OR_KEYWORD,
        annotation=Annotated[operation.model, Body()])])
    return document


def _is_json(content_type: str) -> bool:
    media = content_type.split(";", 1)[0].strip().lower()
    return media == "application/json" or (media.startswith("application/")
                                             and media.endswith("+json"))


class StaticRoute(APIRoute):
    """An APIRoute that tells a request for another path apart by comparing the path, before
    FastAPI's matching: a request meets every route before its own, and FastAPI's matching
    costs about a microsecond a route (a tenth of a Jacobian's time on the loop, when it was
    the tenth route). Paths with parameters are matched as FastAPI does."""

    def __init__(self, path: str, endpoint: Callable[..., Any], **kwargs: Any) -> None:
        super().__init__(path, endpoint, **kwargs)
        self._static = "{" not in self.path

    def matches(self, scope: Scope) -> tuple[Match, Scope]:
        path = scope["path"]
        if path != self.path and self._static and scope["type"] == "http":
            root = scope.get("root_path", "")
            if not root or path != root + self.path:
                return _NO_MATCH
        return super().matches(scope)


_NO_MATCH: tuple[Match, Scope] = (Match.NONE, {})
"""What a route answers for another path (the router reads no scope from it)."""


class WorkRoute(StaticRoute):
    """A POST route whose endpoint is :func:`endpoint` of an operation (by its name), answered
    as plain ASGI: the body read from ``receive``, the answer sent as it is. Starlette's
    request and response objects and FastAPI's per-request exit stacks would add a tenth to a
    small request's time and nothing to it (these routes have no dependencies); exceptions
    still reach the app's handlers, which wrap every route."""

    def __init__(self, path: str, endpoint: Callable[..., Any], **kwargs: Any) -> None:
        super().__init__(path, endpoint, **kwargs)
        self.operation = endpoint.__name__
        assert self.operation in OPERATIONS, f"{self.operation} is not an operation"

    async def handle(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["method"] != "POST":  # 405, with Allow
            await super().handle(scope, receive, send)
            return
        result = await _answer(scope, receive, self.operation)
        scope["kinematics.configurations"] = result.configurations
        scope["kinematics.refusal"] = result.refusal
        scope["kinematics.work_bytes"] = result.work_bytes
        headers = [(b"content-length", str(len(result.body)).encode("latin-1")),
                   (b"content-type", result.media_type.encode("latin-1"))]
        if result.headers:  # most answers have none (a comprehension is a call)
            headers += [(key.lower().encode("latin-1"), value.encode("latin-1"))
                        for key, value in result.headers.items()]
        await send({"type": "http.response.start", "status": result.status,
                    "headers": headers})
        await send({"type": "http.response.body", "body": result.body})


async def _answer(scope: Scope, receive: Receive, name: str) -> Answer:
    state = scope["app"].state
    preparation = state.preparation
    if preparation is not None and not preparation.done:  # no kernel compiled on the loop
        return error_answer(RequestError(
            (), f"the service is starting ({preparation.reason}); retry shortly", "starting",
            status=503, headers={"retry-after": "1"}))
    media, length = b"", None
    for key, value in scope["headers"]:  # one pass
        if key == b"content-type":
            media = value
        elif key == b"content-length":
            length = value
    content_type = media.decode("latin-1")
    if content_type != "application/json" and not _is_json(content_type):
        said = f"'{content_type[:64]}'" if content_type else "none"
        return Answer(error_body(("header", "content-type"), "the body must be JSON: send "
                                 "'Content-Type: application/json' (got "
                                 f"{said})", "unsupported_media_type"), status=415,
                      refusal="unsupported_media_type")
    if length is None or int(length) > INLINE_BODY_BYTES:
        # a large body (or a chunked one, of unknown size) holds an in-flight place while it
        # is read, not only while it computes: beyond the bound, 503 before reading it
        try:
            state.pool.admit()
        except RequestError as exc:
            return error_answer(exc)
        try:
            body = await _body(scope, receive)
            if body is None:
                return _GONE
            return await _computed(state, name, body, admitted=True)
        finally:
            state.pool.release()
    body = await _body(scope, receive)
    if body is None:
        return _GONE
    if len(body) > INLINE_BODY_BYTES:  # its header said otherwise
        return await _computed(state, name, body)
    answered = pipeline.answer_on_loop(name, body, state.resolver)
    if isinstance(answered, Answer):
        return answered  # on the loop, or refused
    return await _computed(state, name, answered)


_GONE = Answer(error_body(("body",), "the connection closed before the body arrived (or its "
                          "time, KINEMATICS_BODY_TIMEOUT, ran out)", "client_disconnected"),
               status=499, refusal="client_disconnected")
"""The answer nobody reads: the client went away, or the protocol cut a slow body off."""


async def _body(scope: Scope, receive: Receive) -> bytes | None:
    """The request's body, or None if the connection closed before it was all in (its size
    recorded for the access log either way: :data:`BYTES_IN`)."""
    message = await receive()
    if message["type"] != "http.request":
        return None
    body: bytes = message.get("body", b"")
    scope[BYTES_IN] = len(body)
    if not message.get("more_body", False):
        return body
    chunks = [body]
    while message.get("more_body", False):
        message = await receive()
        if message["type"] != "http.request":
            return None
        chunks.append(message.get("body", b""))
        scope[BYTES_IN] += len(chunks[-1])
    return b"".join(chunks)


async def _computed(state: Any, name: str, job: bytes | pipeline.Plan, *,
                    admitted: bool = False) -> Answer:
    """The answer computed in a compute process (503 at once beyond the in-flight bound)."""
    try:
        result: Answer = await state.pool.run(name, job, admitted=admitted)
    except RequestError as exc:
        return error_answer(exc)
    return result
