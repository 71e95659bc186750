"""The image, run for real: the service in its container answers as the tests of the service
expect, as the user the Dockerfile names, healthy by its own HEALTHCHECK, on a read-only root
filesystem, and it stops gracefully."""

from __future__ import annotations

import hashlib
import json
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import numpy as np
import pytest

from tests.reference import PRINTED_5T3, TOL, PRINTED_bTe

from .docker import IMAGE, Container, docker, remove, run_container, wait_for

pytestmark = pytest.mark.skipif(not IMAGE, reason="KINEMATICS_DOCKER_IMAGE unset: run .ci/docker")

Q = [np.pi / 4, -np.pi / 4, 0.0, -np.pi / 4, 0.0, 0.15, np.pi / 4]
HEALTHY_WITHIN = 60.0
SHUTDOWN_BOUND = 10.0  # KINEMATICS_SHUTDOWN_TIMEOUT's default


@pytest.fixture(scope="module")
def containers() -> Iterator[dict[str, Container]]:
    """Started together, so that their health checks' first interval runs concurrently."""
    started: dict[str, Container] = {}
    try:
        started["default"] = run_container()
        started["port"] = run_container("-e", "KINEMATICS_PORT=9000", port=9000)
        started["read_only"] = run_container("--read-only", "--tmpfs", "/tmp")
        yield started
    finally:
        for container in started.values():
            remove(container)


@pytest.fixture(scope="module")
def service(containers: dict[str, Container]) -> Container:
    return containers["default"]


def test_health_and_readiness(service):
    assert httpx.get(service.url + "/healthz").json()["status"] == "ok"
    assert httpx.get(service.url + "/readyz").status_code == 200


def test_assignment_matrices_by_post(service):
    r = httpx.post(service.url + "/v1/geometry",
                   json={"robot": "assignment2", "q": Q, "frames": ["e", "3"]}, timeout=10)
    assert r.status_code == 200, r.text
    assert np.allclose(r.json()["base_transforms"][0], PRINTED_bTe, atol=TOL)
    r = httpx.post(service.url + "/v1/transform",
                   json={"robot": "assignment2", "q": Q, "frame": "3", "wrt": "5"})
    assert np.allclose(r.json()["transform"], PRINTED_5T3, atol=TOL)


def _pose(service: Container, q: list[float]) -> np.ndarray:
    r = httpx.post(service.url + "/v1/transform", json={"robot": "assignment2", "q": q,
                                                        "frame": "e", "wrt": "b"})
    return np.array(r.json()["transform"])


def test_jacobian_by_post_matches_finite_differences_of_the_served_poses(service):
    """Column k: (angular, linear) velocity of frame e per unit q_k, from central differences
    of the container's own poses (an identity, not the library's Jacobian code)."""
    r = httpx.post(service.url + "/v1/jacobian", json={"robot": "assignment2", "q": Q})
    assert r.status_code == 200, r.text
    J = np.array(r.json()["jacobian"]["matrix"])
    h = 1e-6
    R = _pose(service, Q)[:3, :3]
    for k in range(7):
        plus, minus = list(Q), list(Q)
        plus[k] += h
        minus[k] -= h
        Tp, Tm = _pose(service, plus), _pose(service, minus)
        W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ R.T
        omega = [W[2, 1], W[0, 2], W[1, 0]]
        v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        assert np.allclose(J[:, k], [*omega, *v], atol=1e-6), k


def test_the_page_and_docs_are_served_from_the_image(service):
    page = httpx.get(service.url + "/")
    assert page.status_code == 200 and 'src="/static/app.js"' in page.text
    for path in ("/static/app.js", "/static/vendor/three/three.module.js",
                 "/static/vendor/swagger-ui/swagger-ui-bundle.js"):
        assert httpx.get(service.url + path).status_code == 200, path
    assert "/static/vendor/swagger-ui/" in httpx.get(service.url + "/docs").text


def test_bad_frame_is_a_422_naming_it(service):
    r = httpx.post(service.url + "/v1/jacobian",
                   json={"robot": "assignment2", "q": Q, "frame": "nope"})
    assert r.status_code == 422
    assert "nope" in r.text and "frame" in json.dumps(r.json()["detail"])


def test_oversized_body_is_a_413(service):
    body = b'{"robot": "assignment2", "q": [' + b"0.0, " * (4 * 1024 * 1024) + b"0.0]}"
    r = httpx.post(service.url + "/v1/jacobian", content=body,
                   headers={"content-type": "application/json"}, timeout=30)
    assert r.status_code == 413
    assert r.json()["detail"][0]["type"] == "body_too_large"


def test_runs_as_uid_10001_with_the_service_as_pid_1(service):
    assert service.exec("id", "-u") == "10001"
    assert service.inspect()["Config"]["User"] == "10001"
    cmdline = service.exec("cat", "/proc/1/cmdline").replace("\0", " ")
    assert "kinematics-service" in cmdline and not cmdline.startswith(("/bin/sh", "sh "))


def test_labels_follow_the_oci_annotations(service):
    labels = service.inspect()["Config"]["Labels"]
    for key in ("title", "description", "version", "licenses", "revision", "base.name"):
        assert labels.get(f"org.opencontainers.image.{key}"), key
    assert labels["org.opencontainers.image.title"] == "kinematics-service"


def test_final_stage_has_no_compiler_pip_or_build_certificates(service):
    missing = service.exec("sh", "-c", "for c in gcc cc pip pip3; do command -v $c || "
                           "echo no-$c; done; test -e /tmp/build-ca.crt || echo no-ca")
    assert missing.split() == ["no-gcc", "no-cc", "no-pip", "no-pip3", "no-ca"]
    history = docker("history", "--no-trunc", "--format", "{{.CreatedBy}}", IMAGE)
    assert "build-ca" not in history


def test_healthcheck_turns_healthy_on_its_own(containers):
    check = containers["default"].inspect()["Config"]["Healthcheck"]
    assert check["Test"][0] == "CMD" and "/healthz" in " ".join(check["Test"])
    for name in ("default", "port"):
        container = containers[name]
        started = container.state()["StartedAt"]
        waited = wait_for(lambda c=container: c.state()["Health"]["Status"] == "healthy",
                          HEALTHY_WITHIN, f"the {name} container's health")
        print(f"{name}: healthy {waited:.0f} s after the test began waiting (started {started})")


def test_port_setting_moves_the_service(containers):
    container = containers["port"]
    assert container.answers("/healthz")
    assert "9000/tcp" in container.inspect()["NetworkSettings"]["Ports"]


def test_read_only_root_filesystem_serves_with_the_kernels_from_the_image(containers):
    container = containers["read_only"]
    assert container.inspect()["HostConfig"]["ReadonlyRootfs"] is True
    r = httpx.post(container.url + "/v1/geometry",
                   json={"robot": "assignment2", "q": Q, "frames": ["e"]})
    assert np.allclose(r.json()["base_transforms"][0], PRINTED_bTe, atol=TOL)
    probe = ("import kinematics as K; from kinematics import _compiled, _kernel; "
             "K.jacobian(K.get_robot('assignment2').chain, [0.1] * 7); "
             "print(_compiled.CACHE, _compiled.READ_ONLY_CACHE, "
             "sum(_kernel._single.stats.cache_hits.values()), "
             "sum(_kernel._single.stats.cache_misses.values()))")
    cache, read_only, hits, misses = container.exec("python", "-c", probe).split()
    assert (cache, read_only) == ("False", "True")
    assert int(hits) >= 1 and int(misses) == 0
    assert "Read-only file system" in container.exec("sh", "-c", "touch /opt/x 2>&1 || true")


def test_docker_stop_is_graceful_within_the_bound():
    container = run_container()
    try:
        start = time.monotonic()
        docker("stop", "--time", str(int(SHUTDOWN_BOUND) + 5), container.id)
        took = time.monotonic() - start
        state = container.state()
        # uvicorn re-raises SIGTERM after its graceful shutdown (exit 143 outside a
        # container); as PID 1 the re-raised signal has no default action, so it exits 0.
        assert state["ExitCode"] == 0, container.logs()
        assert not state["OOMKilled"]
        assert took < SHUTDOWN_BOUND, f"docker stop took {took:.1f} s"
        assert "Application shutdown complete" in container.logs()
    finally:
        remove(container)


@pytest.mark.parametrize("fmt, expected", [("latex", r"\documentclass"), ("markdown", "# ")])
def test_report_inside_the_container(fmt, expected):
    result = subprocess.run(["docker", "run", "--rm", "--label", "kinematics-test", IMAGE,
                             "kinematics-report", "--format", fmt], capture_output=True,
                            text=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith(expected) or expected in result.stdout[:200]
    assert "-0.7039" in result.stdout and "0.5155" in result.stdout


def _pdf_text(data: bytes) -> str:
    result = subprocess.run(["pdftotext", "-", "-"], input=data, capture_output=True,
                            check=True, timeout=60)
    return result.stdout.decode().replace("\u2212", "-")


def test_report_as_pdf_inside_the_container():
    """The image has no TeX: the PDF comes from Typst, which the wheel brings."""
    result = subprocess.run(["docker", "run", "--rm", "--label", "kinematics-test",
                             "--entrypoint", "sh", IMAGE, "-c",
                             "cd /tmp && kinematics-report --format pdf -o r.pdf >&2 && "
                             "cat r.pdf"], capture_output=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr.decode()
    assert result.stdout.startswith(b"%PDF")
    text = _pdf_text(result.stdout)
    assert "-0.7039" in text and "0.5155" in text
    missing = subprocess.run(["docker", "run", "--rm", "--label", "kinematics-test",
                              "--entrypoint", "sh", IMAGE, "-c", "command -v lualatex pdflatex"],
                             capture_output=True, timeout=60, check=False)
    assert missing.returncode != 0 and not missing.stdout  # no TeX in the image


def test_report_as_pdf_by_post(service):
    r = httpx.post(service.url + "/v1/report", json={"robot": "assignment2", "format": "pdf"},
                   timeout=60)
    assert r.status_code == 200 and r.headers["content-type"] == "application/pdf"
    assert r.content.startswith(b"%PDF") and "-0.3248" in _pdf_text(r.content)  # 5T3
    r = httpx.post(service.url + "/v1/report", json={"robot": "assignment2", "format": "pdf",
                                                      "pdf_engine": "lualatex"}, timeout=60)
    assert r.status_code == 501 and r.json()["detail"][0]["loc"] == ["body", "pdf_engine"]


def test_image_is_built_from_this_tree():
    """The image's package is the one in this checkout (not a stale build)."""
    here = Path(__file__).resolve().parents[2] / "kinematics" / "forward.py"
    inside = docker("run", "--rm", "--label", "kinematics-test", "--entrypoint", "python",
                    IMAGE, "-c", "import kinematics.forward as f; print(open(f.__file__).read())",
                    timeout=60)
    assert hashlib.sha256((inside + "\n").encode()).hexdigest() == \
        hashlib.sha256(here.read_bytes()).hexdigest()


def test_under_a_1g_memory_limit_the_largest_requests_are_answered_and_nothing_is_killed():
    """``docker run --memory 1g``: the service reads the limit from its cgroup (a request
    over the budget says 212 MiB: (1024 - 3 × 200) / 2), the budget issue's largest requests,
    two at a time, are answered 200 or refused 422 before their work, and the container is
    never OOM-killed (no compute process dies: that would be a 503)."""
    from concurrent.futures import ThreadPoolExecutor

    from tests.service.test_work_memory import ISSUE_REPRODUCTIONS

    container = run_container("--memory", "1g", "--memory-swap", "1g")
    try:
        def one(case: str) -> tuple[str, int, str]:
            name, body = ISSUE_REPRODUCTIONS[case]
            r = httpx.post(f"{container.url}/v1/{name}", content=body, timeout=120,
                           headers={"content-type": "application/json"})
            return case, r.status_code, r.text[:300] if r.status_code != 200 else ""

        with ThreadPoolExecutor(2) as pool:
            results = list(pool.map(one, list(ISSUE_REPRODUCTIONS) * 2))
        for case, status, text in results:
            assert status in (200, 422), (case, status, text)
        refusals = [text for _, status, text in results if status == 422]
        assert any("over the limit of 212 MiB" in text for text in refusals), refusals
        assert {case for case, status, _ in results if status == 200} >= {
            "jacobian 256 x 2,500, near the largest accepted", "ik 256 links x 2,000 goals"}
        state = container.state()
        assert state["Running"] and not state["OOMKilled"], state
        assert container.answers("/healthz")
    finally:
        remove(container)
