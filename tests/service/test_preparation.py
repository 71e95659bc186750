"""While the compiled kernels are prepared (compiled the first time after an install, loaded
from the cache after), the service answers its probes: /readyz is 503 with the step it is at,
computing routes 503 with the same reason, and its log tells each step; then 200."""

from __future__ import annotations

import asyncio
import json
import threading
import time
from pathlib import Path

import httpx
import pytest

import kinematics as K
from kinematics.runtime import Progress
from service.app import create_app
from service.settings import Settings

from .in_process import LOOPBACK
from .server import running_server, wait_until

JACOBIAN = {"robot": "assignment2"}
COMPUTE = "starting the compute processes: 0 of 1 ready"


async def _until_ready(client: httpx.AsyncClient, timeout: float) -> list[str]:
    """Poll /readyz until 200 (bounded): the reasons of the 503s on the way."""
    reasons, deadline = [], time.monotonic() + timeout
    while (r := await client.get("/readyz")).status_code == 503:
        reasons.append(r.json()["reason"])
        assert time.monotonic() < deadline, f"not ready within {timeout} s: {reasons[-1]}"
        await asyncio.sleep(0.05)
    assert r.json() == {"status": "ready", "compute_processes_in_flight": 0}
    return reasons


def _run(app_settings: Settings, body: object) -> None:
    """``body(app, client)`` with the app's lifespan entered and a client of it."""
    app = create_app(app_settings)

    async def run() -> None:
        async with app.router.lifespan_context(app):
            transport = httpx.ASGITransport(app=app, client=LOOPBACK)
            async with httpx.AsyncClient(transport=transport, base_url="http://127.0.0.1",
                                         timeout=60) as client:
                await body(app, client)  # type: ignore[operator]

    asyncio.run(run())


def test_readyz_and_the_routes_say_which_step_is_being_prepared(monkeypatch):
    at_step, release = threading.Event(), threading.Event()

    def held(parallel: bool = False, progress: Progress | None = None) -> None:
        assert progress is not None
        progress(1, 2, "held here")
        at_step.set()
        release.wait(60)
        progress(2, 2, "the last")

    monkeypatch.setattr(K, "warm_up", held)

    async def body(app, client: httpx.AsyncClient) -> None:
        assert await asyncio.to_thread(at_step.wait, 30)
        assert (await client.get("/healthz")).status_code == 200  # alive meanwhile
        r = await client.get("/readyz")
        assert r.status_code == 503
        assert r.json() == {"status": "starting", "compute_processes_in_flight": 0,
                            "reason": "preparing the compiled kernels: step 1 of 2 (held here)"}
        assert (await client.head("/readyz")).status_code == 503
        r = await client.post("/v1/jacobian", json=JACOBIAN)
        assert r.status_code == 503 and r.headers["retry-after"] == "1"
        assert r.json() == {"detail": [{
            "loc": [], "type": "starting", "msg": "the service is starting (preparing the "
            "compiled kernels: step 1 of 2 (held here)); retry shortly"}]}
        release.set()
        assert await app.state.preparation.wait()
        reasons = await _until_ready(client, 120)
        assert set(reasons) <= {COMPUTE}  # after the kernels, only the compute process
        assert (await client.head("/readyz")).status_code == 200
        assert (await client.post("/v1/jacobian", json=JACOBIAN)).status_code == 200

    _run(Settings(log_level="warning", compute_processes=1), body)


def test_a_failed_preparation_keeps_the_service_unready_and_says_so(monkeypatch):
    def broken(parallel: bool = False, progress: Progress | None = None) -> None:
        raise RuntimeError("no compiler today")

    monkeypatch.setattr(K, "warm_up", broken)

    async def body(app, client: httpx.AsyncClient) -> None:
        assert not await app.state.preparation.wait()
        r = await client.get("/readyz")
        assert r.status_code == 503 and r.json()["reason"] == (
            "preparing the compiled kernels failed (the server's log has the error)")
        assert (await client.post("/v1/jacobian", json=JACOBIAN)).status_code == 503
        assert app.state.pool.reason == COMPUTE  # never started: nothing to serve with

    _run(Settings(log_level="critical", compute_processes=1), body)


@pytest.mark.timeout(900)
def test_a_first_start_compiles_in_the_background_and_logs_each_step(tmp_path: Path):
    """The real first start: numba's cache empty (NUMBA_CACHE_DIR), so every kernel compiles.
    /healthz answers at once, /readyz tells each step, the log too, in order."""
    log = tmp_path / "server.log"
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "numba"), "KINEMATICS_LOG_LEVEL": "info",
           "KINEMATICS_COMPUTE_PROCESSES": "1"}
    started = time.monotonic()
    with running_server(env=env, log=log, ready=False, timeout=120) as server:
        alive = time.monotonic() - started
        reasons = []
        with httpx.Client(base_url=server.url, timeout=30) as client:
            deadline = time.monotonic() + 800
            while (r := client.get("/readyz")).status_code == 503:
                if not reasons or reasons[-1] != r.json()["reason"]:
                    reasons.append(r.json()["reason"])
                assert time.monotonic() < deadline, reasons
                time.sleep(0.2)
            assert client.post("/v1/jacobian", json=JACOBIAN).status_code == 200
        wait_until(server.url, "/readyz", server.process, 5)
        for _ in range(100):  # bounded: the log writer batches its lines (0.1 s at most)
            messages = [json.loads(line)["message"] for line in server.log_lines()
                        if '"kinematics.service"' in line]
            if "compute process 1 of 1 ready" in messages:
                break
            time.sleep(0.05)
    steps = [m for m in messages if m.startswith("preparing the compiled kernels: step")]
    assert len(steps) == 4 and steps == sorted(steps), messages
    assert steps[0] == "preparing the compiled kernels: step 1 of 4 (poses and Jacobians " \
        "of one configuration)" and steps[-1].endswith("step 4 of 4 (workspace maps)")
    assert messages[0].startswith("preparing the compiled kernels (compiled once")
    after = messages.index(steps[-1]) + 1
    assert messages[after].startswith("the compiled kernels are ready (")
    # then the compute process (other lines may come between: folders swept, say)
    assert "compute process 1 of 1 ready" in messages[after + 1:], messages
    # /readyz told the same steps, then the compute process
    assert set(reasons) <= {*steps, "preparing the compiled kernels", COMPUTE}, reasons
    # alive while compiling: the server answered before its kernels were ready
    assert alive < 30 and reasons[0].startswith("preparing"), (alive, reasons)
