"""The framework floor for bench_service.py: a minimal FastAPI app answering ``/healthz``
with ``ORJSONResponse``, served by the same uvicorn, httptools and uvloop as the service."""

import warnings

from fastapi import FastAPI
from fastapi.responses import ORJSONResponse

# FastAPI (0.168 here) deprecates ORJSONResponse in favour of its own encoding; the floor stays the
# one the throughput targets were set against (its warning would only clutter the output)
warnings.filterwarnings("ignore", message="ORJSONResponse is deprecated")

app = FastAPI()


@app.get("/healthz", response_class=ORJSONResponse)
async def healthz() -> ORJSONResponse:
    return ORJSONResponse({"status": "ok"})
