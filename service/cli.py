"""``kinematics-service``: start the API under uvicorn."""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence

import uvicorn

from .settings import Settings

_FLAGS = {
    "host": "interface to bind",
    "port": "TCP port",
    "workers": "worker processes",
    "log_level": "uvicorn log level",
    "max_links": "most links per chain",
    "max_configurations": "most configurations per request",
    "max_body_bytes": "largest request body in bytes",
}


def main(argv: Sequence[str] | None = None) -> None:
    """Parse flags (defaults from ``KINEMATICS_*`` variables) and run uvicorn."""
    defaults = Settings()
    parser = argparse.ArgumentParser(prog="kinematics-service", description=__doc__)
    for field, help_text in _FLAGS.items():
        default = getattr(defaults, field)
        parser.add_argument(f"--{field.replace('_', '-')}", type=type(default), default=default,
                            help=f"{help_text} (env KINEMATICS_{field.upper()}, default {default})")
    args = parser.parse_args(argv)
    settings = Settings(**{field: getattr(args, field) for field in _FLAGS})
    # Worker processes rebuild the settings from the environment: hand them the final values.
    for field in _FLAGS:
        os.environ[f"KINEMATICS_{field.upper()}"] = str(getattr(settings, field))
    uvicorn.run(
        "service.main:create_app",
        factory=True,
        host=settings.host,
        port=settings.port,
        workers=settings.workers,
        log_level=settings.log_level,
    )
