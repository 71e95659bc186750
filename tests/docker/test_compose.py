"""deploy/compose.yaml run for real: replicas behind nginx answer, and one replica killed in the
middle of a run loses no request (the proxy retries it on another replica)."""

from __future__ import annotations

import os
import shutil
import subprocess
import threading
from collections.abc import Iterator
from pathlib import Path

import httpx
import numpy as np
import pytest

from tests.reference import TOL, PRINTED_bTe
from tests.service.server import free_port

from .docker import IMAGE, docker, wait_for

pytestmark = pytest.mark.skipif(not (IMAGE and os.environ.get("KINEMATICS_COMPOSE")),
                                reason="needs .ci/docker's image and a compose command")

ROOT = Path(__file__).resolve().parents[2]
PROJECT = "kinematics-test"
REPLICAS = 3
Q = [np.pi / 4, -np.pi / 4, 0.0, -np.pi / 4, 0.0, 0.15, np.pi / 4]


def compose_command() -> list[str]:
    if shutil.which("docker-compose"):
        return ["docker-compose"]
    return ["docker", "compose"]


@pytest.fixture(scope="module")
def proxy() -> Iterator[str]:
    port = free_port()
    env = {**os.environ, "KINEMATICS_IMAGE": IMAGE, "KINEMATICS_PROXY_PORT": str(port)}
    base = [*compose_command(), "-p", PROJECT, "-f", str(ROOT / "deploy" / "compose.yaml")]

    def compose(*args: str, timeout: float = 300) -> None:
        result = subprocess.run([*base, *args], env=env, capture_output=True, text=True,
                                timeout=timeout, check=False)
        assert result.returncode == 0, result.stderr[-3000:]

    try:
        compose("build", "proxy")
        compose("up", "-d", "--no-build", "--scale", f"api={REPLICAS}")
        url = f"http://127.0.0.1:{port}"
        wait_for(lambda: _answers(url), 60, "the proxy")
        # nginx sets a replica aside for 10 s (fail_timeout) when it refused a connection
        # while it was still starting: wait until every replica has answered through it
        answered: set[str] = set()
        wait_for(lambda: _answered_by(url, answered) >= REPLICAS, 90,
                 f"all {REPLICAS} replicas answering through the proxy")
        yield url
    finally:
        compose("down", "--remove-orphans", "--timeout", "5", timeout=120)


def _answers(url: str) -> bool:
    try:
        return httpx.get(url + "/readyz", timeout=2).status_code == 200
    except httpx.TransportError:
        return False


def _answered_by(url: str, answered: set[str]) -> int:
    """How many replicas have answered ``/readyz`` through the proxy so far (the last address
    of its X-Upstream: the one that answered, after any retries)."""
    try:
        r = httpx.get(url + "/readyz", timeout=2)
    except httpx.TransportError:
        return len(answered)
    if r.status_code == 200 and r.headers.get("x-upstream"):
        answered.add(r.headers["x-upstream"].split(",")[-1].strip())
    return len(answered)


def api_containers() -> list[str]:
    return docker("ps", "-q", "--filter", f"label=com.docker.compose.project={PROJECT}",
                  "--filter", "label=com.docker.compose.service=api").split()


def test_every_replica_answers_through_the_proxy(proxy):
    assert len(api_containers()) == REPLICAS
    upstreams = set()
    with httpx.Client(base_url=proxy, timeout=10) as client:
        for _ in range(6 * REPLICAS):
            r = client.post("/v1/geometry",
                            json={"robot": "assignment2", "q": Q, "frames": ["e"]})
            assert r.status_code == 200, r.text
            assert np.allclose(r.json()["base_transforms"][0], PRINTED_bTe, atol=TOL)
            upstreams.add(r.headers["x-upstream"])
    assert len(upstreams) == REPLICAS, upstreams


def test_a_replica_killed_mid_run_loses_no_request(proxy):
    total, clients, kill_after = 400, 4, 100
    statuses: list[int] = []
    errors: list[str] = []
    lock = threading.Lock()
    killed = threading.Event()
    victim = api_containers()[0]

    def work(share: int) -> None:
        with httpx.Client(base_url=proxy, timeout=30) as client:
            for _ in range(share):
                try:
                    r = client.post("/v1/jacobian", json={"robot": "assignment2", "q": Q})
                    status = r.status_code
                except httpx.HTTPError as exc:  # a lost request
                    with lock:
                        errors.append(repr(exc))
                    continue
                with lock:
                    statuses.append(status)
                    if len(statuses) == kill_after and not killed.is_set():
                        killed.set()
                        docker("kill", victim)

    threads = [threading.Thread(target=work, args=(total // clients,)) for _ in range(clients)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=300)
    assert killed.is_set()
    assert not errors, errors[:3]
    assert len(statuses) == total and set(statuses) == {200}, sorted(set(statuses))
