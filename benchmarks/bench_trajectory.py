"""Trajectories, each figure beside its baseline in the same run.

- A 7-joint quintic of 1,000 samples (q, q̇, q̈), boundary velocities given: ours, beside
  numpy's ``polyval`` of the same coefficients joint by joint (the plain way) and the
  Robotics Toolbox's ``jtraj`` on the same inputs.
- A Cartesian line of 1,000 samples on the Panda with IK at every one (each solve from the
  last, q̇ and q̈ from the Jacobian): ours, beside the public ``inverse_kinematics`` called
  once per sample from the last solution (the loop one would write) and the Toolbox's
  ``ctraj`` with ``ik_LM`` per sample from the last solution (its Panda read from our URDF
  export, joint limits on), on the same poses.

Targets (issue 40): the quintic ≤ 1 ms, the line ≤ 50 ms. Medians of ``--repeats`` runs.

Run: ``python benchmarks/bench_trajectory.py [--repeats N]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
import warnings
from collections.abc import Callable

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

import kinematics as K

SAMPLES = 1000


def median_ms(run: Callable[[], object], repeats: int) -> float:
    run()  # compiled and cached before timing
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1e3


def quintic_by_polyval(q0: np.ndarray, q1: np.ndarray, qd0: np.ndarray, qd1: np.ndarray,
                       T: float) -> tuple[np.ndarray, ...]:
    """The baseline: each joint's quintic solved from its six conditions and evaluated by
    ``np.polyval`` with its derivatives."""
    t = np.linspace(0, T, SAMPLES)
    A = np.array([[0, 0, 0, 0, 0, 1], [T**5, T**4, T**3, T**2, T, 1],
                  [0, 0, 0, 0, 1, 0], [5 * T**4, 4 * T**3, 3 * T**2, 2 * T, 1, 0],
                  [0, 0, 0, 2, 0, 0], [20 * T**3, 12 * T**2, 6 * T, 2, 0, 0]])
    out = np.empty((3, SAMPLES, len(q0)))
    for j in range(len(q0)):
        c = np.linalg.solve(A, [q0[j], q1[j], qd0[j], qd1[j], 0, 0])
        out[0, :, j] = np.polyval(c, t)
        out[1, :, j] = np.polyval(np.polyder(c), t)
        out[2, :, j] = np.polyval(np.polyder(c, 2), t)
    return tuple(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=50)
    args = parser.parse_args()
    try:
        import roboticstoolbox as rtb
        import spatialmath as sm
    except ImportError:
        rtb = sm = None
    panda = K.get_robot("panda")
    q0, q1 = panda.q, panda.q + np.array([0.5, 0.3, -0.4, 0.5, 0.6, 0.4, -0.5])
    qd0, qd1 = np.full(7, 0.1), np.full(7, -0.1)

    ours = median_ms(lambda: K.quintic(q0, q1, duration=2.0, qd0=qd0, qd1=qd1,
                                       samples=SAMPLES), args.repeats)
    plain = median_ms(lambda: quintic_by_polyval(q0, q1, qd0, qd1, 2.0), args.repeats)
    mine = K.quintic(q0, q1, duration=2.0, qd0=qd0, qd1=qd1, samples=SAMPLES)
    assert np.allclose(mine.q, quintic_by_polyval(q0, q1, qd0, qd1, 2.0)[0], atol=1e-9)
    line = (f"7-joint quintic, {SAMPLES} samples: ours {ours:.3f} ms (target ≤ 1 ms); "
            f"numpy polyval per joint {plain:.3f} ms")
    if rtb is not None:
        theirs = median_ms(lambda: rtb.jtraj(q0, q1, np.linspace(0, 2, SAMPLES), qd0=qd0,
                                             qd1=qd1), args.repeats)
        same = np.abs(rtb.jtraj(q0, q1, np.linspace(0, 2, SAMPLES), qd0=qd0, qd1=qd1).q
                      - mine.q).max()
        line += f"; Toolbox jtraj {theirs:.3f} ms (largest difference {same:.1e} rad)"
    print(line)

    start = K.transform_wrt_base(panda.chain, panda.q, "t")
    end = np.array(start)
    end[:3, 3] += [0.1, 0.2, -0.1]
    end[:3, :3] = K.rotation_z(0.5) @ end[:3, :3]
    repeats = max(3, args.repeats // 5)
    path = K.cartesian_line(panda.chain, start, end, duration=2.0, q0=panda.q, samples=SAMPLES)
    assert path.failure is None
    ours = median_ms(lambda: K.cartesian_line(panda.chain, start, end, duration=2.0,
                                              q0=panda.q, samples=SAMPLES), repeats)

    def loop() -> np.ndarray:
        q, out = panda.q, []
        for pose in path.poses:
            q = K.inverse_kinematics(panda.chain, pose, q0=q, restarts=0).q
            out.append(q)
        return np.array(out)

    plain = median_ms(loop, repeats)
    print(f"Panda Cartesian line, {SAMPLES} samples, IK at each: ours {ours:.1f} ms (target "
          f"≤ 50 ms); inverse_kinematics per sample in a loop {plain:.1f} ms")
    if rtb is not None:
        theirs = toolbox_line(rtb, sm, panda, path, start, end, repeats)
        print(f"  Toolbox ctraj + ik_LM per sample from the last: {theirs:.1f} ms")


def toolbox_line(rtb, sm, panda: K.Robot, path: K.CartesianPath, start: np.ndarray,
                 end: np.ndarray, repeats: int) -> float:
    """The Toolbox's ctraj and ik_LM from the last solution, on our Panda (its URDF export);
    checked to reach the same poses."""
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as file:
        file.write(K.chain_to_urdf(panda.chain))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        robot = rtb.Robot.URDF(file.name)
    os.unlink(file.name)
    ets = robot.ets(end=robot.links[-1].name)
    s = path.s

    def run() -> np.ndarray:
        poses = rtb.ctraj(sm.SE3(start, check=False), sm.SE3(end, check=False), s=s)
        q, out = np.array(panda.q), []  # writable: the Toolbox's C++ takes no read-only q0
        for pose in poses.A:
            q = ets.ik_LM(pose, q0=q, tol=1e-14, joint_limits=True)[0]
            out.append(q)
        return np.array(out)

    reached = K.transform_wrt_base(panda.chain, run(), "t")
    assert np.abs(reached - path.poses).max() < 1e-4
    return median_ms(run, repeats)


if __name__ == "__main__":
    main()
