"""The report, as a user meets it: ``kinematics-report`` end to end (a new process each time:
interpreter start, imports, the model, rendering, the PDF) for every format and engine, and
``POST /v1/report`` on the real server (uvicorn on 127.0.0.1), one request at a time and 8 at
once.

Each line gives the median of the runs and its ratio to a baseline measured in the same run:
the command's floor (``python -c "import kinematics"``: the interpreter and the library it
cannot start without), and for the PDF the LuaLaTeX route it replaces (when lualatex is on
PATH). Targets (issue 19): every format <= 1.0 s end to end, the PDF stage <= 0.3 s on top of
Markdown, a PDF over HTTP <= 0.3 s in the server. All loops are bounded.

Run: ``python benchmarks/bench_report.py [--runs N]``.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.service.server import running_server


def median_seconds(command: list[str], runs: int, cwd: str) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(command, cwd=cwd, check=True, capture_output=True, timeout=300)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def cli_lines(runs: int) -> None:
    report = [str(Path(sys.executable).with_name("kinematics-report")), "--force"]
    cases = [("markdown", ["--format", "markdown", "-o", "r.md"]),
             ("latex", ["--format", "latex", "-o", "r.tex"]),
             ("pdf, typst", ["--format", "pdf", "-o", "r.pdf"])]
    if shutil.which("lualatex"):
        cases.append(("pdf, lualatex", ["--format", "pdf", "--pdf-engine", "lualatex",
                                        "-o", "r.pdf"]))
    with tempfile.TemporaryDirectory() as folder:
        floor = median_seconds([sys.executable, "-c", "import kinematics"], runs, folder)
        print(f"kinematics-report end to end, median of {runs} (floor: python -c 'import "
              f"kinematics' = {floor:.3f} s)")
        seconds = {name: median_seconds(report + args, runs, folder) for name, args in cases}
    for name, value in seconds.items():
        print(f"  {name:<15}{value:8.3f} s   {value / floor:5.2f}x the floor   "
              f"target <= 1.0 s: {'met' if value <= 1.0 else 'MISSED'}")
    stage = seconds["pdf, typst"] - seconds["markdown"]
    print(f"  PDF stage (typst pdf - markdown): {stage:.3f} s   target <= 0.3 s: "
          f"{'met' if stage <= 0.3 else 'MISSED'}")
    if "pdf, lualatex" in seconds:
        print(f"  typst PDF is {seconds['pdf, lualatex'] / seconds['pdf, typst']:.1f}x faster "
              "than the lualatex PDF")


def http_lines(runs: int) -> None:
    body = {"robot": "assignment2", "format": "pdf"}
    with running_server(env={"KINEMATICS_WORKERS": "1"}) as server, \
            httpx.Client(base_url=server.url, timeout=120) as client:
        for _ in range(3):  # warm the compute processes
            client.post("/v1/report", json=body).raise_for_status()

        def timed(payload: dict[str, object]) -> float:
            start = time.perf_counter()
            client.post("/v1/report", json=payload).raise_for_status()
            return time.perf_counter() - start

        markdown = statistics.median(timed({**body, "format": "markdown"}) for _ in range(runs))
        pdf = statistics.median(timed(body) for _ in range(runs))
        print(f"POST /v1/report on 127.0.0.1, one at a time, median of {runs}")
        print(f"  markdown       {markdown:8.3f} s")
        print(f"  pdf, typst     {pdf:8.3f} s   {pdf / markdown:5.2f}x markdown   "
              f"target <= 0.3 s: {'met' if pdf <= 0.3 else 'MISSED'}")
        if shutil.which("lualatex"):
            tex = statistics.median(timed({**body, "pdf_engine": "lualatex"}) for _ in range(3))
            print(f"  pdf, lualatex  {tex:8.3f} s   typst is {tex / pdf:.1f}x faster")

        def one(_: int) -> float:
            with httpx.Client(base_url=server.url, timeout=120) as own:
                start = time.perf_counter()
                own.post("/v1/report", json=body).raise_for_status()
                return time.perf_counter() - start

        start = time.perf_counter()
        with ThreadPoolExecutor(8) as pool:
            each = list(pool.map(one, range(8)))
        wall = time.perf_counter() - start
        print(f"  8 at once      {wall:8.3f} s wall, slowest {max(each):.3f} s, "
              f"{8 / wall:.1f} PDFs/s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    cli_lines(args.runs)
    http_lines(max(args.runs, 10))


if __name__ == "__main__":
    main()
