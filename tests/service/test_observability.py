"""What the service tells about itself: JSON log lines with request ids, Prometheus metrics,
readiness, and the chain cache seen through its metrics."""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from prometheus_client.parser import text_string_to_metric_families

import kinematics as K

from .server import Server, running_server, wait_until

CHAIN = K.chain_to_dict(K.assignment_arm().chain)


@pytest.fixture(scope="module")
def logged_server(tmp_path_factory) -> Iterator[Server]:
    log = Path(tmp_path_factory.mktemp("logs")) / "server.log"
    with running_server(env={"KINEMATICS_LOG_LEVEL": "info"}, log=log) as srv:
        yield srv


def samples(server: Server, name: str) -> dict[tuple[tuple[str, str], ...], float]:
    text = httpx.get(f"{server.url}/metrics", timeout=5).text
    found = {}
    for family in text_string_to_metric_families(text):
        for sample in family.samples:
            if sample.name == name:
                found[tuple(sorted(sample.labels.items()))] = sample.value
    return found


def access_lines(server: Server) -> list[dict]:
    lines = [json.loads(line) for line in server.log_lines()]  # every line is JSON
    return [line for line in lines if line["logger"] == "kinematics.access"]


def test_every_request_is_one_json_line_with_its_request_id(logged_server):
    r = httpx.post(f"{logged_server.url}/v1/jacobian", json={"robot": "assignment2",
                                                             "q": [[0.0] * 7] * 3},
                   headers={"x-request-id": "trace-42.a"}, timeout=10)
    assert r.headers["x-request-id"] == "trace-42.a"
    generated = httpx.get(f"{logged_server.url}/healthz", headers={"x-request-id": "no spaces"})
    assert len(generated.headers["x-request-id"]) == 32  # not the client's: generated
    time.sleep(0.2)
    line = next(entry for entry in access_lines(logged_server)
                if entry["request_id"] == "trace-42.a")
    assert line["method"] == "POST" and line["path"] == "/v1/jacobian"
    assert line["status"] == 200 and line["configurations"] == 3
    assert line["bytes_out"] == len(r.content) and line["bytes_in"] == len(r.request.content)
    assert line["duration_ms"] > 0 and line["level"] == "info"
    assert any(entry["request_id"] == generated.headers["x-request-id"]
               for entry in access_lines(logged_server))


def test_metrics_count_the_requests_made(logged_server):
    key = (("method", "POST"), ("route", "/v1/transform"), ("status", "200"))
    before = samples(logged_server, "kinematics_requests_total").get(key, 0.0)
    for _ in range(5):
        httpx.post(f"{logged_server.url}/v1/transform", json={"robot": "assignment2",
                                                              "frame": "3", "wrt": "5"})
    httpx.post(f"{logged_server.url}/v1/transform", content=b"{}",
               headers={"content-type": "text/plain"})
    after = samples(logged_server, "kinematics_requests_total")
    assert after[key] == before + 5
    latency = samples(logged_server, "kinematics_request_duration_seconds_count")
    assert latency[(("method", "POST"), ("route", "/v1/transform"))] >= 5
    refusals = samples(logged_server, "kinematics_refusals_total")
    assert refusals[(("reason", "unsupported_media_type"),)] >= 1
    assert samples(logged_server, "kinematics_requests_in_flight")[()] >= 1  # this one


def test_the_chain_cache_builds_a_chain_once(logged_server):
    url = f"{logged_server.url}/v1/jacobian"
    chain = {**CHAIN, "name": f"cache test {time.time()}"}  # a chain never seen before
    hits = (("result", "hit"),)
    misses = (("result", "miss"),)
    before = samples(logged_server, "kinematics_chain_cache_total")
    for _ in range(2):
        assert httpx.post(url, json={"chain": chain, "q": [0.0] * 7}).status_code == 200
    mid = samples(logged_server, "kinematics_chain_cache_total")
    assert mid.get(misses, 0) == before.get(misses, 0) + 1
    assert mid.get(hits, 0) == before.get(hits, 0) + 1
    other = json.loads(json.dumps(chain))
    other["links"][2]["transform"][0][3] = 0.1001  # one entry differs: a different chain
    r = httpx.post(url, json={"chain": other, "q": [0.0] * 7})
    assert r.status_code == 200
    after = samples(logged_server, "kinematics_chain_cache_total")
    assert after[misses] == mid[misses] + 1 and after.get(hits, 0) == mid.get(hits, 0)
    first = httpx.post(url, json={"chain": chain, "q": [0.3] * 7}).json()["jacobian"]["matrix"]
    second = r.json()["jacobian"]["matrix"]
    assert first != second


def test_readiness_before_and_after_warm_up_and_head_probes():
    with running_server(ready=False) as server:
        first = httpx.get(f"{server.url}/readyz", timeout=5)
        assert first.status_code == 503 and first.json()["status"] == "starting"
        wait_until(server.url, "/readyz", server.process, 60)
        for path in ("/healthz", "/readyz"):
            head = httpx.head(f"{server.url}{path}", timeout=5)
            assert head.status_code == 200 and head.content == b""


def test_the_cache_stays_within_its_bound():
    from service.api.chains import ChainCache, Resolved
    from service.api.schemas import ChainSpec
    from service.settings import Settings

    built = []
    cache = ChainCache(3)
    spec = ChainSpec.model_validate(CHAIN)
    for i in [1, 2, 3, 1, 4, 5, 1, 2]:
        key = str(i).encode()
        if cache.find(key) is None:
            built.append(i)
            chain = K.assignment_arm().chain
            cache.keep(key, spec, Resolved(chain, chain.name, None, Settings()))
        assert len(cache) <= 3
    assert built == [1, 2, 3, 4, 5, 2]  # 1 stayed (recently used); 2 was pushed out


_SPANS = """
import sys
from opentelemetry import trace
from opentelemetry.sdk.trace import TracerProvider
from opentelemetry.sdk.trace.export import SimpleSpanProcessor
from opentelemetry.sdk.trace.export.in_memory_span_exporter import InMemorySpanExporter
from service.app import create_app
from service.settings import Settings
from tests.service.in_process import InProcess

exporter = InMemorySpanExporter()
provider = TracerProvider()
provider.add_span_processor(SimpleSpanProcessor(exporter))
trace.set_tracer_provider(provider)
app = create_app(Settings(log_level="warning", opentelemetry=sys.argv[1] == "on",
                          compute_processes=1))
with InProcess(app) as client:
    assert client.get("/healthz").status_code == 200
print(sorted({span.name for span in exporter.get_finished_spans()}))
"""


@pytest.mark.parametrize("switch", ["on", "off"])
def test_fastapi_opentelemetry_follows_the_setting(switch):
    """With a tracer provider configured (the OpenTelemetry SDK's, spans kept in memory, in a
    process of its own: the provider is global), FastAPI's spans of a request come only with
    ``opentelemetry`` on; off, FastAPI does not look for providers at all."""
    run = subprocess.run([sys.executable, "-c", _SPANS, switch], capture_output=True,
                         text=True, timeout=120, cwd=Path(__file__).resolve().parents[2])
    assert run.returncode == 0, run.stderr
    names = ast.literal_eval(run.stdout.strip().splitlines()[-1])
    if switch == "on":
        assert "GET /healthz" in names
    else:
        assert names == []


@pytest.mark.parametrize(("argv", "expected"), [([], False), (["--opentelemetry"], True),
                                                (["--no-opentelemetry"], False)])
def test_a_true_or_false_setting_is_a_flag_pair(monkeypatch, argv, expected):
    """``--opentelemetry`` / ``--no-opentelemetry`` (argparse's ``type=bool`` would read
    ``--opentelemetry False`` as true)."""
    from service.server import cli

    started = []
    monkeypatch.setattr(cli, "_run", started.append)
    environment = {k: v for k, v in os.environ.items() if not k.startswith("KINEMATICS_")}
    monkeypatch.setattr(os, "environ", environment)  # main() writes every setting there
    cli.main(argv)
    assert started[0].opentelemetry is expected
