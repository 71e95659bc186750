"""Fixtures: the app in this process (``client``, ``small_client``: httpx through its ASGI
interface, its lifespan and compute processes running), and the real service on loopback
(``server``) for what only a socket shows: timeouts, slow clients, signals,
workers, logs, memory."""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest

from service.app import create_app
from service.settings import Settings

from .in_process import InProcess
from .server import Server, running_server

SMALL_LIMITS = {"max_links": 4, "max_configurations": 10, "max_body_bytes": 4096}


def in_process(settings: Settings) -> InProcess:
    """``create_app(settings)`` in this process (a context manager giving its client: the app
    starts, its compute processes too, and stops at the end)."""
    return InProcess(create_app(settings))


@pytest.fixture(scope="session")
def server() -> Iterator[Server]:
    with running_server() as srv:
        yield srv


@pytest.fixture(scope="session")
def server_client(server: Server) -> Iterator[httpx.Client]:
    """A client of the real server (for what is watched in its processes)."""
    with httpx.Client(base_url=server.url, timeout=30.0) as c:
        yield c


@pytest.fixture(scope="session")
def client() -> Iterator[httpx.Client]:
    with in_process(Settings(log_level="warning")) as c:
        yield c


@pytest.fixture(scope="session")
def small_client() -> Iterator[httpx.Client]:
    with in_process(Settings(log_level="warning", **SMALL_LIMITS)) as c:
        yield c
