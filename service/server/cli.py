"""``kinematics-service``: start the API under uvicorn."""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from collections.abc import Sequence
from typing import Any

import uvicorn
from pydantic import ValidationError

from service.server import scratch
from service.server.protocol import GuardedHttpToolsProtocol
from service.settings import Settings

METRICS_PREFIX = "kinematics-metrics"
"""The workers' metrics folder: ``/tmp/kinematics-metrics-<server pid>-…``."""


def main(argv: Sequence[str] | None = None) -> None:
    """Parse flags (defaults from ``KINEMATICS_*`` variables) and run uvicorn."""
    try:
        defaults = Settings()
    except ValidationError as exc:
        sys.exit(f"kinematics-service: {_problems(exc, env=True)}")
    parser = argparse.ArgumentParser(prog="kinematics-service", description=__doc__)
    for name, field in Settings.model_fields.items():
        default = getattr(defaults, name)
        how: dict[str, Any] = ({"action": argparse.BooleanOptionalAction}
                               if isinstance(default, bool) else {"type": type(default)})
        parser.add_argument(f"--{name.replace('_', '-')}", default=default, **how,
                            help=f"{field.description} (env KINEMATICS_{name.upper()}, "
                            f"default {default})")
    args = parser.parse_args(argv)
    try:
        settings = Settings(**{name: getattr(args, name) for name in Settings.model_fields})
    except ValidationError as exc:
        parser.exit(2, f"kinematics-service: {_problems(exc, env=False)}\n")
    # Worker processes rebuild the settings from the environment: hand them the final values.
    for name in Settings.model_fields:
        os.environ[f"KINEMATICS_{name.upper()}"] = str(getattr(settings, name))
    metrics_folder = None
    if settings.workers > 1:  # the workers' metrics in files, summed by /metrics
        scratch.sweep(METRICS_PREFIX)
        metrics_folder = scratch.make(METRICS_PREFIX)
        os.environ["PROMETHEUS_MULTIPROC_DIR"] = metrics_folder
    try:
        _run(settings)
    finally:
        if metrics_folder is not None:
            shutil.rmtree(metrics_folder, ignore_errors=True)


def _run(settings: Settings) -> None:
    """uvicorn with the service's protocol and bounds."""
    uvicorn.run(
        "service.app:create_app",
        factory=True,
        host=settings.host,
        port=settings.port,
        workers=settings.workers,
        log_level=settings.log_level,
        access_log=False,
        http=GuardedHttpToolsProtocol,
        loop="auto",
        timeout_keep_alive=settings.keep_alive_timeout,
        timeout_graceful_shutdown=settings.shutdown_timeout,  # type: ignore[arg-type]
        limit_concurrency=settings.max_connections,
        log_config=None,
    )


def _problems(exc: ValidationError, *, env: bool) -> str:
    """A one-line account of invalid settings, naming the flag or variable."""
    from service.api.errors import message  # the app's, loaded only for this

    parts = []
    for error in exc.errors():
        name = str(error["loc"][0]) if error["loc"] else "?"
        where = f"KINEMATICS_{name.upper()}" if env else f"--{name.replace('_', '-')}"
        parts.append(f"{where}: {message(error)}")
    return "; ".join(parts)
