"""Inverse kinematics as a robotics engineer meets it: 1,000 goals per built-in robot, made from
q drawn uniformly within the robot's published joint limits, solved within those limits.

Prints, per robot: the success rate (position <= 1e-6 m and angle <= 1e-5 rad by the forward
kinematics, and every joint within its limits), the median and p95 time of one solve called
alone, the time of the whole batch (1 and 2 threads); with the Robotics Toolbox installed
(``pip install roboticstoolbox-python``), its ``ik_LM`` (C++) on the same robots (read from
our URDF export, which carries the limits), the same goals and limits, its own defaults
(30 iterations, 100 searches, joint limits on), in the same run, its success judged by the
same forward kinematics and limits. Then ``POST /v1/ik`` with one goal, end to end on a real
server on 127.0.0.1. All loops are bounded.

Targets (issue 23): success >= 99.9 %, one solve median <= 0.10 ms and p95 <= 0.5 ms, a batch
of 1,000 <= 30 ms, POST /v1/ik median <= 1.5 ms.

Run: ``python benchmarks/bench_motion.py [--goals N] [--single N]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import httpx
import numpy as np

import kinematics as K

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.service.server import running_server

POSITION, ANGLE = 1e-6, 1e-5


def met(chain: K.Chain, q: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """Which answers meet the tolerances, by our forward kinematics, within the limits."""
    lower, upper = K.joint_limits(chain)
    rho, e = K.pose_error(K.transform_wrt_base(chain, q, "e"), goals)
    return ((np.linalg.norm(e, axis=-1) <= POSITION) & (np.linalg.norm(rho, axis=-1) <= ANGLE)
            & np.all((q >= lower - 1e-12) & (q <= upper + 1e-12), axis=-1))


def timed(solve, count: int) -> list[float]:
    times = []
    for i in range(count):
        start = time.perf_counter()
        solve(i)
        times.append(time.perf_counter() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goals", type=int, default=1000)
    parser.add_argument("--single", type=int, default=300, help="solves timed one at a time")
    args = parser.parse_args()
    try:
        import roboticstoolbox as rtb
    except ImportError:
        rtb = None
    rng = np.random.default_rng(3)
    print(f"inverse kinematics, {args.goals} goals per robot from q uniform within its "
          f"published limits; success = {POSITION:g} m and {ANGLE:g} rad, within the limits")
    print(f"  {'robot':<12}{'ours ok':>9}{'median':>9}{'p95':>9}{'batch':>9}{'2 thr':>9}"
          + (f"{'ik_LM ok':>10}{'median':>9}{'p95':>9}{'ratio':>8}" if rtb else ""))
    for name in K.ROBOTS:
        chain = K.get_robot(name).chain
        lower, upper = K.joint_limits(chain)
        goals = K.transform_wrt_base(chain, rng.uniform(lower, upper, (args.goals, chain.dof)),
                                     "e")
        K.inverse_kinematics(chain, goals[:2])  # both variants compiled before timing
        K.inverse_kinematics(chain, goals[:2], threads=2)
        start = time.perf_counter()
        batch = K.inverse_kinematics(chain, goals)
        t_batch = time.perf_counter() - start
        start = time.perf_counter()
        K.inverse_kinematics(chain, goals, threads=2)
        t_two = time.perf_counter() - start
        ok = met(chain, batch.q, goals).mean()
        singles = timed(lambda i, c=chain, g=goals: K.inverse_kinematics(c, g[i]),
                        min(args.single, args.goals))
        median = statistics.median(singles)
        row = (f"  {name:<12}{ok:>8.1%}{median * 1e3:>7.3f}ms"
               f"{np.percentile(singles, 95) * 1e3:>7.3f}ms{t_batch * 1e3:>7.1f}ms"
               f"{t_two * 1e3:>7.1f}ms")
        if rtb is not None:
            row += rtb_row(rtb, chain, goals, median, args.single)
        print(row)
    http_line(args.single)


def rtb_row(rtb, chain: K.Chain, goals: np.ndarray, ours: float, count: int) -> str:
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as file:
        file.write(K.chain_to_urdf(chain))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        robot = rtb.Robot.URDF(file.name)
    os.unlink(file.name)
    ets = robot.ets(end=robot.links[-1].name)
    answers: list[np.ndarray] = []

    def solve(i: int) -> None:
        answers.append(ets.ik_LM(goals[i], tol=1e-14, joint_limits=True)[0])

    times = timed(solve, len(goals))
    ok = met(chain, np.array(answers), goals).mean()
    median = statistics.median(times[:count])
    return (f"{ok:>9.1%}{median * 1e3:>7.3f}ms{np.percentile(times, 95) * 1e3:>7.3f}ms"
            f"{median / ours:>7.1f}x")


def http_line(count: int) -> None:
    chain = K.get_robot("panda").chain
    lower, upper = K.joint_limits(chain)
    goals = K.transform_wrt_base(chain, np.random.default_rng(9).uniform(
        lower, upper, (count, chain.dof)), "t")
    with running_server(env={"KINEMATICS_WORKERS": "1"}) as server, \
            httpx.Client(base_url=server.url, timeout=30) as client:
        bodies = [{"robot": "panda", "goal": goal.tolist()} for goal in goals]
        for body in bodies[:20]:
            client.post("/v1/ik", json=body).raise_for_status()
        health = timed(lambda i: client.get("/healthz").raise_for_status(), count)
        times = timed(lambda i: client.post("/v1/ik", json=bodies[i]).raise_for_status(),
                      count)
    print(f"POST /v1/ik, one Panda goal, {count} requests one at a time on 127.0.0.1: median "
          f"{statistics.median(times) * 1e3:.2f} ms, p95 {np.percentile(times, 95) * 1e3:.2f} "
          f"ms (GET /healthz beside it: {statistics.median(health) * 1e3:.2f} ms)")


if __name__ == "__main__":
    main()
