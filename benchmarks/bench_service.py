"""Service benchmark: a real uvicorn (1 worker) on 127.0.0.1, a load client in this process.

0. Throughput against the framework (``--throughput``, needs ``wrk``): a minimal FastAPI app
   answering /healthz with ORJSONResponse (``benchmarks/minimal_app.py``, the same uvicorn,
   httptools and uvloop), our /healthz at the default log level (request ids, metrics and a
   JSON log line per request on, written to a file), and one-configuration Jacobians by
   robot name and with the chain inline; one worker, 8 connections, ``--rounds`` interleaved
   rounds of 2 s a case (our /healthz runs between the two Jacobians, and every other round
   runs backwards). Prints each one's req/s and CPU time per request in the server's
   process, and each ratio as the median of the rounds' own ratios with its 95 % confidence
   interval, against its target (met when the interval is all above it), and its median
   over the half of the rounds in which the hypervisor took least of the CPU time (steal,
   read from ``/proc/stat`` around each case).
1. Single requests of one configuration, against the framework floor (GET /healthz) of the
   same app, in the same run: the Jacobian of the assignment arm by robot name and with the
   chain inline (POST /v1/jacobian), and geometry plus the Jacobian (POST /v1/geometry).
   Prints requests/s, p50 and p99 latency, and each one's ratio to the floor.
2. Batch request: 10,000 configurations asking for the end-effector pose and Jacobian
   (POST /v1/jacobian, include_pose), timed end to end (send → last byte received and parsed),
   with the JSON encoding of the response timed apart (orjson vs the standard library).
3. With ``--soak S``: S seconds of mixed load (probes, small and inline-chain requests,
   batches, invalid requests, a large batch now and then) over 8 connections; prints
   throughput, p50/p99 and the server's resident memory (with its compute processes) at the
   start, at its peak and at the end.

Every loop is bounded by a request count and a time limit; only loopback is used.
Run: ``python benchmarks/bench_service.py [--requests N] [--seconds S] [--connections C]
[--soak S]``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import NamedTuple

import httpx
import numpy as np
import orjson

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.service.server import free_port, running_server, wait_until


async def _one_connection(host: str, port: int, requests: list[bytes], deadline: float,
                          budget: list[int], latencies: list[float],
                          statuses: dict[bytes, int] | None = None) -> None:
    reader, writer = await asyncio.open_connection(host, port)
    turn = 0
    try:
        while budget[0] > 0 and time.perf_counter() < deadline:
            budget[0] -= 1
            request = requests[turn % len(requests)]
            turn += 1
            start = time.perf_counter()
            writer.write(request)
            head = await reader.readuntil(b"\r\n\r\n")
            length = 0
            for line in head.split(b"\r\n"):
                if line.lower().startswith(b"content-length:"):
                    length = int(line.split(b":", 1)[1])
            body = await reader.readexactly(length)
            latencies.append(time.perf_counter() - start)
            if statuses is not None:
                status = head[9:12]
                statuses[status] = statuses.get(status, 0) + 1
            elif not head.startswith(b"HTTP/1.1 200"):
                raise RuntimeError(f"unexpected answer: {head[:40]!r} {body[:200]!r}")
    finally:
        writer.close()


def http_request(host: str, method: str, path: str, body: bytes | None) -> bytes:
    head = f"{method} {path} HTTP/1.1\r\nHost: {host}\r\n"
    if body is not None:
        head += f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n"
    return (head + "\r\n").encode() + (body or b"")


def load(url: str, method: str, path: str, body: bytes | None, *, requests: int,
         seconds: float, connections: int) -> dict[str, float]:
    """Closed-loop load over keep-alive connections; bounded by count and time."""
    host = url.removeprefix("http://").split(":")[0]
    return load_mix(url, [http_request(host, method, path, body)], requests=requests,
                    seconds=seconds, connections=connections)


def load_mix(url: str, mix: list[bytes], *, requests: int, seconds: float, connections: int,
             statuses: dict[bytes, int] | None = None) -> dict[str, float]:
    """Closed-loop load, each connection going round the raw requests of ``mix``."""
    host, port = url.removeprefix("http://").split(":")
    latencies: list[float] = []
    budget = [requests]

    async def run() -> float:
        start = time.perf_counter()
        deadline = start + seconds
        await asyncio.gather(*(_one_connection(host, int(port), mix[i % len(mix):]
                                               + mix[:i % len(mix)], deadline, budget,
                                               latencies, statuses)
                               for i in range(connections)))
        return time.perf_counter() - start

    elapsed = asyncio.run(run())
    q = statistics.quantiles(latencies, n=100)
    return {"rps": len(latencies) / elapsed, "p50_ms": q[49] * 1e3, "p99_ms": q[98] * 1e3,
            "n": len(latencies)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=20_000, help="per endpoint, at most")
    parser.add_argument("--seconds", type=float, default=10.0, help="per endpoint, at most")
    parser.add_argument("--connections", type=int, default=8)
    parser.add_argument("--batch-repeats", type=int, default=5)
    parser.add_argument("--soak", type=float, default=0.0,
                        help="seconds of mixed load after the rest (0: none; 300 for 5 min)")
    parser.add_argument("--rounds", type=int, default=20,
                        help="interleaved rounds of the throughput comparison")
    parser.add_argument("--throughput", action="store_true",
                        help="only the wrk comparison with a minimal FastAPI app (section 0)")
    parser.add_argument("--url", help="only the single requests, against a running service "
                        "(e.g. a container or deploy/compose.yaml's proxy)")
    args = parser.parse_args()

    import kinematics as K
    arm = K.assignment_arm()
    inline_chain = K.chain_to_dict(arm.chain)
    opts = {"requests": args.requests, "seconds": args.seconds,
            "connections": args.connections}
    if args.throughput:
        throughput(inline_chain, arm.q.tolist(), args.rounds)
        return
    if args.url:
        single_requests(args.url, opts, inline_chain, arm.q.tolist(), f"at {args.url}")
        return
    with running_server(env={"KINEMATICS_WORKERS": "1"}) as server:
        single_requests(server.url, opts, inline_chain, arm.q.tolist(), "1 worker")
        rng = np.random.default_rng(0)
        Q = rng.uniform(-np.pi, np.pi, size=(10_000, 7)).tolist()
        body = orjson.dumps({"robot": "assignment2", "q": Q, "include_pose": True})
        received, parsed = [], []
        with httpx.Client(base_url=server.url, timeout=60) as client:
            for _ in range(args.batch_repeats):
                start = time.perf_counter()
                r = client.post("/v1/jacobian", content=body,
                                headers={"content-type": "application/json"})
                received.append(time.perf_counter() - start)
                result = orjson.loads(r.content)
                parsed.append(time.perf_counter() - start)
                assert r.status_code == 200 and len(result["jacobian"]["matrix"]) == 10_000
        print(f"batch of 10,000 (pose + Jacobian): request {len(body) / 1e6:.1f} MB,"
              f" response {len(r.content) / 1e6:.1f} MB")
        for label, times in (("to the last byte received", received),
                             ("and parsed by the client (orjson)", parsed)):
            print(f"  end to end, {label}: best {min(times) * 1e3:.0f} ms,"
                  f" median {statistics.median(times) * 1e3:.0f} ms")
        if args.soak > 0:
            soak(server, args.soak, inline_chain, arm.q.tolist())

    robot = arm
    kin = K.forward_kinematics(robot.chain, np.array(Q), jacobian_of="e")
    payload = {"matrix": kin.jacobian(), "pose": np.ascontiguousarray(kin.pose("e"))}
    t_orjson = min(timeit(lambda: orjson.dumps(payload, option=orjson.OPT_SERIALIZE_NUMPY))
                   for _ in range(3))
    as_lists = {k: v.tolist() for k, v in payload.items()}
    t_tolist = min(timeit(lambda: {k: v.tolist() for k, v in payload.items()}) for _ in range(3))
    t_json = min(timeit(lambda: json.dumps(as_lists)) for _ in range(3))
    print("  JSON encoding of that response: orjson (numpy arrays) "
          f"{t_orjson * 1e3:.1f} ms; tolist + json.dumps {(t_tolist + t_json) * 1e3:.1f} ms")


def _cpu_seconds(pid: int) -> float:
    """CPU time (user + system, s) that process ``pid`` has used (the load client's is not
    in it)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _cpu_shares() -> list[int]:
    """The machine's CPU time so far (ticks: user, nice, system, idle, iowait, irq, softirq,
    steal), from ``/proc/stat``; empty where there is none."""
    try:
        return [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:9]]
    except OSError:
        return []


def _steal(before: list[int], after: list[int]) -> float | None:
    """The share of CPU time the hypervisor took between two :func:`_cpu_shares` (None if
    unknown): a virtual machine's slow phases, which no ratio within a round escapes."""
    spent = [b - a for a, b in zip(before, after, strict=False)]
    return spent[7] / sum(spent) if len(spent) == 8 and sum(spent) else None


def _wrk(url: str, body: bytes | None, pid: int, seconds: float = 5.0) -> Measured:
    """wrk (1 thread, 8 connections) on ``url``, GET or POST ``body``: its requests/s, the
    CPU time (µs) server process ``pid`` spent per request meanwhile, and the steal."""
    script = None
    if body is not None:
        script = tempfile.NamedTemporaryFile("w", suffix=".lua", delete=False)  # noqa: SIM115
        script.write('wrk.method = "POST"\nwrk.headers["Content-Type"] = "application/json"'
                     f"\nwrk.body = {json.dumps(body.decode())}\n")
        script.close()
    try:
        cpu, shares = _cpu_seconds(pid), _cpu_shares()
        out = subprocess.run(["wrk", "-t1", "-c8", f"-d{seconds:g}s",
                              *(["-s", script.name] if script else []), url],
                             capture_output=True, text=True, timeout=seconds + 30, check=True)
        cpu, steal = _cpu_seconds(pid) - cpu, _steal(shares, _cpu_shares())
    finally:
        if script is not None:
            Path(script.name).unlink()
    served = int(re.search(r"(\d+) requests in", out.stdout).group(1))
    rps = float(re.search(r"Requests/sec:\s+([\d.]+)", out.stdout).group(1))
    return Measured(rps, cpu / max(served, 1) * 1e6, steal)


class Measured(NamedTuple):
    """One case's load in one round: requests/s, server CPU time per request (µs), and the
    share of the machine's CPU time the hypervisor took meanwhile (None if unknown)."""

    rps: float
    cpu_us: float
    steal: float | None


def throughput(inline_chain: dict, q: list[float], rounds: int) -> None:
    """Section 0: our /healthz and Jacobians beside a minimal FastAPI app, same run."""
    if shutil.which("wrk") is None:
        print("wrk not installed (apt-get install wrk): skipping the throughput comparison")
        return
    port = free_port()
    minimal = subprocess.Popen(
        [sys.executable, "-m", "uvicorn", "benchmarks.minimal_app:app", "--port", str(port),
         "--http", "httptools", "--loop", "uvloop", "--log-level", "warning",
         "--no-access-log"], cwd=Path(__file__).resolve().parents[1])
    floor_url = f"http://127.0.0.1:{port}"
    try:
        wait_until(floor_url, "/healthz", minimal, 30, interval=0.05)
        _compare(floor_url, minimal.pid, inline_chain, q, rounds)
    finally:
        minimal.terminate()
        minimal.wait(timeout=10)


def _compare(floor_url: str, floor_pid: int, inline_chain: dict, q: list[float],
             rounds: int) -> None:
    with tempfile.TemporaryDirectory() as folder, \
            running_server(env={"KINEMATICS_LOG_LEVEL": "info"},
                           log=Path(folder) / "service.log") as ours:
        pid = ours.process.pid  # one worker: uvicorn serves in this process
        cases = {  # in the order they run: our /healthz next to both Jacobians
            "minimal FastAPI GET /healthz": (floor_url + "/healthz", None, floor_pid),
            "POST /v1/jacobian, robot": (ours.url + "/v1/jacobian",
                                         orjson.dumps({"robot": "assignment2"}), pid),
            "GET /healthz": (ours.url + "/healthz", None, pid),
            "POST /v1/jacobian, inline": (ours.url + "/v1/jacobian",
                                          orjson.dumps({"chain": inline_chain, "q": q}), pid),
        }
        for url, body, server in cases.values():  # warm
            _wrk(url, body, server, seconds=1)
        runs: dict[str, list[Measured]] = {name: [] for name in cases}
        shares = _cpu_shares()
        # interleaved rounds, so that the machine's noise hits every case alike; every other
        # round runs backwards (a drift within a round favours no case)
        order = list(cases)
        for round_number in range(rounds):
            for name in order if round_number % 2 == 0 else order[::-1]:
                url, body, server = cases[name]
                runs[name].append(_wrk(url, body, server, seconds=2))
        steal = _steal(shares, _cpu_shares())
        lines = len((Path(folder) / "service.log").read_text().splitlines())
    print(f"throughput, one worker, wrk -t1 -c8, {rounds} interleaved rounds of 2 s a case (our "
          "/healthz between the Jacobians, every other round backwards): "
          "median req/s and server CPU time per request (µs); each ratio is the median of the "
          "rounds' own (the cases of a round ran within seconds of each other: this machine's "
          "speed drifts more than that between rounds), with the 95 % confidence interval of "
          "that median, and its median over the quieter half of the rounds: those where the "
          "hypervisor took least of the CPU time (steal) while the two cases ran")
    for name, against, target in (
            ("minimal FastAPI GET /healthz", None, None),
            ("GET /healthz", "minimal FastAPI GET /healthz", 0.80),
            ("POST /v1/jacobian, robot", "GET /healthz", 0.85),
            ("POST /v1/jacobian, inline", "GET /healthz", 0.80)):
        print(f"  {name:<30} {statistics.median(m.rps for m in runs[name]):7.0f} req/s "
              f"{statistics.median(m.cpu_us for m in runs[name]):6.1f} µs")
        if against is not None:
            which = "the minimal app" if against.startswith("minimal") else "our /healthz"
            print(f"      of {which}: {_ratios(runs[name], runs[against], target)}")
    print(f"  ({lines:,} access log lines written meanwhile"
          + ("" if steal is None else f"; the hypervisor took {steal:.0%} of this machine's "
             "CPU time meanwhile (steal): compare runs of similar steal") + ")")


def _ratios(case: list[Measured], base: list[Measured], target: float) -> str:
    """A case's ratios to its base, round by round (req/s, and the inverse of CPU time per
    request), summed up: the median over all rounds with its 95 % confidence interval, the
    verdict (met when the whole interval is at or above the target, missed when it is all
    below, else within the noise), and the median of the quieter half by steal."""
    by_rps = [c.rps / b.rps for c, b in zip(case, base, strict=True)]
    by_cpu = [b.cpu_us / c.cpu_us for c, b in zip(case, base, strict=True)]
    median = statistics.median(by_rps)
    low, high = median_interval(by_rps)
    verdict = ("met" if low >= target else "MISSED" if high < target
               else "within the noise of it, " + ("above" if median >= target else "BELOW"))
    text = (f"{median:.2f} by req/s (95 % interval {low:.2f}–{high:.2f}), "
            f"{statistics.median(by_cpu):.2f} by CPU; target {target:.2f}: {verdict}")
    steals = [None if c.steal is None or b.steal is None else max(c.steal, b.steal)
              for c, b in zip(case, base, strict=True)]
    known = [steal for steal in steals if steal is not None]
    if len(known) < max(len(steals), 2):  # some unknown, or too few to halve
        return text
    quiet = sorted(range(len(known)), key=known.__getitem__)[:len(known) // 2]
    return (text + f"; the quieter {len(quiet)} rounds (steal ≤ {known[quiet[-1]]:.0%}, "
            f"the others up to {max(known):.0%}): "
            f"{statistics.median(by_rps[i] for i in quiet):.2f} by req/s")


def median_interval(values: list[float], confidence: float = 0.95) -> tuple[float, float]:
    """A distribution-free interval that holds the median of what ``values`` were drawn from
    with at least ``confidence`` (order statistics: the median is below a value's rank with
    binomial odds); the extremes when there are too few values for that confidence."""
    ordered, n = sorted(values), len(values)
    outside, k = 0.0, 0  # P(fewer than k+1 of n values fall below the median), one side
    while k < n // 2:
        chance = math.comb(n, k) / 2 ** n
        if 2 * (outside + chance) > 1 - confidence:
            break
        outside, k = outside + chance, k + 1
    return ordered[max(k - 1, 0)], ordered[min(n - k, n - 1)]


def single_requests(url: str, opts: dict, inline_chain: dict, q: list[float], where: str
                    ) -> None:
    """Requests of one configuration against the floor (GET /healthz) of the same server."""
    load(url, "GET", "/healthz", None, requests=500, seconds=2, connections=2)  # warm
    floor = load(url, "GET", "/healthz", None, **opts)
    cases = {
        "POST /v1/jacobian, robot": {"robot": "assignment2"},
        "POST /v1/jacobian, inline": {"chain": inline_chain, "q": q},
        "POST /v1/geometry + J": {"robot": "assignment2", "jacobian": {"frame": "e"}},
    }
    print(f"single request, {where}, "
          f"{opts['connections']} keep-alive connections (closed loop, loopback)")
    print(f"  {'GET /healthz (floor)':<28} {floor['rps']:8.0f} req/s   p50 "
          f"{floor['p50_ms']:6.2f} ms   p99 {floor['p99_ms']:6.2f} ms")
    for name, payload in cases.items():
        path = name.split()[1].rstrip(",")
        r = load(url, "POST", path, orjson.dumps(payload), **opts)
        print(f"  {name:<28} {r['rps']:8.0f} req/s   p50 {r['p50_ms']:6.2f} ms"
              f"   p99 {r['p99_ms']:6.2f} ms   {r['rps'] / floor['rps']:5.2f} of the floor")


def soak(server, seconds: float, chain: dict, q: list[float]) -> None:
    """Mixed load for ``seconds``: throughput, latency and resident memory over time."""
    host = server.url.removeprefix("http://").split(":")[0]
    rng = np.random.default_rng(1)
    mix = [
        http_request(host, "GET", "/healthz", None),
        http_request(host, "POST", "/v1/jacobian", orjson.dumps({"robot": "assignment2"})),
        http_request(host, "POST", "/v1/jacobian", orjson.dumps({"chain": chain, "q": q})),
        http_request(host, "POST", "/v1/transform", orjson.dumps(
            {"robot": "puma560", "frame": "6", "wrt": "2"})),
        http_request(host, "POST", "/v1/geometry", orjson.dumps(
            {"robot": "ur5", "q": rng.uniform(-3, 3, (100, 6)).tolist(), "jacobian": {}})),
        http_request(host, "POST", "/v1/jacobian", orjson.dumps(
            {"robot": "assignment2", "frame": "nope"})),  # 422
        http_request(host, "POST", "/v1/jacobian", b'{"robot": "assignment2",'),  # 422
        http_request(host, "POST", "/v1/jacobian", orjson.dumps(
            {"robot": "panda", "q": rng.uniform(-3, 3, (5_000, 7)).tolist()})),  # large
    ]
    start_rss = peak = server.rss_bytes()
    stop = False

    def sample() -> None:
        nonlocal peak
        while not stop:
            peak = max(peak, server.rss_bytes())
            time.sleep(1.0)

    import threading
    sampler = threading.Thread(target=sample)
    sampler.start()
    statuses: dict[bytes, int] = {}
    try:
        r = load_mix(server.url, mix, requests=10_000_000, seconds=seconds, connections=8,
                     statuses=statuses)
    finally:
        stop = True
        sampler.join()
    end_rss = server.rss_bytes()
    print(f"soak: {seconds:.0f} s of mixed load, 8 connections: {r['n']:.0f} requests,"
          f" {r['rps']:.0f} req/s, p50 {r['p50_ms']:.2f} ms, p99 {r['p99_ms']:.2f} ms")
    print("  statuses: " + ", ".join(f"{k.decode()}: {v}" for k, v in sorted(statuses.items())))
    print(f"  server RSS (with compute processes): start {start_rss / 2**20:.0f} MiB,"
          f" peak {peak / 2**20:.0f} MiB, end {end_rss / 2**20:.0f} MiB")


def timeit(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


if __name__ == "__main__":
    main()
