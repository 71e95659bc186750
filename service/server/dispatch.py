"""The route class of the computing endpoints: the request body goes to
:func:`service.api.operations.answer`, on the event loop when it is small, else in a
compute process (:mod:`service.server.pool`). FastAPI still reads each operation's
signature to document it."""

from __future__ import annotations

import logging
from collections.abc import Callable, Coroutine
from typing import Any

from fastapi import Request, Response
from fastapi.routing import APIRoute
from starlette.requests import ClientDisconnect

from service.api.budget import Offload
from service.api.errors import RequestError, error_body
from service.api.operations import OPERATIONS, Answer, Context, answer, error_answer, internal_error

log = logging.getLogger("kinematics.service")

INLINE_BODY_BYTES = 64 * 1024
"""Bodies up to this size are parsed on the event loop (well under a millisecond)."""


def _is_json(content_type: str) -> bool:
    media = content_type.split(";", 1)[0].strip().lower()
    return media == "application/json" or (media.startswith("application/")
                                             and media.endswith("+json"))


class WorkRoute(APIRoute):
    """A POST route whose endpoint is an operation of :data:`OPERATIONS` (by its name)."""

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
    content_type = next((value for key, value in request.scope["headers"]
                         if key == b"content-type"), b"").decode("latin-1")
    if not _is_json(content_type):
        said = f"'{content_type[:64]}'" if content_type else "none"
        return Answer(error_body(("header", "content-type"), "the body must be JSON: send "
                                 f"'Content-Type: application/json' (got {said})",
                                 "unsupported_media_type"), status=415,
                      refusal="unsupported_media_type")
    state = request.app.state
    length = next((value for key, value in request.scope["headers"]
                   if key == b"content-length"), None)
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
    if len(body) <= INLINE_BODY_BYTES:
        context = Context(settings=state.settings, cache=state.chain_cache, inline=True)
        try:
            return answer(name, body, context)
        except Offload:
            pass
        except Exception:
            log.exception("internal error answering %s", name)
            return internal_error()
    return await _computed(state, name, body)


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


async def _computed(state: Any, name: str, body: bytes, *, admitted: bool = False) -> Answer:
    """The answer computed in a compute process (503 at once beyond the in-flight bound)."""
    try:
        result: Answer = await state.pool.run(name, body, admitted=admitted)
    except RequestError as exc:
        return error_answer(exc)
    return result
