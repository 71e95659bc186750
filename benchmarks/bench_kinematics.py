"""Library benchmark on the assignment arm: one configuration, and batches of 1,000 and 100,000.

Each figure is one call that computes the base pose of every frame and the end-effector
Jacobian, with results in their public layout (``(N, 8, 4, 4)`` and ``(N, 6, 7)``). Baselines
measured in the same run:

- a textbook loop (what one writes by hand: ``T = T @ T0 @ Rz(q)`` per link, ``np.cross`` per
  column), for one configuration;
- the stacked path (``(N, n + 1, 4, 4)`` matmuls) forced on the whole batch, for batches.

Run: ``python benchmarks/bench_kinematics.py [--quick]``. Single-threaded BLAS; best of
several repeats, since these machines are noisy.
"""

from __future__ import annotations

import argparse
import os
import timeit

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

import kinematics as K
from kinematics import _stacked


def textbook(chain: K.Chain, q: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
    """All base poses and the end-effector Jacobian, written the obvious way."""
    poses = [np.eye(4)]
    col = 0
    for T0, joint in zip(chain.zero_transforms, chain.joint_types, strict=True):
        M = np.eye(4)
        if joint is K.JointType.REVOLUTE:
            M[:3, :3] = K.rotation_z(q[col])
        elif joint is K.JointType.PRISMATIC:
            M[2, 3] = q[col]
        col += joint.is_moving
        poses.append(poses[-1] @ T0 @ M)
    p_e = poses[-1][:3, 3]
    J = np.zeros((6, chain.dof))
    for c, link in enumerate(chain.moving_links):
        z, p = poses[link][:3, 2], poses[link][:3, 3]
        if chain.joint_types[link - 1] is K.JointType.REVOLUTE:
            J[:3, c], J[3:, c] = z, np.cross(z, p_e - p)
        else:
            J[3:, c] = z
    return poses, J


def best(fn, number: int, repeat: int) -> float:
    """Best time of one call, in seconds."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats (for CI smoke runs)")
    args = parser.parse_args()
    scale = 0.1 if args.quick else 1.0
    robot = K.assignment_arm()
    chain, q = robot.chain, robot.q

    def ours_single() -> None:
        kin = K.forward_kinematics(chain, q, jacobian_of="e")
        kin.jacobian()

    n = max(int(20000 * scale), 200)
    t_ours = best(ours_single, n, 7)
    t_text = best(lambda: textbook(chain, q), max(n // 4, 50), 7)
    print("assignment arm (7 links), all frames + end-effector Jacobian")
    print(f"  one configuration: {t_ours * 1e6:8.2f} us/call"
          f"   textbook loop {t_text * 1e6:8.2f} us   speed-up x{t_text / t_ours:.1f}")

    rng = np.random.default_rng(0)
    for size in (1_000, 100_000):
        Q = rng.uniform(-np.pi, np.pi, size=(size, chain.dof))

        def ours_batch(Q: np.ndarray = Q) -> None:
            K.forward_kinematics(chain, Q, jacobian_of="e").jacobian()

        def stacked_batch(Q: np.ndarray = Q) -> None:
            _stacked.jacobian_from_poses(chain, _stacked.base_transforms(chain, Q)[0], 7)

        number = 20 if size == 1_000 else 3
        repeat = max(int(7 * scale), 2)
        t_b = best(ours_batch, number, repeat)
        t_s = best(stacked_batch, number, repeat)
        print(f"  batch of {size:>7,}: {t_b / size * 1e6:8.3f} us/config"
              f"   stacked 4x4 path {t_s / size * 1e6:8.3f} us/config   speed-up x{t_s / t_b:.1f}")


if __name__ == "__main__":
    main()
