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
from collections.abc import Callable, Coroutine
from typing import Annotated, Any

from fastapi import Body, Request, Response
from fastapi.routing import APIRoute
from starlette.requests import ClientDisconnect
from starlette.routing import Match
from starlette.types import Scope

from service.api import pipeline
from service.api.answer import Answer, error_answer
from service.api.errors import RequestError, error_body
from service.api.operations import OPERATIONS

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

    def matches(self, scope: Scope) -> tuple[Match, Scope]:
        if scope["type"] == "http" and "{" not in self.path:
            path, root = scope["path"], scope.get("root_path", "")
            if path != self.path and (not root or path != root + self.path):
                return Match.NONE, {}
        return super().matches(scope)


class WorkRoute(StaticRoute):
    """A POST route whose endpoint is :func:`endpoint` of an operation (by its name)."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        name = self.endpoint.__name__
        assert name in OPERATIONS, f"{name} is not an operation"

        async def handle(request: Request) -> Response:
            result = await _answer(request, name)
            request.scope["kinematics.configurations"] = result.configurations
            request.scope["kinematics.refusal"] = result.refusal
            request.scope["kinematics.work_bytes"] = result.work_bytes
            return Response(result.body, status_code=result.status,
                            media_type=result.media_type, headers=result.headers)

        return handle


async def _answer(request: Request, name: str) -> Answer:
    media, length = b"", None
    for key, value in request.scope["headers"]:  # one pass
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
    state = request.app.state
    if length is None or int(length) > INLINE_BODY_BYTES:
        # a large body (or a chunked one, of unknown size) holds an in-flight place while it
        # is read, not only while it computes: beyond the bound, 503 before reading it
        try:
            state.pool.admit()
        except RequestError as exc:
            return error_answer(exc)
        try:
            body = await _body(request)
            if body is None:
                return _GONE
            return await _computed(state, name, body, admitted=True)
        finally:
            state.pool.release()
    body = await _body(request)
    if body is None:
        return _GONE
    if len(body) > INLINE_BODY_BYTES:  # its header said otherwise
        return await _computed(state, name, body)
    prepared = pipeline.prepare(name, body, state.resolver)
    if isinstance(prepared, Answer):
        return prepared  # refused
    if prepared.loop:
        return pipeline.finish(prepared, state.resolver)
    return await _computed(state, name, prepared)


_GONE = Answer(error_body(("body",), "the connection closed before the body arrived (or its "
                          "time, KINEMATICS_BODY_TIMEOUT, ran out)", "client_disconnected"),
               status=499, refusal="client_disconnected")
"""The answer nobody reads: the client went away, or the protocol cut a slow body off."""


async def _body(request: Request) -> bytes | None:
    """The request's body, or None if the connection closed before it was all in."""
    try:
        return await request.body()
    except ClientDisconnect:
        return None


async def _computed(state: Any, name: str, job: bytes | pipeline.Plan, *,
                    admitted: bool = False) -> Answer:
    """The answer computed in a compute process (503 at once beyond the in-flight bound)."""
    try:
        result: Answer = await state.pool.run(name, job, admitted=admitted)
    except RequestError as exc:
        return error_answer(exc)
    return result
