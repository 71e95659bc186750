"""Service settings: environment variables prefixed ``KINEMATICS_``, overridable by CLI flags."""

from __future__ import annotations

from functools import lru_cache

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    """Where the service listens and how much one request may ask for."""

    model_config = SettingsConfigDict(env_prefix="KINEMATICS_", extra="ignore")

    host: str = Field("127.0.0.1", description="Interface to bind (0.0.0.0 in the container).")
    port: int = Field(8000, ge=0, le=65535, description="TCP port (0 picks a free one).")
    workers: int = Field(1, ge=1, le=64, description="uvicorn worker processes.")
    log_level: str = Field("info", description="uvicorn log level.")
    max_links: int = Field(256, ge=1, description="Most links a chain may have.")
    max_configurations: int = Field(
        100_000, ge=1, description="Most configurations in one batch request."
    )
    max_body_bytes: int = Field(
        32 * 1024 * 1024, ge=1024, description="Largest request body, bytes (413 beyond)."
    )


@lru_cache
def get_settings() -> Settings:
    """The settings read from the environment, once per process."""
    return Settings()
