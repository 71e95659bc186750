"""deploy/compose.yaml's Dask cluster (profile "maps") run for real from the project's image:
a workspace map computed on its two workers has the counts of the same map computed here."""

from __future__ import annotations

import os
import subprocess
import warnings
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import kinematics as K
from tests.service.server import free_port

from .docker import IMAGE, wait_for
from .test_compose import PROJECT, compose_command

pytestmark = pytest.mark.skipif(not (IMAGE and os.environ.get("KINEMATICS_COMPOSE")),
                                reason="needs .ci/docker's image and a compose command")

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def scheduler() -> Iterator[str]:
    port = free_port()
    env = {**os.environ, "KINEMATICS_IMAGE": IMAGE, "KINEMATICS_DASK_PORT": str(port)}
    base = [*compose_command(), "-p", PROJECT, "-f", str(ROOT / "deploy" / "compose.yaml"),
            "--profile", "maps"]

    def compose(*args: str, timeout: float = 300) -> None:
        result = subprocess.run([*base, *args], env=env, capture_output=True, text=True,
                                timeout=timeout, check=False)
        assert result.returncode == 0, result.stderr[-3000:]

    try:
        compose("up", "-d", "--no-build", "scheduler", "worker")
        yield f"tcp://127.0.0.1:{port}"
    finally:
        compose("down", "--remove-orphans", "--timeout", "5", timeout=120)


def test_a_map_on_the_compose_cluster_has_the_local_counts(scheduler):
    from distributed import Client

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        client = Client(scheduler, timeout=30)  # results gathered through the scheduler
    for warning in caught:  # the image's Python may be another patch release (3.11.x)
        text = str(warning.message)
        assert not any(name in text for name in ("dask", "distributed", "cloudpickle",
                                                 "msgpack", "numpy", "toolz", "tornado")), text
    with client:
        wait_for(lambda: len(client.scheduler_info()["workers"]) == 2, 60, "two workers")
        chain = K.get_robot("panda").chain
        remote = K.workspace(chain, 20_000, 0.1, seed=2, client=client, chunk=5_000)
    local = K.workspace(chain, 20_000, 0.1, seed=2)
    assert np.array_equal(remote.counts, local.counts) and remote.counts.sum() == 20_000
    assert np.array_equal(remote.manipulability_max, local.manipulability_max)
