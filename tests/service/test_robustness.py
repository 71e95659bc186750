"""One request must not take the service down: the attacks of the budget issue, replayed
against the real server on loopback, each bounded in count and time.

Each is refused in under a second or served within the memory bound, while ``/healthz``
keeps answering within 100 ms (measured by a prober thread), and the server's resident
memory (its process and its compute processes, read from /proc) stays under 1 GiB.
"""

from __future__ import annotations

import contextlib
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import numpy as np
import orjson
import pytest

import kinematics as K

from .server import Server, running_server
from .test_errors import only_error

GIB = 1024 ** 3
HEALTH_BOUND = 0.1  # seconds
FIXED = [[1.0, 0.0, 0.0, 0.01], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.01], [0.0, 0.0, 0.0, 1.0]]


PROBE = """
import http.client, json, sys, time, select
conn = http.client.HTTPConnection("127.0.0.1", int(sys.argv[1]), timeout=5)
worst, failures = 0.0, []
for _ in range(20_000):  # bounded; stopped by closing stdin
    if select.select([sys.stdin], [], [], 0)[0]:
        break
    start = time.perf_counter()
    try:
        conn.request("GET", "/healthz")
        response = conn.getresponse()
        response.read()
        if response.status != 200:
            failures.append(response.status)
    except OSError as exc:
        failures.append(repr(exc))
        conn = http.client.HTTPConnection("127.0.0.1", int(sys.argv[1]), timeout=5)
    worst = max(worst, time.perf_counter() - start)
    time.sleep(0.01)
print(json.dumps({"worst": worst, "failures": failures[:3]}))
"""


class Watch:
    """While it runs: /healthz latency (worst), measured from a process of its own so that
    the test client's work cannot delay it, and the server tree's resident memory (peak)."""

    def __init__(self, server: Server) -> None:
        self.server = server
        self.worst_health = 0.0
        self.peak_rss = 0
        self.failures: list[str] = []
        self._stop = threading.Event()
        self._rss_thread = threading.Thread(target=self._rss)
        self._probe: subprocess.Popen[str] | None = None

    def _rss(self) -> None:
        for _ in range(100_000):
            if self._stop.is_set():
                return
            self.peak_rss = max(self.peak_rss, self.server.rss_bytes())
            time.sleep(0.02)

    def __enter__(self) -> Watch:
        self._probe = subprocess.Popen([sys.executable, "-c", PROBE, str(self.server.port)],
                                       stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        self._rss_thread.start()
        time.sleep(0.2)
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._rss_thread.join(timeout=10)
        assert self._probe is not None
        out, _ = self._probe.communicate("stop\n", timeout=30)
        result = orjson.loads(out)
        self.worst_health, self.failures = result["worst"], result["failures"]

    def assert_healthy(self) -> None:
        assert not self.failures, self.failures
        assert self.worst_health < HEALTH_BOUND, f"/healthz took {self.worst_health:.3f} s"
        assert self.peak_rss < GIB, f"server RSS reached {self.peak_rss / 2**20:.0f} MiB"


def timed(fn: Callable[[], httpx.Response]) -> tuple[httpx.Response, float]:
    start = time.perf_counter()
    response = fn()
    return response, time.perf_counter() - start


def long_chain(moving: int = 1, links: int = 256) -> dict:
    kinds = ["revolute"] * moving + ["fixed"] * (links - moving)
    return {"links": [{"transform": FIXED, "joint": kind} for kind in kinds]}


def test_a_huge_answer_is_refused_before_any_work(server, server_client):
    """256 links x 100,000 configurations, every pose and the Jacobian: refused at once."""
    text = orjson.dumps({"chain": long_chain(), "q": [[0.0]] * 100_000, "jacobian": {}})
    with Watch(server) as watch:
        r, seconds = timed(lambda: server_client.post("/v1/geometry", content=text,
                                               headers={"content-type": "application/json"}))
    error = only_error(r)
    assert error["type"] == "response_too_large" and seconds < 1.0
    assert "KINEMATICS_MAX_RESPONSE_BYTES" in error["msg"]
    assert "over the limit of 134,217,728 bytes" in error["msg"]
    watch.assert_healthy()


def zeros_body(rows: int) -> bytes:
    """/v1/transform of frame 1 on a 256-link chain, q of ``rows`` × 256 zeros."""
    return b'{"chain": ' + orjson.dumps(long_chain(moving=256)) + b', "frame": 1, "q": [' + \
        b",".join([b"[" + b",".join([b"0"] * 256) + b"]"] * rows) + b"]}"


def test_a_body_whose_parse_passes_the_memory_budget_is_refused_before_parsing(
        server, server_client):
    """16 MiB of zeros: 8.2 million numbers would hold about 500 MiB once parsed (61 bytes
    each, measured), over the default 212 MiB budget: refused from its commas, at once."""
    text = zeros_body(32_000)
    assert 15.5 * 2**20 < len(text) < 16 * 2**20
    with Watch(server) as watch:
        r, seconds = timed(lambda: server_client.post("/v1/transform", content=text,
                                               headers={"content-type": "application/json"}))
    error = only_error(r)
    assert r.status_code == 422 and error["type"] == "work_too_large" and seconds < 0.5
    assert error["loc"] == ["body"] and "KINEMATICS_MAX_WORK_BYTES" in error["msg"]
    assert "over the limit of 212 MiB" in error["msg"]
    watch.assert_healthy()


def test_an_answer_within_budget_is_computed_only_as_far_as_asked(server, server_client):
    """/v1/transform of frame 1 on a 256-link chain with 10,000 × 256 zeros (5 MiB): served,
    computing two frames per configuration, under the memory bound."""
    rows = 10_000
    text = zeros_body(rows)
    with Watch(server) as watch:
        r, _ = timed(lambda: server_client.post("/v1/transform", content=text,
                                               headers={"content-type": "application/json"}))
    assert r.status_code == 200, r.text[:300]
    assert r.json()["configurations"] == rows and r.json()["transform"][7][0][3] == 0.01
    watch.assert_healthy()


def test_concurrent_large_batches_leave_every_other_client_served(server):
    """8 concurrent 256-link x 2,000-configuration Jacobians while /healthz is probed."""
    body = orjson.dumps({"chain": long_chain(moving=256), "q": [[0.1] * 256] * 2_000})

    def one() -> int:
        with httpx.Client(base_url=server.url, timeout=60) as c:
            return c.post("/v1/jacobian", content=body,
                          headers={"content-type": "application/json"}).status_code

    with Watch(server) as watch, ThreadPoolExecutor(8) as pool:
        statuses = list(pool.map(lambda _: one(), range(8)))
    assert set(statuses) <= {200, 503} and statuses.count(200) >= 2, statuses
    watch.assert_healthy()


def test_concurrent_pdf_reports_are_all_answered_while_healthz_stays_fast(server):
    """8 concurrent PDF reports (Typst, in the compute processes) while /healthz is probed
    from another process: every one is answered with a PDF."""
    body = orjson.dumps({"robot": "assignment2", "format": "pdf", "author": "Zoë Ångström"})

    def one() -> tuple[int, bytes]:
        with httpx.Client(base_url=server.url, timeout=60) as c:
            r = c.post("/v1/report", content=body, headers={"content-type": "application/json"})
            return r.status_code, r.content[:5]

    with Watch(server) as watch, ThreadPoolExecutor(8) as pool:
        answers = list(pool.map(lambda _: one(), range(8)))
    assert answers == [(200, b"%PDF-")] * 8, answers
    watch.assert_healthy()


@pytest.mark.parametrize(("what", "body", "status"), [
    ("599,184 inline links", {"chain": {"links": [{"transform": FIXED}] * 599_184}, "q": []},
     413),
    ("300 inline links", {"chain": {"links": [{"transform": FIXED}] * 300}, "q": []}, 422),
    ("986,892 DH rows", {"chain": {"dh": {"rows": [{"a": 0, "alpha": 0, "d": 0, "theta": 0}]
                                          * 986_892}}, "q": []}, 413),
    ("300 DH rows", {"chain": {"dh": {"rows": [{"a": 0, "alpha": 0, "d": 0, "theta": 0}]
                                      * 300}}, "q": [0] * 300}, 422),
])
def test_oversized_chains_are_refused_by_size(server, server_client, what, body, status):
    text = orjson.dumps(body)  # encoded before the clock starts: the client's own cost
    with Watch(server) as watch:
        r, seconds = timed(lambda: server_client.post("/v1/jacobian", content=text,
                                               headers={"content-type": "application/json"}))
    only_error(r, status=status)
    assert seconds < 1.0, f"{what}: {seconds:.2f} s"
    watch.assert_healthy()


def test_a_urdf_of_64869_joints_is_refused_quickly(server, server_client):
    joints = "".join(f'<link name="l{i + 1}"/><joint name="j{i}" type="fixed"><parent '
                     f'link="l{i}"/><child link="l{i + 1}"/></joint>' for i in range(64_869))
    urdf = f'<robot name="big"><link name="l0"/>{joints}</robot>'
    text = orjson.dumps({"chain": {"urdf": urdf}, "q": []})
    with Watch(server) as watch:
        r, seconds = timed(lambda: server_client.post("/v1/jacobian", content=text,
                                               headers={"content-type": "application/json"}))
    error = only_error(r)
    assert error["loc"] == ["body", "chain", "urdf"] and "elements" in error["msg"]
    assert seconds < 1.0
    watch.assert_healthy()


# --- timeouts and connection limits: a server with short bounds -------------------------

SHORT = {"KINEMATICS_HEADER_TIMEOUT": "1", "KINEMATICS_BODY_TIMEOUT": "1",
         "KINEMATICS_WRITE_TIMEOUT": "1", "KINEMATICS_SHUTDOWN_TIMEOUT": "3",
         "KINEMATICS_COMPUTE_PROCESSES": "1", "KINEMATICS_MAX_IN_FLIGHT": "2"}


@pytest.fixture(scope="module")
def short_server() -> Iterator[Server]:
    with running_server(env=SHORT) as srv:
        yield srv


@contextlib.contextmanager
def connection(server: Server) -> Iterator[socket.socket]:
    sock = socket.create_connection(("127.0.0.1", server.port), timeout=10)
    try:
        yield sock
    finally:
        sock.close()


def closed_within(sock: socket.socket, seconds: float) -> tuple[bool, bytes]:
    """Read until the server closes (True) or ``seconds`` pass (False)."""
    data = b""
    deadline = time.monotonic() + seconds
    sock.settimeout(0.2)
    while time.monotonic() < deadline:
        try:
            chunk = sock.recv(65536)
        except TimeoutError:
            continue
        except ConnectionResetError:
            return True, data
        if not chunk:
            return True, data
        data += chunk
    return False, data


def test_a_silent_connection_is_closed(short_server):
    with connection(short_server) as sock:
        assert closed_within(sock, 3.0)[0]


def test_slow_headers_are_cut_off(short_server):
    with connection(short_server) as sock:
        sock.sendall(b"GET /healthz HTTP/1.1\r\nhost: x\r\n")
        start = time.monotonic()
        for _ in range(30):  # one header byte every 0.2 s: never complete
            try:
                sock.sendall(b"x")
            except OSError:
                break
            time.sleep(0.2)
            if time.monotonic() - start > 4:
                break
        closed, _ = closed_within(sock, 3.0)
        assert closed and time.monotonic() - start < 4


def test_many_trickling_connections_do_not_lock_others_out(short_server):
    """Sixty connections sending a byte every half second: each is closed by the header
    timeout, and an ordinary client is served meanwhile."""
    sockets = [socket.create_connection(("127.0.0.1", short_server.port), timeout=10)
               for _ in range(60)]
    try:
        start = time.monotonic()
        for _ in range(8):  # four seconds of trickling, bounded
            for sock in sockets:
                with contextlib.suppress(OSError):
                    sock.sendall(b"G")
            r = httpx.get(f"{short_server.url}/healthz", timeout=2)
            assert r.status_code == 200
            time.sleep(0.5)
        assert time.monotonic() - start < 8
        assert all(closed_within(sock, 2.0)[0] for sock in sockets)
    finally:
        for sock in sockets:
            sock.close()


def test_slow_body_is_cut_off(short_server):
    with connection(short_server) as sock:
        sock.sendall(b"POST /v1/jacobian HTTP/1.1\r\nhost: x\r\ncontent-type: application/json"
                     b"\r\ncontent-length: 1000\r\n\r\n{\"robot\": ")
        closed, data = closed_within(sock, 4.0)
    assert closed and data.startswith(b"HTTP/1.1 408"), data[:200]
    assert b'"type":"body_timeout"' in data and b"KINEMATICS_BODY_TIMEOUT" in data


def test_oversized_headers_get_431(short_server):
    with connection(short_server) as sock:
        sock.sendall(b"GET /healthz HTTP/1.1\r\nhost: x\r\n")
        with contextlib.suppress(OSError):
            for i in range(64):  # up to 1 MiB of headers, 16 KiB at a time
                sock.sendall(b"x-filler-%d: " % i + b"a" * 16_384 + b"\r\n")
        closed, data = closed_within(sock, 3.0)
    assert closed and data.startswith(b"HTTP/1.1 431"), data[:200]
    assert b"KINEMATICS_MAX_HEADER_BYTES" in data


def big_answer_request() -> bytes:
    body = orjson.dumps({"robot": "assignment2", "q": [[0.1] * 7] * 40_000})
    return (b"POST /v1/geometry HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n"
            b"content-length: %d\r\n\r\n" % len(body)) + body


def test_slow_readers_are_cut_off_and_their_answers_freed(short_server):
    """Twelve clients ask for a ~30 MB answer each and never read it."""
    before = short_server.rss_bytes()
    sockets = []
    try:
        for _ in range(12):
            sock = socket.create_connection(("127.0.0.1", short_server.port), timeout=10)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
            sock.sendall(big_answer_request())
            sockets.append(sock)
        time.sleep(6.0)  # answers computed (one compute process, in turn), then cut off
        for sock in sockets:
            closed, data = closed_within(sock, 5.0)
            assert closed, "a slow reader was not cut off"
            assert len(data) < 30 * 2**20
    finally:
        for sock in sockets:
            sock.close()
    time.sleep(0.5)
    assert short_server.rss_bytes() < before + 200 * 2**20
    assert httpx.get(f"{short_server.url}/healthz", timeout=2).status_code == 200


def test_beyond_max_in_flight_the_answer_is_503_at_once(short_server):
    body = orjson.dumps({"robot": "assignment2", "q": [[0.1] * 7] * 60_000, "frames": ["e"],
                         "include": ["base_transforms"]})

    def one() -> httpx.Response:
        with httpx.Client(base_url=short_server.url, timeout=60) as c:
            return c.post("/v1/geometry", content=body,
                          headers={"content-type": "application/json"})

    with ThreadPoolExecutor(6) as pool:
        answers = list(pool.map(lambda _: one(), range(6)))
    statuses = [a.status_code for a in answers]
    assert statuses.count(200) >= 2 and 503 in statuses, statuses
    refused = next(a for a in answers if a.status_code == 503)
    assert refused.headers["retry-after"] == "1"
    assert refused.json()["detail"][0]["type"] == "overloaded"


def test_past_the_deadline_the_answer_is_504_and_the_pool_recovers():
    env = {"KINEMATICS_REQUEST_TIMEOUT": "0.05", "KINEMATICS_COMPUTE_PROCESSES": "1"}
    with running_server(env=env) as server, httpx.Client(base_url=server.url,
                                                        timeout=30) as client:
        body = {"robot": "assignment2", "q": [[0.1] * 7] * 60_000, "frames": ["e"],
                "include": ["base_transforms"]}
        error = only_error(client.post("/v1/geometry", json=body), status=504)
        assert error["type"] == "timeout" and "KINEMATICS_REQUEST_TIMEOUT" in error["msg"]
        for _ in range(100):  # its compute process is replaced: ready again within seconds
            if client.get("/readyz").status_code == 200:
                break
            time.sleep(0.1)
        assert client.get("/readyz").status_code == 200
        small = {"robot": "assignment2", "q": [[0.1] * 7] * 10, "frames": ["e"]}
        assert client.post("/v1/geometry", json=small).status_code == 200


# --- shutdown -----------------------------------------------------------------------------

def test_sigterm_lets_an_in_flight_request_finish_then_exits():
    env = {"KINEMATICS_BODY_TIMEOUT": "10", "KINEMATICS_SHUTDOWN_TIMEOUT": "5"}
    with running_server(env=env) as server:
        body = b'{"robot": "assignment2", "frame": "e"}'
        head = (b"POST /v1/jacobian HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n"
                b"content-length: %d\r\n\r\n" % len(body))
        with connection(server) as sock:
            sock.sendall(head + body[:10])
            time.sleep(0.3)
            server.process.send_signal(signal.SIGTERM)
            time.sleep(0.5)
            sock.sendall(body[10:])
            _, data = closed_within(sock, 5.0)
        assert data.startswith(b"HTTP/1.1 200"), data[:200]
        # uvicorn shuts down gracefully, then re-raises SIGTERM: exit status 143 (-15 here)
        assert server.process.wait(timeout=10) == -signal.SIGTERM


SLOW_SIMULATION = {"robot": "assignment2", "goal": {"position": [0.5, 0.0, 0.5]}, "dt": 1e-4,
                   "duration": 10, "tolerance": [1e-300, 1e-300]}  # never arrives: 100,000 steps


def test_sigterm_answers_the_requests_still_running_with_a_json_503():
    """Two simulations that compute for longer than the grace period (1 s here): uvicorn
    cancels them when it ends, and each client gets a JSON 503 saying why (it got uvicorn's
    plain-text 500); the server then exits as SIGTERM asks."""
    env = {"KINEMATICS_SHUTDOWN_TIMEOUT": "1", "KINEMATICS_COMPUTE_PROCESSES": "2"}
    with running_server(env=env) as server, ThreadPoolExecutor(2) as clients:
        def slow() -> httpx.Response:
            return httpx.post(f"{server.url}/v1/simulate", json=SLOW_SIMULATION, timeout=30)
        running = [clients.submit(slow) for _ in range(2)]
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and _in_flight(server) < 2 + 1:  # + the scrape
            time.sleep(0.05)
        start = time.monotonic()
        server.process.send_signal(signal.SIGTERM)
        answers = [future.result(timeout=20) for future in running]
        assert time.monotonic() - start < 1 + 3  # the grace period, then the answers
        for r in answers:
            assert r.headers["content-type"] == "application/json", r.text
            error = only_error(r, status=503)
            assert error["type"] == "shutting_down" and "KINEMATICS_SHUTDOWN_TIMEOUT" in \
                error["msg"]
        assert server.process.wait(timeout=15) == -signal.SIGTERM


def _in_flight(server: Server) -> float:
    """The requests the server is answering (its /metrics' gauge), 0 if it does not say."""
    try:
        text = httpx.get(f"{server.url}/metrics", timeout=2).text
    except httpx.TransportError:
        return 0.0
    for line in text.splitlines():
        if line.startswith("kinematics_requests_in_flight "):
            return float(line.split()[1])
    return 0.0


def test_no_garbage_collection_pauses_the_loop_over_50_ms(tmp_path):
    """The largest DH table accepted (128 rows: 256 links), /v1/chain 800 times, answered on
    the loop: its full collections scanned the whole heap (numba's, pydantic's: 180-340 ms
    each, 9 in 2,000 requests); frozen after the warm-up, they scan what came after (at most
    3.4 ms measured). Every collection of the server's process is timed by gc.callbacks."""
    log = tmp_path / "gc.log"
    rows = [{"a": 0.1, "alpha": 0.3, "d": 0.05, "theta": 0.0}] * 128
    body = orjson.dumps({"chain": {"dh": {"rows": rows}}})
    command = [sys.executable, str(Path(__file__).with_name("gc_server.py"))]
    with running_server(command, env={"GC_LOG": str(log)}) as server, \
            httpx.Client(base_url=server.url, timeout=30) as c:
        log.write_text("")  # the warm-up's collections aside
        for _ in range(800):
            r = c.post("/v1/chain", content=body, headers={"content-type": "application/json"})
            assert r.status_code == 200, r.text
        pauses = [(int(g), float(s)) for g, s in map(str.split, log.read_text().splitlines())]
    full = [seconds for generation, seconds in pauses if generation == 2]
    assert full, "no full collection happened: the test would prove nothing"
    assert max(seconds for _, seconds in pauses) < 0.050, sorted(s for _, s in pauses)[-5:]


def test_sigterm_with_a_slow_reader_attached_exits_within_the_bound():
    env = {"KINEMATICS_SHUTDOWN_TIMEOUT": "2", "KINEMATICS_WRITE_TIMEOUT": "60"}
    with running_server(env=env) as server:
        sock = socket.create_connection(("127.0.0.1", server.port), timeout=10)
        try:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
            sock.sendall(big_answer_request())
            time.sleep(3.0)  # the answer is being (not) read
            start = time.monotonic()
            server.process.send_signal(signal.SIGTERM)
            server.process.wait(timeout=15)
            assert time.monotonic() - start < 2 + 3  # the bound, plus the process's own exit
        finally:
            sock.close()


def test_invalid_settings_give_one_line():
    result = subprocess.run([sys.executable, "-m", "service", "--port", "70000"],
                            capture_output=True, text=True, timeout=60, check=False)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0 and "--port" in result.stderr
    assert "Traceback" not in result.stderr


def test_library_is_unchanged_by_all_this():
    """The maths module knows nothing of HTTP: importing it loads no web framework."""
    code = "import sys, kinematics; print(any(m.split('.')[0] in ('fastapi', 'starlette', " \
           "'uvicorn') for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "False"
    assert K.assignment_arm().chain.dof == 7


def test_the_analysis_of_many_joint_pairs_leaves_the_loop_free(server):
    """256 coincident joints × 9 configurations: 294,000 pairs of joints, a Python loop of
    455 ms that once ran on the event loop; counted now, it runs in a compute process."""
    links = [{"transform": np.eye(4).tolist(), "joint": "revolute"}] * 256
    body = orjson.dumps({"chain": {"links": links}, "q": [[0.0] * 256] * 9})
    with Watch(server) as watch, httpx.Client(base_url=server.url, timeout=60) as c:
        r = c.post("/v1/analysis", content=body, headers={"content-type": "application/json"})
    assert r.status_code == 200, r.text[:300]
    watch.assert_healthy()


@pytest.mark.parametrize("body", [
    {"robot": "panda", "goal": {"position": [5, 5, 5]}},  # 57 bytes, once a 242 ms stall
    {"chain": {"links": [{"transform": FIXED, "joint": "revolute"}]}, "q0": [0.0],
     "goals": [{"position": [3, 0, 0]}] * 4, "max_iterations": 500, "restarts": 20},
], ids=["panda unreachable", "1 link, 4 unreachable goals, 500 x 21"])
def test_small_ik_requests_do_not_stall_the_loop(server, body):
    """From 8 clients at once, 5 rounds each, while /healthz is probed from another process
    (these stalled it for 1.2-1.6 s once)."""
    payload = orjson.dumps(body)

    def client_rounds(_: int) -> list[int]:
        with httpx.Client(base_url=server.url, timeout=60) as c:
            return [c.post("/v1/ik", content=payload,
                           headers={"content-type": "application/json"}).status_code
                    for _ in range(5)]

    with Watch(server) as watch, ThreadPoolExecutor(8) as pool:
        statuses = [s for rounds in pool.map(client_rounds, range(8)) for s in rounds]
    assert statuses == [200] * 40, statuses
    watch.assert_healthy()


def test_malformed_http_gets_the_json_error_shape(short_server):
    with connection(short_server) as sock:
        sock.sendall(b"NOT HTTP AT ALL\r\n\r\n")
        closed, data = closed_within(sock, 3.0)
    assert closed and data.startswith(b"HTTP/1.1 400"), data[:200]
    head, _, body = data.partition(b"\r\n\r\n")
    assert b"content-type: application/json" in head.lower()
    assert orjson.loads(body)["detail"][0]["type"] == "malformed_http"


@pytest.mark.parametrize("request_head", [
    b"POST /v1/jacobian HTTP/1.1\r\nhost: x\r\ncontent-length: 100000\r\n\r\n",  # 415
    b"POST /v1/nowhere HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n"
    b"content-length: 100000\r\n\r\n",  # 404
    b"POST /v1/jacobian HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n"
    b"content-length: 999999999\r\n\r\n",  # 413
], ids=["415", "404", "413"])
def test_an_early_answer_closes_its_connection(short_server, request_head):
    """Answered before its body arrived, a request that then trickles its body one byte at a
    time is not kept: the server closes the connection after the answer (it held 100 such
    connections for 60 s)."""
    with connection(short_server) as sock:
        sock.sendall(request_head)
        answer = b""
        deadline = time.monotonic() + 5
        while b"\r\n\r\n" not in answer and time.monotonic() < deadline:
            answer += sock.recv(65536)
        assert answer.split(b" ")[1] in (b"413", b"404", b"415"), answer[:100]
        closed = False
        for _ in range(20):  # a byte every 0.1 s, bounded: the server must hang up
            try:
                sock.sendall(b"x")
            except (BrokenPipeError, ConnectionResetError):
                closed = True
                break
            closed, _ = closed_within(sock, 0.1)
            if closed:
                break
    assert closed


def test_a_chunked_body_past_the_limit_is_not_read_forever(short_server):
    with connection(short_server) as sock:
        sock.sendall(b"POST /v1/jacobian HTTP/1.1\r\nhost: x\r\ncontent-type: application/json"
                     b"\r\ntransfer-encoding: chunked\r\n\r\n")
        chunk = b"10000\r\n" + b" " * 0x10000 + b"\r\n"
        sent, closed = 0, False
        for _ in range(2_000):  # up to 131 MB, far past the 16 MiB limit: bounded
            try:
                sock.sendall(chunk)
            except (BrokenPipeError, ConnectionResetError):
                closed = True
                break
            sent += len(chunk)
        assert closed and sent < 64 * 2**20, sent  # cut off soon after the limit


def test_a_client_that_pipelines_without_reading_is_cut_off(short_server):
    """1,000 pipelined requests sent at once and never read: after 16 waiting, 503 and the
    connection closed; the server stays healthy and small."""
    request = b"GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n"
    with Watch(short_server) as watch, connection(short_server) as sock:
        with contextlib.suppress(BrokenPipeError, ConnectionResetError):
            sock.sendall(request * 1_000)
        closed, data = closed_within(sock, 5.0)
    assert closed
    assert data.count(b"HTTP/1.1 200") <= 17 and b"pipeline_too_deep" in data
    watch.assert_healthy()


def test_pipelining_within_the_limit_is_answered_in_order(short_server):
    request = b"GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n"
    with connection(short_server) as sock:
        last = b"GET /healthz HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n"
        sock.sendall(request * 10 + last)
        closed, data = closed_within(sock, 5.0)
    assert closed and data.count(b"HTTP/1.1 200") == 11 and b"pipeline_too_deep" not in data


def test_bodies_being_read_hold_in_flight_places(short_server):
    """max_in_flight 2: two large bodies still arriving hold both places, so a third large
    request is refused with 503 before its body is read (the body was read first, so 512
    clients could hold 16 MiB each)."""
    head = (b"POST /v1/jacobian HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n"
            b"content-length: 200000\r\n\r\n")
    with connection(short_server) as first, connection(short_server) as second, \
            connection(short_server) as third:
        for sock in (first, second):
            sock.sendall(head + b'{"robot": ')  # and nothing more, for now
        time.sleep(0.2)
        third.sendall(head)
        closed, data = closed_within(third, 0.8)  # answered, and closed, at once
        assert closed and data.startswith(b"HTTP/1.1 503"), data[:200]
        assert b'"overloaded"' in data


def _scratch_folders() -> set[str]:
    import tempfile
    from pathlib import Path
    return {str(p) for p in Path(tempfile.gettempdir()).glob("kinematics-compute-*")}


@pytest.mark.skipif(__import__("shutil").which("lualatex") is None
                    and __import__("os").environ.get("CI") != "true",
                    reason="lualatex not installed")
def test_a_request_that_times_out_leaves_no_child_process_and_no_temporary_file():
    """A LuaLaTeX PDF (about 4 s) under a 1 s request timeout: 504, and its compute process,
    the lualatex it started and their temporary folder are all gone."""
    before = _scratch_folders()
    env = {"KINEMATICS_REQUEST_TIMEOUT": "1", "KINEMATICS_COMPUTE_PROCESSES": "1"}
    with running_server(env=env) as server:
        ours = _scratch_folders() - before
        assert len(ours) == 1  # the compute process's own folder
        r = httpx.post(server.url + "/v1/report", timeout=30, json={
            "robot": "assignment2", "format": "pdf", "pdf_engine": "lualatex"})
        assert r.status_code == 504, r.text
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:  # bounded: the replacement starts in the background
            alive = subprocess.run(["pgrep", "-f", "lualatex.*report.tex"],
                                   capture_output=True, check=False).stdout
            if not alive and not (ours & _scratch_folders()):
                break
            time.sleep(0.2)
        assert not alive, alive
        assert not (ours & _scratch_folders())  # the killed process's folder is removed
        for _ in range(100):  # bounded: until the replacement is warm
            if httpx.get(server.url + "/readyz").status_code == 200:
                break
            time.sleep(0.1)
        ok = httpx.post(server.url + "/v1/report", timeout=30,
                        json={"robot": "assignment2", "format": "pdf"})
        assert ok.status_code == 200  # the replacement answers (Typst: well within 1 s)
    assert _scratch_folders() <= before  # and the server's exit removes the rest


def test_one_client_holding_every_connection_leaves_others_served():
    """--max-connections 64: a client (127.0.0.1) that opens 64 and holds them gets 16 (a
    quarter); the 17th and later are answered 503 at once and closed; another client
    (127.0.0.2, also loopback) still gets its /healthz, and the first gets its places back
    once it lets go."""
    with running_server(env={"KINEMATICS_MAX_CONNECTIONS": "64"}) as srv:
        held = [socket.create_connection(("127.0.0.1", srv.port), timeout=5) for _ in range(64)]
        try:
            refused = 0
            for sock in held[16:]:
                answer = sock.recv(4096)
                assert answer.startswith(b"HTTP/1.1 503 ") and b"too_many_connections" in answer
                assert b"KINEMATICS_MAX_CONNECTIONS_PER_CLIENT" in answer
                refused += 1
            assert refused == 48
            other = httpx.HTTPTransport(local_address="127.0.0.2")
            with httpx.Client(transport=other, timeout=5) as client:
                for _ in range(5):
                    assert client.get(f"{srv.url}/healthz").status_code == 200
        finally:
            for sock in held:
                sock.close()
        deadline = time.monotonic() + 5
        while True:  # the closes reach the server: the first client is served again
            status = httpx.get(f"{srv.url}/healthz", timeout=5).status_code
            if status == 200 or time.monotonic() > deadline:
                break
            time.sleep(0.05)
        assert status == 200


def test_the_largest_build_tree_body_under_the_work_budget_is_refused_by_its_length(
        server, server_client):
    """iTj_0 has no key per link to count before parsing: the largest body the parse's memory
    bound lets through (180,000 matrices, 8 MB) is parsed in a compute process, then refused
    for its length, the event loop answering all the while (measured: 0.8-1.0 s)."""
    short = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.01], [0, 0, 0, 1]]
    text = orjson.dumps({"chain": {"iTj_0": [short] * 180_000, "jointType": [0] * 180_000},
                         "q": [0.0]})
    with Watch(server) as watch:
        r, seconds = timed(lambda: server_client.post("/v1/jacobian", content=text,
                                               headers={"content-type": "application/json"}))
    error = only_error(r)
    assert error["type"] == "too_many_links" and error["loc"] == ["body", "chain", "iTj_0"], error
    assert seconds < 3, f"{seconds:.2f} s"
    watch.assert_healthy()


def test_a_14_mb_body_of_200000_links_is_refused_within_half_a_second(server, server_client):
    """Refused from its keys before it is parsed (parsing it alone takes about a second)."""
    short = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.01], [0, 0, 0, 1]]
    text = orjson.dumps({"chain": {"links": [{"transform": short, "joint": "revolute"}]
                                   * 200_000}, "q": [0.0]})
    assert 14 * 10**6 < len(text) < 16 * 2**20
    with Watch(server) as watch:
        r, seconds = timed(lambda: server_client.post("/v1/jacobian", content=text,
                                               headers={"content-type": "application/json"}))
    error = only_error(r)
    assert r.status_code == 422 and error["type"] == "too_many_links", error
    assert error["loc"] == ["body", "chain", "links"] and "KINEMATICS_MAX_LINKS" in error["msg"]
    assert seconds < 0.5, f"{seconds:.2f} s"
    watch.assert_healthy()
