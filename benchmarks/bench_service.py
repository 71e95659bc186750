"""Service benchmark: a real uvicorn (1 worker) on 127.0.0.1, a load client in this process.

1. Single request: one configuration of the assignment arm asking for geometry plus the
   end-effector Jacobian (POST /v1/geometry), against the framework floor (GET /healthz) of the
   same app, in the same run. Prints requests/s, p50 and p99 latency, and the ratio.
2. Batch request: 10,000 configurations asking for the end-effector pose and Jacobian
   (POST /v1/jacobian, include_pose), timed end to end (send → last byte received and parsed),
   with the JSON encoding of the response timed apart (orjson vs the standard library).

Every loop is bounded by a request count and a time limit; only loopback is used.
Run: ``python benchmarks/bench_service.py [--requests N] [--seconds S] [--connections C]``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import statistics
import sys
import time
from pathlib import Path

import httpx
import numpy as np
import orjson

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.service.server import running_server


async def _one_connection(host: str, port: int, request: bytes, deadline: float,
                          budget: list[int], latencies: list[float]) -> None:
    reader, writer = await asyncio.open_connection(host, port)
    try:
        while budget[0] > 0 and time.perf_counter() < deadline:
            budget[0] -= 1
            start = time.perf_counter()
            writer.write(request)
            head = await reader.readuntil(b"\r\n\r\n")
            length = 0
            for line in head.split(b"\r\n"):
                if line.lower().startswith(b"content-length:"):
                    length = int(line.split(b":", 1)[1])
            body = await reader.readexactly(length)
            latencies.append(time.perf_counter() - start)
            if not head.startswith(b"HTTP/1.1 200"):
                raise RuntimeError(f"unexpected answer: {head[:40]!r} {body[:200]!r}")
    finally:
        writer.close()


def load(url: str, method: str, path: str, body: bytes | None, *, requests: int,
         seconds: float, connections: int) -> dict[str, float]:
    """Closed-loop load over keep-alive connections; bounded by count and time."""
    host, port = url.removeprefix("http://").split(":")
    head = f"{method} {path} HTTP/1.1\r\nHost: {host}\r\n"
    if body is not None:
        head += f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n"
    request = (head + "\r\n").encode() + (body or b"")
    latencies: list[float] = []
    budget = [requests]

    async def run() -> float:
        start = time.perf_counter()
        deadline = start + seconds
        await asyncio.gather(*(_one_connection(host, int(port), request, deadline, budget,
                                               latencies) for _ in range(connections)))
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
    args = parser.parse_args()

    with running_server(env={"KINEMATICS_WORKERS": "1"}) as server:
        geometry = orjson.dumps({"robot": "assignment2", "jacobian": {"frame": "e"}})
        opts = {"requests": args.requests, "seconds": args.seconds,
                "connections": args.connections}
        load(server.url, "GET", "/healthz", None, requests=500, seconds=2, connections=2)  # warm
        floor = load(server.url, "GET", "/healthz", None, **opts)
        real = load(server.url, "POST", "/v1/geometry", geometry, **opts)
        print("single request, 1 worker, "
              f"{args.connections} keep-alive connections (closed loop, loopback)")
        for name, r in (("GET /healthz (floor)", floor), ("POST /v1/geometry + J", real)):
            print(f"  {name:<24} {r['rps']:8.0f} req/s   p50 {r['p50_ms']:6.2f} ms"
                  f"   p99 {r['p99_ms']:6.2f} ms   ({r['n']:.0f} requests)")
        print(f"  throughput vs floor: {real['rps'] / floor['rps']:.0%}")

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

    import kinematics as K
    robot = K.assignment_arm()
    kin = K.forward_kinematics(robot.chain, np.array(Q), jacobian_of="e")
    payload = {"matrix": kin.jacobian(), "pose": np.ascontiguousarray(kin.pose("e"))}
    t_orjson = min(timeit(lambda: orjson.dumps(payload, option=orjson.OPT_SERIALIZE_NUMPY))
                   for _ in range(3))
    as_lists = {k: v.tolist() for k, v in payload.items()}
    t_tolist = min(timeit(lambda: {k: v.tolist() for k, v in payload.items()}) for _ in range(3))
    t_json = min(timeit(lambda: json.dumps(as_lists)) for _ in range(3))
    print("  JSON encoding of that response: orjson (numpy arrays) "
          f"{t_orjson * 1e3:.1f} ms; tolist + json.dumps {(t_tolist + t_json) * 1e3:.1f} ms")


def timeit(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


if __name__ == "__main__":
    main()
