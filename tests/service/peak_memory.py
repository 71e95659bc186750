"""Measure one request's peak working memory: ``python -m tests.service.peak_memory OP``
with the body on stdin answers it in this process (every budget lifted) and prints
``{"status", "peak", "estimate"}``: the peak resident memory above the warm process (VmHWM
after resetting it, bytes) and the service's own estimate."""

from __future__ import annotations

import gc
import json
import sys
from pathlib import Path

import kinematics as K
from service.api.chains import ChainCache, ChainResolver
from service.api.pipeline import answer
from service.settings import Settings


def _status(field: str) -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field):
            return int(line.split()[1]) * 1024
    raise LookupError(field)


def main() -> None:
    name, body = sys.argv[1], sys.stdin.buffer.read()
    K.set_threads(1)
    K.warm_up()
    settings = Settings(max_response_bytes=2**40, max_work_bytes=2**40,
                        max_configurations=10**7, max_body_bytes=2**31)
    resolver = ChainResolver(settings, ChainCache(0))
    answer(name, b'{"robot": "assignment2", "q": [[0, 0, 0, 0, 0, 0, 0]]}', resolver)  # warm
    gc.collect()
    Path("/proc/self/clear_refs").write_text("5")  # resets VmHWM to the current VmRSS
    before = _status("VmRSS:")
    result = answer(name, body, resolver)
    print(json.dumps({"status": result.status, "peak": _status("VmHWM:") - before,
                      "estimate": result.work_bytes}))


if __name__ == "__main__":
    main()
