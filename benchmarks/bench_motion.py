"""Inverse kinematics on 1,000 random reachable goals per built-in robot (goals from random q,
random starts), and the kinematic simulation of the course's tool.

Prints, per robot: the success rate (position ≤ 1e-6 m and angle ≤ 1e-5 rad, checked by the
forward kinematics), the time of the whole batch (solved vectorised), and the median / p95
time of one solve called alone; with the Robotics Toolbox installed
(``pip install roboticstoolbox-python``), its ``ik_LM`` (C++) and ``ikine_LM`` (Python) on the
same robots (read from our URDF export), the same goals, starts and joint limits (±π, ±0.3 m)
in the same run, with their success judged by the same forward kinematics. All loops are bounded.

Run: ``python benchmarks/bench_motion.py [--goals N]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

import kinematics as K

POSITION, ANGLE = 1e-6, 1e-5


def met(chain: K.Chain, q: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """Which answers meet the tolerances, by our forward kinematics."""
    rho, e = K.pose_error(K.transform_wrt_base(chain, q, "e"), goals)
    return (np.linalg.norm(e, axis=-1) <= POSITION) & (np.linalg.norm(rho, axis=-1) <= ANGLE)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goals", type=int, default=1000)
    parser.add_argument("--single", type=int, default=200, help="solves timed one at a time")
    args = parser.parse_args()
    try:
        import roboticstoolbox as rtb
    except ImportError:
        rtb = None
    rng = np.random.default_rng(3)
    print(f"inverse kinematics, {args.goals} random reachable goals per robot, random starts;"
          f" success = {POSITION:g} m and {ANGLE:g} rad")
    print(f"  {'robot':<12}{'ours ok':>9}{'batch':>9}{'median':>9}{'p95':>9}"
          + (f"{'ik_LM ok':>10}{'median':>9}{'p95':>9}{'ikine ok':>10}{'median':>9}"
             if rtb else ""))
    for name in K.ROBOTS:
        chain = limited(K.get_robot(name).chain)
        span = K.joint_limits(chain)[1]
        Q = rng.uniform(-span, span, size=(args.goals, chain.dof))
        goals = K.transform_wrt_base(chain, Q, "e")
        starts = rng.uniform(-span, span, size=(args.goals, chain.dof))
        start = time.perf_counter()
        batch = K.inverse_kinematics(chain, goals, q0=starts)
        t_batch = time.perf_counter() - start
        ok = met(chain, batch.q, goals).mean()
        singles = []
        for i in range(min(args.single, args.goals)):
            start = time.perf_counter()
            K.inverse_kinematics(chain, goals[i], q0=starts[i])
            singles.append(time.perf_counter() - start)
        row = (f"  {name:<12}{ok:>8.1%} {t_batch:>7.3f}s{statistics.median(singles) * 1e3:>7.2f}ms"
               f"{np.percentile(singles, 95) * 1e3:>7.2f}ms")
        if rtb is not None:
            row += rtb_row(rtb, chain, goals, starts, args.single)
        print(row)


def limited(chain: K.Chain) -> K.Chain:
    """The chain with the same limits for every solver: ±π (revolute), ±0.3 m (prismatic)."""
    links = []
    for link in chain.links:
        bound = 0.3 if link.joint is K.JointType.PRISMATIC else np.pi
        limits = K.JointLimits(lower=-bound, upper=bound) if link.joint.is_moving else None
        links.append(K.Link(link.transform, link.joint, link.name, limits))
    return K.Chain(links=tuple(links), name=chain.name, base_name=chain.base_name)


def rtb_row(rtb, chain: K.Chain, goals: np.ndarray, starts: np.ndarray, count: int) -> str:
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as file:
        file.write(K.chain_to_urdf(chain))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        robot = rtb.Robot.URDF(file.name)
    os.unlink(file.name)
    ets = robot.ets(end=robot.links[-1].name)
    results = {}
    for label, solve in (("ik_LM", ets.ik_LM), ("ikine_LM", ets.ikine_LM)):
        answers, times = [], []
        n = len(goals) if label == "ik_LM" else min(count, len(goals))
        for i in range(n):
            start = time.perf_counter()
            solution = solve(goals[i], q0=starts[i], tol=1e-14, ilimit=100, slimit=10)
            times.append(time.perf_counter() - start)
            answers.append(solution[0] if isinstance(solution, tuple) else solution.q)
        ok = met(chain, np.array(answers), goals[:n]).mean()
        results[label] = (ok, statistics.median(times), np.percentile(times, 95))
    lm, py = results["ik_LM"], results["ikine_LM"]
    return (f"{lm[0]:>9.1%} {lm[1] * 1e3:>7.2f}ms{lm[2] * 1e3:>7.2f}ms"
            f"{py[0]:>9.1%} {py[1] * 1e3:>7.2f}ms")


if __name__ == "__main__":
    main()
