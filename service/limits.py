"""Request bodies: bounded in size and in time, as pure ASGI middleware."""

from __future__ import annotations

import asyncio

from starlette.exceptions import HTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from .errors import body_too_large_response


class BodyGuard:
    """Refuse request bodies over ``max_bytes`` (413: at once when Content-Length says so,
    else as soon as the stream passes it) and bodies not received within ``timeout`` seconds
    of the request's start (408, connection closed)."""

    def __init__(self, app: ASGIApp, max_bytes: int, timeout: float) -> None:
        self.app = app
        self.max_bytes = max_bytes
        self.timeout = timeout

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        for name, value in scope["headers"]:
            if name == b"content-length":
                if not value.isdigit() or int(value) > self.max_bytes:
                    scope["kinematics.refusal"] = "body_too_large"
                    await body_too_large_response(self.max_bytes)(scope, receive, send)
                    return
                break
        deadline = asyncio.get_running_loop().time() + self.timeout
        received, complete = 0, False

        async def guarded_receive() -> Message:
            nonlocal received, complete
            if complete:  # the body is in: later receives (disconnect) are not timed
                return await receive()
            try:
                async with asyncio.timeout_at(deadline):
                    message = await receive()
            except TimeoutError:
                scope["kinematics.refusal"] = "body_timeout"
                raise HTTPException(status_code=408, headers={"connection": "close"}) from None
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_bytes:
                    scope["kinematics.refusal"] = "body_too_large"
                    raise HTTPException(status_code=413)
                complete = not message.get("more_body", False)
            return message

        await self.app(scope, guarded_receive, send)
