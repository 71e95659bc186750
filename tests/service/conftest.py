"""Fixtures: the real service on loopback, with default and with small limits."""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest

from .server import Server, running_server

SMALL_LIMITS = {"KINEMATICS_MAX_LINKS": "4", "KINEMATICS_MAX_CONFIGURATIONS": "10",
                "KINEMATICS_MAX_BODY_BYTES": "4096"}


@pytest.fixture(scope="session")
def server() -> Iterator[Server]:
    with running_server() as srv:
        yield srv


@pytest.fixture(scope="session")
def small_server() -> Iterator[Server]:
    with running_server(env=SMALL_LIMITS) as srv:
        yield srv


@pytest.fixture(scope="session")
def client(server: Server) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=server.url, timeout=30.0) as c:
        yield c


@pytest.fixture(scope="session")
def small_client(small_server: Server) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=small_server.url, timeout=30.0) as c:
        yield c
