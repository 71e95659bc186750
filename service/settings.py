"""Service settings: environment variables prefixed ``KINEMATICS_``, overridable by CLI flags.

Three groups: where it listens, how much one request may ask for (checked before any work),
and how long and how much a client may hold the server (timeouts and connection limits).
"""

from __future__ import annotations

from functools import cached_property, lru_cache
from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

MIB = 1024 * 1024
GIB = 1024 * MIB
PROCESS_FLOOR_BYTES = 200 * MIB
"""Resident memory of one idle process of the service (the event loop's or a compute
process's): Python, numpy, numba and llvmlite, the compiled kernels. Measured: 190-200 MB."""
CGROUP_FILES = (Path("/sys/fs/cgroup/memory.max"),  # cgroup v2
                Path("/sys/fs/cgroup/memory/memory.limit_in_bytes"))  # cgroup v1
NO_CGROUP_LIMIT = 1 << 60
"""cgroup v1 writes "no limit" as a number near 2**63; anything above this is none."""


def container_memory(files: tuple[Path, ...] = CGROUP_FILES) -> int | None:
    """The memory limit of this process's container (cgroup v2, else v1), bytes; None when
    there is none."""
    for path in files:
        try:
            text = path.read_text().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) < NO_CGROUP_LIMIT:
            return int(text)
        return None  # "max", or v1's "unlimited"
    return None


class Settings(BaseSettings):
    """Where the service listens, what one request may cost, and how long a client may take."""

    model_config = SettingsConfigDict(env_prefix="KINEMATICS_", extra="ignore")

    # --- where -------------------------------------------------------------------------
    host: str = Field("127.0.0.1", description="Interface to bind (0.0.0.0 in the container).")
    port: int = Field(8000, ge=0, le=65535, description="TCP port (0 picks a free one).")
    workers: int = Field(1, ge=1, le=64, description="uvicorn worker processes.")
    log_level: str = Field("info", pattern="^(critical|error|warning|info|debug)$",
                           description="Log level; logs are JSON lines on stderr.")
    opentelemetry: bool = Field(
        False, description="FastAPI's own OpenTelemetry traces, metrics and logs, to the "
        "providers this process configures (e.g. FASTAPI_OTEL_AUTO_CONFIGURE=true and the "
        "OTEL_* variables). Off, FastAPI does not look for providers on every request (13 µs "
        "of a /healthz); the Prometheus metrics and JSON logs are on either way.")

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
    max_workspace_samples: int = Field(
        1_000_000, ge=1, description="Most samples of one /v1/workspace map (about 1 µs each "
        "for a 7-joint arm; larger maps: kinematics-workspace on a Dask cluster).")
    max_name_length: int = Field(64, ge=1, le=1024, description="Longest frame or robot name.")

    memory_bytes: int = Field(
        0, ge=0, description="Memory one worker may use, its compute processes included "
        "(bytes); 0: the container's memory limit (cgroup) divided among the workers, else "
        "1 GiB. Sizes the working-memory budget.")
    max_work_bytes: int = Field(
        0, ge=0, description="Working memory one request may need, estimated from the request "
        "before any work (its parsed body, arrays and answer; bytes); 422 beyond. 0: "
        "(memory - 200 MiB a process) / compute processes.")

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
    max_connections_per_client: int = Field(
        0, ge=0, description="Concurrent connections per worker from one client address "
        "(503 beyond); 0: a quarter of max_connections. Behind a proxy every client has the "
        "proxy's address: raise it, and let the proxy cap clients.")
    shutdown_timeout: float = Field(
        10.0, gt=0, description="Seconds in-flight requests get to finish on SIGTERM.")

    @cached_property
    def memory(self) -> int:
        """Memory this worker may use in all (bytes): ``memory_bytes``, else its share of the
        container's limit, else 1 GiB."""
        if self.memory_bytes:
            return self.memory_bytes
        limit = container_memory()
        return GIB if limit is None else limit // self.workers

    @cached_property
    def work_budget(self) -> int:
        """Working memory one request may need (bytes): ``max_work_bytes``, else what the
        memory leaves once every process's floor is counted, shared by the compute processes
        (each may run one request), and at least 64 MiB."""
        if self.max_work_bytes:
            return self.max_work_bytes
        free = self.memory - (1 + self.compute_processes) * PROCESS_FLOOR_BYTES
        return max(64 * MIB, free // self.compute_processes)

    @cached_property
    def connections_per_client(self) -> int:
        """Concurrent connections one client address may hold on this worker."""
        return self.max_connections_per_client or max(1, self.max_connections // 4)


@lru_cache
def get_settings() -> Settings:
    """The settings read from the environment, once per process."""
    return Settings()
