"""Request bodies bounded in size, as pure ASGI middleware (their time is bounded by the
protocol, :mod:`service.server.protocol`)."""

from __future__ import annotations

from starlette.exceptions import HTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from service.api.errors import body_too_large_response
from service.server.observability import BYTES_IN


class BodyGuard:
    """Refuse request bodies over ``max_bytes`` (413: at once when Content-Length says so,
    else as soon as the stream passes it). A request without a streamed (chunked) body passes
    untouched."""

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        streamed = False
        for name, value in scope["headers"]:
            if name == b"content-length":
                if not value.isdigit() or int(value) > self.max_bytes:
                    scope["kinematics.refusal"] = "body_too_large"
                    await body_too_large_response(self.max_bytes)(scope, receive, send)
                    return
            elif name == b"transfer-encoding":
                streamed = True
        if not streamed:  # no body, or as long as its Content-Length says, which is within
            await self.app(scope, receive, send)  # the bound: the HTTP parser delivers
            return  # that many bytes and no more, so they are not counted again
        received, complete = 0, False

        async def guarded_receive() -> Message:
            nonlocal received, complete
            message = await receive()
            if not complete and message["type"] == "http.request":
                received += len(message.get("body", b""))
                scope[BYTES_IN] = received
                if received > self.max_bytes:
                    scope["kinematics.refusal"] = "body_too_large"
                    raise HTTPException(status_code=413)
                complete = not message.get("more_body", False)
            return message

        await self.app(scope, guarded_receive, send)
