"""Service settings: environment variables prefixed ``KINEMATICS_``, overridable by CLI flags.

Three groups: where it listens, how much one request may ask for (checked before any work),
and how long and how much a client may hold the server (timeouts and connection limits).
"""

from __future__ import annotations

from functools import lru_cache

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

MIB = 1024 * 1024


class Settings(BaseSettings):
    """Where the service listens, what one request may cost, and how long a client may take."""

    model_config = SettingsConfigDict(env_prefix="KINEMATICS_", extra="ignore")

    # --- where -------------------------------------------------------------------------
    host: str = Field("127.0.0.1", description="Interface to bind (0.0.0.0 in the container).")
    port: int = Field(8000, ge=0, le=65535, description="TCP port (0 picks a free one).")
    workers: int = Field(1, ge=1, le=64, description="uvicorn worker processes.")
    log_level: str = Field("info", pattern="^(critical|error|warning|info|debug)$",
                           description="Log level; logs are JSON lines on stderr.")

    # --- what one request may ask for ---------------------------------------------------
    max_links: int = Field(256, ge=1, le=4096, description="Most links a chain may have.")
    max_configurations: int = Field(
        100_000, ge=1, description="Most configurations in one batch request."
    )
    max_body_bytes: int = Field(
        16 * MIB, ge=1024, description="Largest request body, bytes (413 beyond)."
    )
    max_response_bytes: int = Field(
        128 * MIB, ge=64 * 1024,
        description="Largest answer a request may ask for, bytes, estimated from the request "
        "before any work (25 bytes per number); 422 beyond.")
    max_name_length: int = Field(64, ge=1, le=1024, description="Longest frame or robot name.")

    # --- where the work runs ------------------------------------------------------------
    compute_processes: int = Field(
        2, ge=1, le=64, description="Processes per worker that parse and compute the requests "
        "too large to answer on the event loop.")
    max_in_flight: int = Field(
        8, ge=1, description="Large requests per worker being computed or waiting; beyond "
        "it, 503 with Retry-After at once.")
    request_timeout: float = Field(
        30.0, gt=0, description="Seconds a large request may compute (waiting included); "
        "504 beyond, and its process is replaced.")
    compute_memory_bytes: int = Field(
        3 * 1024 * MIB, ge=256 * MIB,
        description="Address-space limit of each compute process (bytes).")
    threads: int = Field(1, ge=1, le=64,
                         description="Threads a compute process uses for one large batch.")
    chain_cache_size: int = Field(
        128, ge=0, description="Inline chains kept built, per process, keyed by their content.")

    # --- how long a client may take -----------------------------------------------------
    header_timeout: float = Field(10.0, gt=0, description="Seconds to receive request headers.")
    body_timeout: float = Field(30.0, gt=0, description="Seconds to receive a request body.")
    write_timeout: float = Field(
        30.0, gt=0, description="Seconds a client may stall reading an answer before it is cut.")
    keep_alive_timeout: int = Field(5, ge=1, description="Seconds an idle connection is kept.")
    max_header_bytes: int = Field(16 * 1024, ge=1024,
                                  description="Largest request line plus headers (431 beyond).")
    max_connections: int = Field(
        512, ge=1, description="Concurrent connections per worker (503 beyond).")
    shutdown_timeout: float = Field(
        10.0, gt=0, description="Seconds in-flight requests get to finish on SIGTERM.")


@lru_cache
def get_settings() -> Settings:
    """The settings read from the environment, once per process."""
    return Settings()
