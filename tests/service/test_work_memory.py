"""Working memory: every request's estimate, made before any work, holds its measured peak;
a request over the budget is a 422 that names the estimate, the limit and the setting; the
budget comes from the container's memory; and the reproductions of the budget issue keep the
real server's processes, all together, under 1 GiB at the default settings.

The peaks are measured, not modelled: the resident memory a compute process gains answering
one request (``tests/service/peak_memory.py``: VmHWM after resetting it).
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import numpy as np
import orjson
import pytest

from service.api.chains import ChainCache, ChainResolver
from service.api.pipeline import answer
from service.settings import GIB, MIB, PROCESS_FLOOR_BYTES, Settings, container_memory

from .server import Server, running_server
from .test_errors import only_error

ROOT = Path(__file__).resolve().parents[2]
TURN = [[0.0, -1.0, 0.0, 0.1], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.05], [0, 0, 0, 1.0]]
TWIST = [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.05], [0.0, 1.0, 0.0, 0.1], [0, 0, 0, 1.0]]


def chain(links: int, moving: int | None = None) -> dict:
    """A spatial chain of ``links`` links (the first ``moving`` of them revolute)."""
    moving = links if moving is None else moving
    return {"links": [{"transform": TWIST if i % 2 else TURN,
                       "joint": "revolute" if i < moving else "fixed"} for i in range(links)]}


def q(rows: int, dof: int, seed: int = 0) -> list[list[float]]:
    return np.random.default_rng(seed).uniform(-1, 1, (rows, dof)).round(4).tolist()


GOAL = {"position": [0.3, 0.2, 0.4]}
CASES = {  # operation, body: each near 100-300 MB of working memory
    "geometry, every output": ("geometry", {"chain": chain(256), "q": q(600, 256),
                                            "jacobian": {}}),
    "transform, one frame": ("transform", {"chain": chain(256), "q": q(8000, 256),
                                           "frame": 200, "wrt": 3}),
    "jacobian": ("jacobian", {"chain": chain(256), "q": q(2000, 256)}),
    "jacobian of a point, frame axes": ("jacobian", {
        "chain": chain(256), "q": q(2000, 256), "point": [0.1, 0, 0], "reference": "frame",
        "rows": "linear_first"}),
    "jacobian with J-dot": ("jacobian", {"chain": chain(256), "q": q(1000, 256),
                                         "qdot": q(1000, 256, seed=1)}),
    "velocity of a point": ("velocity", {"chain": chain(256), "q": q(4000, 256),
                                         "qdot": q(4000, 256, seed=1), "point": [0.1, 0, 0]}),
    "ik, many goals": ("ik", {"chain": chain(256, moving=1), "goals": [GOAL] * 30_000,
                              "max_iterations": 1, "restarts": 0}),
    "simulate, many goals": ("simulate", {"chain": chain(256), "q0": [0.1] * 256,
                                          "goals": [GOAL] * 4000, "dt": 0.01,
                                          "duration": 0.01}),
    "simulate, many steps": ("simulate", {"robot": "panda", "goals": [GOAL] * 1000,
                                          "dt": 0.01, "duration": 2}),
    "trajectory, a quintic": ("trajectory", {"robot": "panda", "q1": [0.5] * 7,
                                             "duration": 3600, "samples": 100_000}),
    "trajectory, a line": ("trajectory", {
        "robot": "panda", "space": "cartesian",
        "start": {"position": [0.307, 0.0, 0.59], "quaternion": [0, 1, 0, 0]},
        "end": {"position": [0.4, 0.1, 0.4], "quaternion": [0, 1, 0, 0]}, "duration": 3600,
        "samples": 100_000}),
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_estimate_holds_the_measured_peak(case):
    """Estimate ≥ the measured peak (the budget is safe), ≤ 2.5 × it (and not idle)."""
    name, body = CASES[case]
    run = subprocess.run([sys.executable, "-m", "tests.service.peak_memory", name],
                         input=orjson.dumps(body), capture_output=True, cwd=ROOT, timeout=300,
                         check=True)
    figures = json.loads(run.stdout.splitlines()[-1])
    assert figures["status"] == 200
    peak, estimate = figures["peak"], figures["estimate"]
    assert peak > 30 * MIB, f"{case}: too small to measure ({peak / MIB:.0f} MiB)"
    assert peak <= estimate <= 2.5 * peak, \
        f"{case}: measured {peak / MIB:.0f} MiB, estimated {estimate / MIB:.0f} MiB"


def _answer(name: str, body: dict | bytes, **settings: int) -> tuple[int, dict]:
    text = body if isinstance(body, bytes) else orjson.dumps(body)
    result = answer(name, text, ChainResolver(Settings(**settings), ChainCache(0)))
    return result.status, orjson.loads(bytes(result.body))


def test_a_request_over_the_budget_is_a_422_naming_estimate_limit_and_setting():
    status, body = _answer("jacobian", CASES["jacobian"][1], max_work_bytes=64 * MIB)
    error = body["detail"][0]
    assert status == 422 and error["type"] == "work_too_large" and error["loc"] == ["body"]
    assert "over the limit of 64 MiB" in error["msg"] and "MiB of working memory" in error["msg"]
    assert "KINEMATICS_MAX_WORK_BYTES" in error["msg"]
    assert _answer("jacobian", CASES["jacobian"][1], max_work_bytes=GIB)[0] == 200


def test_a_body_too_large_to_parse_is_refused_from_its_commas_before_parsing():
    """Not JSON at all, yet refused for its size once parsed: it was never parsed."""
    status, body = _answer("jacobian", b"[" + b"0," * 2_000_000, max_work_bytes=64 * MIB)
    assert status == 422 and body["detail"][0]["type"] == "work_too_large"
    assert "parsing this body (4,000,001 bytes)" in body["detail"][0]["msg"]


@pytest.fixture
def cgroup(tmp_path: Path) -> Iterator[Path]:
    yield tmp_path


@pytest.mark.parametrize(("v2", "v1", "expected"), [
    ("1073741824\n", None, GIB),
    ("max\n", "536870912", None),  # v2 says no limit: v1's file is not consulted
    (None, "536870912\n", 512 * MIB),
    (None, "9223372036854771712\n", None),  # v1's "no limit"
    (None, None, None),
])
def test_the_container_memory_is_read_from_cgroup_v2_else_v1(tmp_path, v2, v1, expected):
    files = (tmp_path / "memory.max", tmp_path / "memory.limit_in_bytes")
    for path, text in zip(files, (v2, v1), strict=True):
        if text is not None:
            path.write_text(text)
    assert container_memory(files) == expected


def test_the_work_budget_is_the_memory_left_by_every_process_floor():
    """1 GiB, two compute processes: (1024 - 3 × 200) / 2 = 212 MiB each."""
    assert PROCESS_FLOOR_BYTES == 200 * MIB
    assert Settings(memory_bytes=GIB).work_budget == 212 * MIB
    assert Settings(memory_bytes=1536 * MIB, compute_processes=2).work_budget == 468 * MIB
    assert Settings(memory_bytes=GIB, compute_processes=4).work_budget == 64 * MIB  # floor
    assert Settings(memory_bytes=GIB, max_work_bytes=300 * MIB).work_budget == 300 * MIB


def test_the_container_limit_is_shared_among_the_workers(monkeypatch):
    monkeypatch.setattr("service.settings.container_memory", lambda: 4 * GIB)
    assert Settings(workers=2).memory == 2 * GIB
    assert Settings(workers=2, memory_bytes=GIB).memory == GIB


# --- the real server at the default settings --------------------------------------------

ISSUE_REPRODUCTIONS = {  # the budget issue's, at its sizes
    "velocity 16,000 x 256 with a point": ("velocity", b'{"chain": ' + orjson.dumps(chain(256))
                                           + b', "point": [0.1, 0, 0], "q": ['
                                           + b",".join([b"[" + b",".join([b"0"] * 256) + b"]"]
                                                       * 16_000) + b'], "qdot": ['
                                           + b",".join([b"[" + b",".join([b"0"] * 256) + b"]"]
                                                       * 16_000) + b"]}"),
    "ik 256 links x 2,000 goals": ("ik", orjson.dumps({
        "chain": chain(256), "goals": [GOAL] * 2000, "max_iterations": 1, "restarts": 0})),
    "ik 256 links (1 moving) x 30,000 goals": ("ik", orjson.dumps({
        "chain": chain(256, moving=1), "goals": [GOAL] * 30_000, "max_iterations": 1,
        "restarts": 0})),
    "simulate 256 links x 50,000 goals x 2 steps": ("simulate", orjson.dumps({
        "chain": chain(256), "q0": [0.1] * 256, "goals": [GOAL] * 50_000, "dt": 0.01,
        "duration": 0.01})),
    "simulate 256 links x 5,000 goals x 2 steps": ("simulate", orjson.dumps({
        "chain": chain(256), "q0": [0.1] * 256, "goals": [GOAL] * 5_000, "dt": 0.01,
        "duration": 0.01})),
    "jacobian 256 x 2,500, near the largest accepted": ("jacobian", orjson.dumps({
        "chain": chain(256), "q": q(2500, 256)})),
}


@pytest.fixture(scope="module")
def fresh_server() -> Iterator[Server]:
    with running_server() as srv:
        yield srv


def test_the_issue_reproductions_stay_under_1_gib_two_at_a_time(fresh_server):
    """Each answered 200 or refused 422 before its work; the server and its compute
    processes, each process's peak summed, stay under 1 GiB."""
    def one(case: str) -> tuple[str, int, str]:
        name, body = ISSUE_REPRODUCTIONS[case]
        with httpx.Client(base_url=fresh_server.url, timeout=120) as client:
            r = client.post(f"/v1/{name}", content=body,
                            headers={"content-type": "application/json"})
        kind = only_error(r)["type"] if r.status_code != 200 else ""
        return case, r.status_code, kind

    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(one, list(ISSUE_REPRODUCTIONS) * 2))
    for case, status, kind in results:
        assert status == 200 or (status == 422 and kind in ("work_too_large",
                                                            "response_too_large")), (case, kind)
    statuses = {case: status for case, status, _ in results}
    assert statuses["jacobian 256 x 2,500, near the largest accepted"] == 200
    assert statuses["velocity 16,000 x 256 with a point"] == 422
    peak = fresh_server.peak_bytes()
    assert peak < GIB, f"{peak / MIB:.0f} MiB"
