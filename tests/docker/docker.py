"""A small driver of the Docker CLI for the container tests: run, inspect, wait, clean up."""

from __future__ import annotations

import json
import os
import subprocess
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import httpx

IMAGE = os.environ.get("KINEMATICS_DOCKER_IMAGE", "")
LABEL = "kinematics-test"  # every container of the tests carries it; .ci/docker removes them


def docker(*args: str, timeout: float = 120.0, check: bool = True) -> str:
    """Run ``docker args`` and return its stdout (raises with stderr on failure)."""
    result = subprocess.run(["docker", *args], capture_output=True, text=True, timeout=timeout,
                            check=False)
    if check and result.returncode != 0:
        raise RuntimeError(f"docker {' '.join(args)} failed ({result.returncode}): "
                           f"{result.stderr.strip()}")
    return result.stdout.strip()


def wait_for(condition: Callable[[], bool], timeout: float, what: str,
             interval: float = 0.25) -> float:
    """Poll ``condition`` until it holds; the seconds it took (bounded by ``timeout``)."""
    start = time.monotonic()
    while not condition():
        if time.monotonic() - start > timeout:
            raise AssertionError(f"{what} did not happen within {timeout} s")
        time.sleep(interval)
    return time.monotonic() - start


@dataclass
class Container:
    id: str
    url: str

    def inspect(self) -> dict[str, Any]:
        return json.loads(docker("inspect", self.id))[0]

    def state(self) -> dict[str, Any]:
        return self.inspect()["State"]

    def exec(self, *command: str) -> str:
        return docker("exec", self.id, *command)

    def logs(self) -> str:
        result = subprocess.run(["docker", "logs", self.id], capture_output=True, text=True,
                                timeout=30, check=False)
        return result.stdout + result.stderr

    def answers(self, path: str = "/readyz") -> bool:
        try:
            return httpx.get(self.url + path, timeout=2.0).status_code == 200
        except httpx.TransportError:
            return False


def run_container(*options: str, port: int = 8000, command: Sequence[str] = (),
                  ready_within: float = 60.0) -> Container:
    """``docker run -d`` the image with ``options``, publish ``port`` on a free loopback port,
    and wait until ``/readyz`` answers."""
    container_id = docker("run", "-d", "--label", LABEL, "-p", f"127.0.0.1::{port}",
                          *options, IMAGE, *command)
    host_port = docker("port", container_id, f"{port}/tcp").splitlines()[0].rsplit(":", 1)[1]
    container = Container(container_id, f"http://127.0.0.1:{host_port}")
    try:
        wait_for(lambda: container.answers() or not container.state()["Running"],
                 ready_within, "the container's /readyz")
        if not container.state()["Running"]:
            raise AssertionError(f"the container exited:\n{container.logs()}")
    except BaseException:
        remove(container)
        raise
    return container


def remove(container: Container) -> None:
    docker("rm", "-f", container.id, check=False)
