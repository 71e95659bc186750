"""Cold start, as a newcomer meets it: a package installed by ``pip install .`` into a venv of
its own (``--venv``; ``--install`` makes one in a temporary folder first, timed, and reports
its size).

Each of ``--rounds`` interleaved rounds measures, on 127.0.0.1:

1. ``kinematics-service`` started until ``/healthz`` answers and until ``/readyz`` does, and
   the idle process tree's memory (RSS, and PSS: shared pages split among the processes),
   with the kernels the installation compiled; beside it the same with numba's cache empty
   (``NUMBA_CACHE_DIR`` a new folder: everything compiles, as a first start did before the
   build compiled the kernels) and the framework's floor (``benchmarks/minimal_app.py``
   under the same uvicorn);
2. a fresh process's ``import kinematics`` and first Jacobian, beside ``import numpy``.

Targets (issue 37): first start to /healthz ≤ 5 s, idle tree ≤ 250 MB, first Jacobian
≤ 0.5 s. Every wait is bounded; every process started is stopped, also on failure. The
machine's load is printed with each round: other work on it makes every figure slower.
Run: ``python benchmarks/bench_coldstart.py --venv /tmp/fresh [--rounds 3]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.service.server import running_server, wait_until

ROOT = Path(__file__).resolve().parents[1]
MIB = 1024 * 1024
FIRST_JACOBIAN = ("import time; t = time.perf_counter(); import kinematics as K; "
                  "a = time.perf_counter(); r = K.assignment_arm(); K.jacobian(r.chain, r.q); "
                  "print(a - t, time.perf_counter() - t)")
NUMPY = "import time; t = time.perf_counter(); import numpy; print(time.perf_counter() - t)"


def install(folder: Path) -> Path:
    """A venv in ``folder`` with this repository ``pip install``-ed (not editable)."""
    venv = folder / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    started = time.monotonic()
    subprocess.run([str(venv / "bin" / "pip"), "install", "-q", str(ROOT)], check=True,
                   timeout=1800)
    print(f"pip install .: {time.monotonic() - started:.0f} s")
    return venv


def site_size(venv: Path) -> int:
    """Bytes the venv's site-packages holds."""
    (site,) = venv.glob("lib/python*/site-packages")
    return sum(path.stat().st_size for path in site.rglob("*") if path.is_file())


def serve(command: list[str], env: dict[str, str], ready: str = "/readyz"
          ) -> tuple[float, float, int, int]:
    """(s to /healthz, s to ``ready``, RSS, PSS of the idle tree) of one start."""
    started = time.monotonic()
    with running_server(command, env={"KINEMATICS_LOG_LEVEL": "warning", **env},
                        timeout=600, ready=False) as server:
        alive = time.monotonic() - started
        wait_until(server.url, ready, server.process, 600, interval=0.05)
        ready = time.monotonic() - started
        time.sleep(2.0)  # idle
        return alive, ready, server.rss_bytes(), server.pss_bytes()


def fresh(python: Path, code: str) -> list[float]:
    out = subprocess.run([str(python), "-P", "-c", code], capture_output=True, text=True,
                         check=True, timeout=600, cwd=tempfile.gettempdir())
    return [float(value) for value in out.stdout.split()]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--venv", type=Path, help="a venv with the package pip-installed")
    parser.add_argument("--install", action="store_true", help="make one first (minutes)")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    os.environ.pop("PYTHONPATH", None)  # the processes measured run the venv's own package
    with tempfile.TemporaryDirectory(prefix="bench-coldstart-") as folder:
        venv = install(Path(folder)) if args.install else args.venv
        if venv is None:
            parser.error("give --venv or --install")
        print(f"installed size (site-packages): {site_size(venv) / MIB:.0f} MB")
        binary, python = venv / "bin", venv / "bin" / "python"
        service = [str(binary / "kinematics-service")]
        floor = [str(python), "-c", "import os, uvicorn; uvicorn.run('minimal_app:app', "
                 f"app_dir={str(ROOT / 'benchmarks')!r}, log_level='warning', "
                 "port=int(os.environ['KINEMATICS_PORT']))"]
        figures: dict[str, list[tuple[float, ...]]] = {}
        for round_ in range(args.rounds):
            print(f"round {round_ + 1}: load {os.getloadavg()[0]:.1f}")
            empty = tempfile.mkdtemp(dir=folder, prefix="numba-")
            for name, command, env, ready in (
                    ("service", service, {}, "/readyz"),
                    ("service, cache empty", service, {"NUMBA_CACHE_DIR": empty}, "/readyz"),
                    ("minimal FastAPI app", floor, {}, "/healthz")):
                figures.setdefault(name, []).append(serve(command, env, ready))
                alive, ready, rss, pss = figures[name][-1]
                print(f"  {name:22} /healthz {alive:6.2f} s  /readyz {ready:6.2f} s  "
                      f"RSS {rss / MIB:4.0f} MB  PSS {pss / MIB:4.0f} MB")
            figures.setdefault("jacobian", []).append(tuple(fresh(python, FIRST_JACOBIAN)))
            figures.setdefault("numpy", []).append(tuple(fresh(python, NUMPY)))
            (imported, first), (numpy,) = figures["jacobian"][-1], figures["numpy"][-1]
            print(f"  fresh process: import kinematics {imported:.2f} s, first Jacobian "
                  f"{first:.2f} s (import numpy {numpy:.2f} s)")
        print("medians:")
        for name in ("service", "service, cache empty", "minimal FastAPI app"):
            alive, ready, rss, pss = (statistics.median(v) for v in zip(*figures[name],
                                                                        strict=True))
            print(f"  {name:22} /healthz {alive:6.2f} s  /readyz {ready:6.2f} s  "
                  f"RSS {rss / MIB:4.0f} MB  PSS {pss / MIB:4.0f} MB")
        first = statistics.median(f[1] for f in figures["jacobian"])
        alive = statistics.median(f[0] for f in figures["service"])
        rss = statistics.median(f[2] for f in figures["service"])
        print(f"targets: first start to /healthz {alive:.2f} s (≤ 5 s: "
              f"{'met' if alive <= 5 else 'missed'}), idle tree {rss / MIB:.0f} MB RSS "
              f"(≤ 250 MB: {'met' if rss <= 250 * MIB else 'missed'}), first Jacobian "
              f"{first:.2f} s (≤ 0.5 s: {'met' if first <= 0.5 else 'missed'})")


if __name__ == "__main__":
    main()
