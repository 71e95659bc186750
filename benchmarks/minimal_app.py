"""The framework floor for bench_service.py: a minimal FastAPI app answering ``/healthz``
with ``ORJSONResponse``, served by the same uvicorn, httptools and uvloop as the service."""

from fastapi import FastAPI
from fastapi.responses import ORJSONResponse

app = FastAPI()


@app.get("/healthz", response_class=ORJSONResponse)
async def healthz() -> ORJSONResponse:
    return ORJSONResponse({"status": "ok"})
