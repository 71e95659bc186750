"""Grade a student's MATLAB classes (``POST /v1/grade``), by the library's grader
(:mod:`kinematics.grading`): the ``.m`` files or a zip, uploaded as multipart/form-data.

Bounded: the upload by :data:`MAX_UPLOAD_BYTES` (before it is parsed) and the grader's own
file limits; each grading by the sandbox's CPU, memory, process, output and wall-clock
limits; at most ``max_gradings`` at once per worker (503 beyond, at once). Octave runs in a
subprocess and the rest in a thread, off the event loop. 501 where this machine has no
Octave or cannot make the sandbox (the service never grades unsandboxed).
"""

from __future__ import annotations

import asyncio
from email.message import Message
from email.parser import BytesParser
from email.policy import HTTP

import orjson
from fastapi import APIRouter, Request
from fastapi.responses import Response

import kinematics as K
from service.api.errors import error_body
from service.api.schemas import ErrorResponse, GradeResponse
from service.server.dispatch import StaticRoute

MAX_UPLOAD_BYTES = 2 * 1024 * 1024
"""Largest upload, bytes: the grader's 1 MiB of .m files (or their zip) and the framing."""
MAX_GRADINGS = 2
"""Gradings at once per worker (each an Octave in its own sandbox); 503 beyond."""
LIMITS = K.SandboxLimits(wall_seconds=15.0, cpu_seconds=10, memory_bytes=512 << 20)
"""The sandbox's limits for a grading over HTTP (Octave runs in 256 MiB of address space:
measured; 512 MiB leave room for a student's arrays)."""

_ERROR = {"model": ErrorResponse}
router = APIRouter(prefix="/v1", tags=["grading"], route_class=StaticRoute)
_slots = asyncio.Semaphore(MAX_GRADINGS)


def _refusal(status: int, loc: tuple[str | int, ...], msg: str, kind: str,
             headers: dict[str, str] | None = None) -> Response:
    return Response(error_body(loc, msg, kind), status_code=status, headers=headers,
                    media_type="application/json")


def _too_large() -> Response:
    return _refusal(413, ("body",), f"the upload is over {MAX_UPLOAD_BYTES} bytes",
                    "too_large")


async def _body(request: Request) -> bytes | Response:
    """The body, read up to :data:`MAX_UPLOAD_BYTES` (a 413 beyond: at once when its
    Content-Length says so)."""
    declared = request.headers.get("content-length", "")
    if declared.isdigit() and int(declared) > MAX_UPLOAD_BYTES:
        return _too_large()
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > MAX_UPLOAD_BYTES:
            return _too_large()
        chunks.append(chunk)
    return b"".join(chunks)


def _parts(content_type: str, body: bytes) -> list[Message]:
    """The multipart body's parts (the standard library's MIME parser)."""
    message = BytesParser(policy=HTTP).parsebytes(
        b"Content-Type: " + content_type.encode("latin-1") + b"\r\n\r\n" + body)
    if not message.is_multipart():
        return []
    return [part for part in message.iter_parts() if isinstance(part, Message)]


def _submission(parts: list[Message]) -> K.Submission:
    """A submission from the uploaded files: one zip, or ``.m`` files."""
    files: dict[str, bytes] = {}
    for i, part in enumerate(parts):
        name = part.get_filename()
        payload = part.get_payload(decode=True)
        if not name or not isinstance(payload, bytes):
            raise K.SubmissionError("every part must be a file (a filename)",
                                  location=("files", i))
        files[name] = payload
    if len(files) == 1 and next(iter(files)).lower().endswith(".zip"):
        name, data = next(iter(files.items()))
        return K.submission_from_zip(name[:-4], data)
    return K.submission_from_files("submission", files)


@router.post(
    "/grade", summary="Grade a student's MATLAB classes", operation_id="grade_code",
    response_model=GradeResponse,
    responses={413: {**_ERROR, "description": "Upload over the size limit."},
               415: {**_ERROR, "description": "The body is not multipart/form-data."},
               422: {**_ERROR, "description": "No class file, a name that is not MATLAB's, "
                     "too many files, a broken zip: `loc` names the part."},
               501: {**_ERROR, "description": "No Octave or no sandbox on this server."},
               503: {**_ERROR, "description": "Gradings at their limit: retry after "
                     "`Retry-After` seconds."}},
    openapi_extra={"requestBody": {"required": True, "content": {"multipart/form-data": {
        "schema": {"type": "object", "required": ["files"], "properties": {"files": {
            "type": "array", "items": {"type": "string", "format": "binary"},
            "description": "geometricModel.m and/or kinematicModel.m (and helper .m files), "
            "or one .zip of them"}}}}}}})
async def grade_code(request: Request) -> Response:
    """Run the uploaded ``geometricModel.m`` / ``kinematicModel.m`` in a sandboxed GNU Octave
    on the course arm and on general chains, and judge each method: its verdict, the mistake
    named (the /v1/check catalogue plus hard_coded_robot, not_implemented, runtime_error,
    wrong_signature), and the call, robot and q that show it. Units: metres and radians."""
    problem = K.grading_unavailable()
    if problem is not None:
        return _refusal(501, (), f"grading is not available here: {problem}",
                        "not_implemented")
    content_type = request.headers.get("content-type", "")
    if not content_type.lower().startswith("multipart/form-data"):
        return _refusal(415, ("header", "content-type"), "the body must be "
                        "multipart/form-data: the .m files or a zip", "unsupported_media_type")
    body = await _body(request)
    if isinstance(body, Response):
        return body
    try:
        submission = _submission(_parts(content_type, body))
    except K.SubmissionError as exc:
        return _refusal(422, ("body", *exc.location), str(exc), exc.code)
    if _slots.locked():
        return _refusal(503, (), f"{MAX_GRADINGS} gradings are running: retry shortly",
                        "busy", {"Retry-After": "2"})
    async with _slots:
        graded = await asyncio.to_thread(K.grade_submission, submission, limits=LIMITS)
    return Response(orjson.dumps(graded.as_json()), media_type="application/json")
