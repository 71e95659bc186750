"""``python -m service`` flags: they override the environment, also in worker processes."""

from __future__ import annotations

import re
import sys
import tempfile
from pathlib import Path

import httpx

import kinematics as K

from .server import running_server


def test_flags_reach_every_worker():
    command = [sys.executable, "-m", "service", "--workers", "2", "--max-links", "2"]
    with running_server(command=command, env={"KINEMATICS_MAX_LINKS": "100"}) as server:
        chain = K.chain_to_dict(K.assignment_arm().chain)
        for _ in range(6):  # several connections, so both workers answer
            with httpx.Client(base_url=server.url, timeout=30) as client:
                r = client.post("/v1/jacobian", json={"chain": chain, "q": [0.0] * 7})
            assert r.status_code == 422
            assert "at most 2 links, got 7" in r.json()["detail"][0]["msg"]


def _metrics_folders() -> set[str]:
    return {str(path) for path in Path(tempfile.gettempdir()).glob("kinematics-metrics-*")}


def test_with_two_workers_metrics_are_their_sum_and_their_files_go_at_exit():
    """300 requests over fresh connections (both workers answer some): every scrape, by
    whichever worker, counts all 300; the metrics folder is removed when the server stops."""
    before = _metrics_folders()
    command = [sys.executable, "-m", "service", "--workers", "2"]
    with running_server(command=command) as server:
        assert len(_metrics_folders() - before) == 1
        pattern = re.compile(r'^kinematics_requests_total\{method="GET",route="/healthz",'
                             r'status="200"\} (\S+)$', re.MULTILINE)

        def scrape() -> float:
            with httpx.Client(base_url=server.url, timeout=30) as client:
                found = pattern.search(client.get("/metrics").text)
            return 0.0 if found is None else float(found.group(1))

        start = scrape()  # the start-up probe's
        for _ in range(300):
            with httpx.Client(base_url=server.url, timeout=30) as client:
                assert client.get("/healthz").status_code == 200
        counts = [scrape() - start for _ in range(6)]
        assert counts == [300.0] * 6, counts
    assert _metrics_folders() - before == set()
