"""``python tests/service/gc_server.py``: the service, as ``python -m service`` runs it, with
every garbage collection of its event loop's process written to ``$GC_LOG`` as it ends: the
generation and the pause, in seconds (a line each)."""

from __future__ import annotations

import gc
import os
import time
from typing import Any


def main() -> None:
    log = open(os.environ["GC_LOG"], "a", buffering=1)  # noqa: SIM115 (for the process's life)
    started = 0.0

    def record(phase: str, info: dict[str, Any]) -> None:
        nonlocal started
        if phase == "start":
            started = time.perf_counter()
        else:
            log.write(f"{info['generation']} {time.perf_counter() - started:.6f}\n")

    gc.callbacks.append(record)
    from service.server.cli import main as serve
    serve([])


if __name__ == "__main__":  # not in the compute processes (spawned: they import this too)
    main()
