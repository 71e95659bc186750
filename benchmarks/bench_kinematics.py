"""Library benchmark on the assignment arm: one configuration, and batches of 1,000 and 100,000.

Each figure is one call that computes the base pose of every frame and the end-effector
Jacobian, with results in their public layout (``(N, 8, 4, 4)`` and ``(N, 6, 7)``). Baselines
measured in the same run:

- a textbook numpy loop (``T = T @ T0 @ Rz(q)`` per link, ``np.cross`` per column), for one
  configuration;
- Pinocchio (the test extra has it) per call, with its frames and Jacobian copied out to
  numpy, and in a Python loop over a batch (how Pinocchio does batches from Python), on every
  built-in robot and on chains of 7, 14, 28 and 56 joints;
- building a chain: the former link-by-link validation (``check_transform`` per link);
- two threads against one on a batch of 100,000;
- a fresh process's first answer (import, load the compiled code, compute).

Run: ``python benchmarks/bench_kinematics.py [--quick]``. Single-threaded BLAS; best of
several repeats, since these machines are noisy.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
import timeit

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

import kinematics as K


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
        K.forward_kinematics(chain, q, jacobian_of="e").jacobian()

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

        number = 20 if size == 1_000 else 3
        repeat = max(int(7 * scale), 2)
        t_b = best(ours_batch, number, repeat)
        K.set_threads(2)
        t_2 = best(ours_batch, number, repeat)
        K.set_threads(1)
        t_floor = best(lambda size=size: output_floor(size, chain), number, repeat)
        print(f"  batch of {size:>7,}: {t_b / size * 1e6:8.3f} us/config, 1 thread"
              f"   {t_2 / size * 1e6:8.3f} us/config, 2 threads (x{t_b / t_2:.2f});"
              f" floor (allocating and writing the output once) {t_floor / size * 1e6:.3f}")
        for dtype in (np.float64, np.float32):  # the way past the floor: arrays reused
            out = (np.empty((size, chain.n_links + 1, 4, 4), dtype=dtype),
                   np.empty((size, 6, chain.dof), dtype=dtype))

            def ours_out(Q: np.ndarray = Q, out: tuple = out) -> None:
                K.forward_kinematics(chain, Q, jacobian_of="e", out=out).jacobian()

            ours_out()
            t_o = best(ours_out, number, repeat)
            print(f"      with out= ({np.dtype(dtype).name} arrays reused): "
                  f"{t_o / size * 1e6:8.3f} us/config, 1 thread")
        J_only = np.empty((size, 6, chain.dof))
        t_j = best(lambda Q=Q, J_only=J_only: K.jacobian(chain, Q, "e", out=J_only), number,
                   repeat)
        print(f"      only the Jacobian asked (K.jacobian, out=): {t_j / size * 1e6:8.3f} "
              "us/config, 1 thread")
    construction_section(chain, scale)
    cold_start_section()
    pinocchio_section(scale)
    differential_section(scale)


def output_floor(size: int, chain: K.Chain) -> None:
    """Allocate and write once the arrays a batch answer fills: the memory floor."""
    np.empty((size, chain.n_links + 1, 4, 4)).fill(1.0)
    np.empty((size, 6, chain.dof)).fill(1.0)


def construction_section(chain: K.Chain, scale: float) -> None:
    """Building (validating) a chain, against the former one-link-at-a-time checks."""
    arrays = [np.array(T) for T in chain.zero_transforms]
    lists = [T.tolist() for T in arrays]
    types = list(chain.joint_types)
    number = max(int(5000 * scale), 200)
    t_arrays = best(lambda: K.Chain.from_transforms(arrays, types), number, 5)
    t_lists = best(lambda: K.Chain.from_transforms(lists, types), number, 5)
    t_each = best(lambda: [K.check_transform(T, link=j) for j, T in enumerate(lists)], number, 5)
    print(f"\nbuilding the 7-link chain: {t_arrays * 1e6:7.1f} us from arrays,"
          f" {t_lists * 1e6:7.1f} us from nested lists; the link-by-link checks alone:"
          f" {t_each * 1e6:7.1f} us")


def cold_start_section() -> None:
    """A fresh process: import, load (or compile) the kernels, first answer."""
    code = ("import time; t = time.perf_counter(); import kinematics as K; r = K.assignment_arm();"
            " K.forward_kinematics(r.chain, r.q, jacobian_of='e').jacobian();"
            " print(time.perf_counter() - t)")
    runs = []
    for _ in range(3):
        start = time.perf_counter()
        inner = float(subprocess.run([sys.executable, "-c", code], capture_output=True,
                                     text=True, check=True).stdout)
        runs.append((time.perf_counter() - start, inner))
    wall, inner = min(runs)
    print(f"fresh process, first answer: {inner:.2f} s after start of import"
          f" ({wall:.2f} s including the interpreter's own start)")


def pinocchio_section(scale: float) -> None:
    try:
        import pinocchio as pin
    except ImportError:
        print("pinocchio not installed: skipping the comparison (pip install pin)")
        return

    number = max(int(2000 * scale), 100)

    def compare(chain: K.Chain, q: np.ndarray, Q: np.ndarray, loop: int) -> list[float]:
        """[ours per call, pin per call, ours per config in batch Q, pin per config in a
        Python loop over the first ``loop`` rows of Q], seconds."""
        model = pin.buildModelFromXML(K.chain_to_urdf(chain))
        data = model.createData()
        tip = model.getFrameId(chain.frame_names[-1])
        neutral = pin.neutral(model)
        q_pin = pin.integrate(model, neutral, q)  # continuous joints take (cos, sin)
        Q_pin = [pin.integrate(model, neutral, qi) for qi in Q[:loop]]

        frame_ids = [model.getFrameId(name) for name in chain.frame_names]

        def pin_call(qp: np.ndarray) -> None:
            pin.computeJointJacobians(model, data, qp)  # forward kinematics + joint Jacobians
            pin.updateFramePlacements(model, data)
            pin.getFrameJacobian(model, data, tip, pin.LOCAL_WORLD_ALIGNED)

        def pin_call_copied(qp: np.ndarray) -> None:  # what a caller of ours gets: arrays
            pin_call(qp)
            np.array([data.oMf[i].homogeneous for i in frame_ids])

        def pin_loop() -> None:
            for qp in Q_pin:
                pin_call(qp)

        def ours(q_or_Q: np.ndarray) -> None:
            K.forward_kinematics(chain, q_or_Q, jacobian_of=chain.n_links).jacobian()

        return [best(lambda: ours(q), number, 5),
                best(lambda: pin_call_copied(q_pin), number, 5),
                best(lambda: ours(Q), 3, 3) / len(Q), best(pin_loop, 1, 3) / loop]

    def row(label: object, t: list[float]) -> str:
        return (f"  {label!s:<12}{t[0] * 1e6:10.2f}us{t[1] * 1e6:10.2f}us{t[1] / t[0]:8.2f}"
                f"{t[2] * 1e6:12.3f}us{t[3] * 1e6:10.3f}us{t[3] / t[2]:8.2f}")

    header = (f"  {{:<12}}{'ours/call':>12}{'pin+copy':>12}{'ratio':>8}"
              f"{'ours/config':>14}{'pin loop':>12}{'ratio':>8}")
    rng = np.random.default_rng(1)
    print(f"\nagainst Pinocchio {pin.__version__} (same robots, same run; ratio > 1: ours "
          "faster); per call with its frames copied out to numpy; batches of 1,000, per "
          "configuration")
    print(header.format("robot"))
    for name in K.ROBOTS:
        robot = K.get_robot(name)
        Q = rng.uniform(-np.pi, np.pi, size=(1_000, robot.chain.dof))
        print(row(name, compare(robot.chain, np.asarray(robot.q, dtype=float), Q, 1_000)))
    print("\n  scaling with the number of joints (random revolute chains; our batch of 10,000,"
          " Pinocchio's loop over 1,000); floor: allocating and writing our output once")
    print(header.format("joints"))
    for n in (7, 14, 28, 56):
        transforms = [K.transform_from(K.rotation_x(a), [0.05, 0.0, 0.1])
                      for a in rng.uniform(-np.pi, np.pi, size=n)]
        chain = K.Chain.from_transforms(transforms, ["revolute"] * n)
        Q = rng.uniform(-np.pi, np.pi, size=(10_000, n))
        t_floor = best(lambda chain=chain: output_floor(10_000, chain), 3, 3) / 10_000
        print(row(n, compare(chain, Q[0], Q, 1_000)) + f"   floor {t_floor * 1e6:.3f}us")


def differential_section(scale: float) -> None:
    """Twist, analysis and J-dot: per call and per configuration in a batch of 10,000,
    beside Pinocchio's Jacobian time variation in the same run."""
    robot = K.assignment_arm()
    chain, q = robot.chain, np.asarray(robot.q)
    rng = np.random.default_rng(2)
    qdot = rng.normal(size=chain.dof)
    Q = rng.uniform(-np.pi, np.pi, size=(10_000, chain.dof))
    Qd = rng.normal(size=Q.shape)
    number = max(int(2000 * scale), 100)
    rows = [
        ("twist J qdot", lambda: K.twist(chain, q, qdot), lambda: K.twist(chain, Q, Qd)),
        ("J-dot and drift", lambda: K.jacobian_derivative(chain, q, qdot),
         lambda: K.jacobian_derivative(chain, Q, Qd)),
        ("analysis (SVD, groups)", lambda: K.analyze(chain, q),
         lambda: K.analyze(chain, Q[:1000])),
    ]
    print("\ndifferential kinematics, assignment arm: per call, and per configuration of a batch")
    for label, one, batch in rows:
        t_one = best(one, number, 5)
        size = 1000 if label.startswith("analysis") else len(Q)
        t_batch = best(batch, 1, 3) / size
        print(f"  {label:<24} {t_one * 1e6:8.2f} us/call   {t_batch * 1e6:8.3f} us/config"
              f" (batch of {size:,})")
    try:
        import pinocchio as pin
    except ImportError:
        return
    model = pin.buildModelFromXML(K.chain_to_urdf(chain))
    data = model.createData()
    tip = model.getFrameId(chain.frame_names[-1])
    neutral = pin.neutral(model)
    q_pin = pin.integrate(model, neutral, q)
    Q_pin = [pin.integrate(model, neutral, qi) for qi in Q]

    def pin_call(qp: np.ndarray, v: np.ndarray) -> None:
        pin.computeJointJacobiansTimeVariation(model, data, qp, v)
        pin.updateFramePlacements(model, data)
        np.array(pin.getFrameJacobianTimeVariation(model, data, tip, pin.LOCAL_WORLD_ALIGNED))

    def pin_loop() -> None:
        for qp, v in zip(Q_pin, Qd, strict=True):
            pin_call(qp, v)

    t_one = best(lambda: pin_call(q_pin, qdot), number, 5)
    t_loop = best(pin_loop, 1, 3) / len(Q)
    print(f"  {'Pinocchio J-dot':<24} {t_one * 1e6:8.2f} us/call   {t_loop * 1e6:8.3f} us/config"
          " (a Python loop over the same 10,000)")


if __name__ == "__main__":
    main()
