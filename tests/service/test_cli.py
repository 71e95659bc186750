"""``python -m service`` flags: they override the environment, also in worker processes."""

from __future__ import annotations

import sys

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
