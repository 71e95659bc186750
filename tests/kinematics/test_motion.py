"""Motion against hand-computed cases and the forward kinematics: the pose error's convention
(rotations about x, near 0 and π), one control step of a planar 2R, the simulation of the
assignment arm with the course's tool, and inverse kinematics checked by forward kinematics."""

from __future__ import annotations

import numpy as np
import pytest

import kinematics as K

from ..conftest import random_rotation


def rx(theta: float) -> np.ndarray:
    return K.transform_from(K.rotation_x(theta), [0, 0, 0])


@pytest.mark.parametrize("theta", [0.0, 1e-9, 0.3, 2.0, np.pi - 1e-9, np.pi - 1e-5])
def test_pose_error_of_a_rotation_about_x(theta):
    """Goal = Rx(θ) · current: ρ = (θ, 0, 0), the rotation that takes the frame to the goal."""
    start = K.transform_from(K.rotation_z(0.7), [0.1, 0.2, 0.3])
    goal = rx(theta) @ start
    goal[:3, 3] = [0.4, 0.2, 0.0]
    rho, e = K.pose_error(start, goal)
    np.testing.assert_allclose(rho, [theta, 0, 0], atol=1e-9, rtol=0)
    np.testing.assert_allclose(e, [0.3, 0.0, -0.3], atol=1e-15)


def test_rotation_vector_rebuilds_the_rotation(rng):
    rotations = [random_rotation(rng) for _ in range(100)]
    axis = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    for theta in (np.pi, np.pi - 1e-7, 1e-8):
        K_ = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        rotations.append(np.eye(3) + np.sin(theta) * K_ + (1 - np.cos(theta)) * K_ @ K_)
    for R in rotations:
        v = K.rotation_vector(R)
        theta = np.linalg.norm(v)
        assert theta <= np.pi + 1e-12
        h = v / theta if theta > 0 else np.zeros(3)
        H = np.array([[0, -h[2], h[1]], [h[2], 0, -h[0]], [-h[1], h[0], 0]])
        np.testing.assert_allclose(np.eye(3) + np.sin(theta) * H + (1 - np.cos(theta)) * H @ H,
                                   R, atol=1e-9)


def test_one_control_step_of_a_planar_2r():
    """q = (0, π/2), l1 = l2 = 1: the tip at (1, 1); the goal 0.1 m further along x, same
    orientation. With k_l = 2, ν* = [0, 0, 0, 0.2, 0, 0]; the pseudo-inverse solves the
    least-squares problem over the rows wz, vx, vy (worked by hand below)."""
    chain = K.Chain.from_transforms([np.eye(4), K.transform_from(np.eye(3), [1, 0, 0]),
                                     K.transform_from(np.eye(3), [1, 0, 0])], [0, 0, "fixed"])
    q = np.array([0.0, np.pi / 2])
    T = K.transform_wrt_base(chain, q, "e")
    np.testing.assert_allclose(T[:3, 3], [1, 1, 0], atol=1e-15)
    goal = T.copy()
    goal[0, 3] += 0.1
    rho, e = K.pose_error(T, goal)
    nu = K.reference_twist(rho, e, k_a=1.0, k_l=2.0)
    np.testing.assert_allclose(nu, [0, 0, 0, 0.2, 0, 0], atol=1e-15)
    J = K.jacobian(chain, q)
    # by hand: columns [wz; vx; vy] = [1; -1; 1] and [1; -1; 0]; least squares on 6 rows
    np.testing.assert_allclose(J[[2, 3, 4]], [[1, 1], [-1, -1], [1, 0]], atol=1e-15)
    qdot = K.joint_velocities(J, nu)
    # minimise |J q̇ − ν|: normal equations [[3, 2], [2, 2]] q̇ = [-0.2, -0.2] → (0, -0.1)
    np.testing.assert_allclose(qdot, [0.0, -0.1], atol=1e-12)
    damped = K.joint_velocities(J, nu, damping=0.1)
    np.testing.assert_allclose(damped, np.linalg.solve(J.T @ J + 0.01 * np.eye(2), J.T @ nu),
                               atol=1e-12)


@pytest.fixture(scope="module")
def tool_arm():
    """The assignment arm with the course's tool: YPR (0, 0, π/10), origin (0.2, 0, 0) m."""
    return K.with_tool(K.assignment_arm().chain, ypr=[0, 0, np.pi / 10], origin=[0.2, 0, 0])


def test_the_tool_frame(tool_arm, arm):
    T_e = K.transform_wrt_base(arm.chain, arm.q, "7")
    expected = T_e @ K.transform_from(K.rotation_x(np.pi / 10), [0.2, 0, 0])
    np.testing.assert_allclose(K.transform_wrt_base(tool_arm, arm.q, "t"), expected, atol=1e-15)
    assert tool_arm.frame_names[-1] == "t" and tool_arm.dof == 7


def test_the_simulation_reaches_reachable_goals(tool_arm, arm, rng):
    offsets = rng.uniform(-0.4, 0.4, size=(6, 7))
    offsets[:, 5] = rng.uniform(-0.05, 0.05, size=6)
    goals = K.transform_wrt_base(tool_arm, arm.q + offsets, "t")
    q0 = np.tile(arm.q, (6, 1))
    sim = K.simulate(tool_arm, q0, goals, dt=0.01, duration=30, k_a=2.0, k_l=2.0)
    assert sim.converged.all(), sim.steps
    last = sim.steps  # each goal's arrival step
    for i in range(6):
        T = K.transform_wrt_base(tool_arm, sim.q[last[i], i], "t")
        rho, e = K.pose_error(T, goals[i])
        assert np.linalg.norm(e) <= 1e-4 and np.linalg.norm(rho) <= 1e-3
    assert sim.q.shape == (len(sim.t), 6, 7) and not sim.clamped.any()
    assert np.all(np.diff(sim.linear_error[:, 0][: last[0]]) <= 1e-9)  # it only gets closer


def test_the_simulation_reports_clamped_joints(tool_arm, arm):
    goal = K.transform_wrt_base(tool_arm, arm.q + np.array([0.6, 0, 0, 0, 0, 0, 0]), "t")
    lower, upper = np.full(7, -np.inf), np.full(7, np.inf)
    upper[0] = arm.q[0] + 0.2  # joint 1 may not turn far enough
    sim = K.simulate(tool_arm, arm.q, goal, duration=5, limits=[lower, upper])
    assert sim.clamped[0] and not sim.converged
    assert np.all(sim.q[:, 0] <= upper[0] + 1e-15)
    limited = K.simulate(tool_arm, arm.q, goal, duration=2, velocity_limits=np.full(7, 0.05))
    assert np.all(np.abs(limited.qdot) <= 0.05 + 1e-12)


def published_limits(chain: K.Chain) -> tuple[np.ndarray, np.ndarray]:
    """The robot's own limits, read off its links here (every built-in has them)."""
    limits = [chain.links[j - 1].limits for j in chain.moving_links]
    assert all(lim is not None and lim.lower is not None for lim in limits)
    return (np.array([lim.lower for lim in limits]), np.array([lim.upper for lim in limits]))


@pytest.mark.parametrize("name", list(K.ROBOTS))
def test_inverse_kinematics_within_the_robots_real_limits(name):
    """200 goals from q uniform within the robot's published limits (a seeded draw): all
    solved, verified by the forward kinematics at 1e-6 m / 1e-5 rad, no limit violated."""
    chain = K.get_robot(name).chain
    lower, upper = published_limits(chain)
    rng = np.random.default_rng(42)
    goals = K.transform_wrt_base(chain, rng.uniform(lower, upper, (200, chain.dof)), "e")
    result = K.inverse_kinematics(chain, goals, seed=1)
    assert result.success.mean() >= 0.995, result.success.mean()
    assert np.all(result.q >= lower) and np.all(result.q <= upper)  # never outside
    solved = result.q[result.success]
    rho, e = K.pose_error(K.transform_wrt_base(chain, solved, "e"), goals[result.success])
    assert np.linalg.norm(e, axis=-1).max() <= 1e-6  # checked by the forward kinematics
    assert np.linalg.norm(rho, axis=-1).max() <= 1e-5
    assert result.reachable.all()


def test_an_unreachable_goal_is_never_a_success_and_says_why():
    chain = K.get_robot("panda").chain
    far = K.transform_from(np.eye(3), [5.0, 5.0, 5.0])  # 8.7 m away; the Panda spans ~1.2 m
    result = K.inverse_kinematics(chain, far, restarts=5)
    assert not result.success and not result.reachable
    assert "reaches at most" in result.reason
    # the closest pose found: its residual is what the forward kinematics says
    e = K.pose_error(K.transform_wrt_base(chain, result.q, "e"), far)[1]
    assert result.position_error == pytest.approx(np.linalg.norm(e))
    assert result.position_error > 5.0


def test_several_distinct_solutions_each_verified_nearest_to_q0_first():
    robot = K.get_robot("ur5")
    chain = robot.chain
    goal = K.transform_wrt_base(chain, robot.q, "e")
    result = K.inverse_kinematics(chain, goal, q0=robot.q, solutions=4, seed=3)
    assert result.success and result.solutions is not None and len(result.solutions) == 4
    for i, q in enumerate(result.solutions):
        rho, e = K.pose_error(K.transform_wrt_base(chain, q, "e"), goal)
        assert np.linalg.norm(e) <= 1e-6 and np.linalg.norm(rho) <= 1e-5
        for other in result.solutions[:i]:
            assert np.abs(q - other).max() > 1e-3  # distinct
    distances = [np.linalg.norm(q - robot.q) for q in result.solutions]
    assert distances == sorted(distances) and distances[0] < 1e-3  # q0 itself first
    np.testing.assert_array_equal(result.q, result.solutions[0])


def test_the_simulation_keeps_the_published_velocity_limits_by_default():
    robot = K.get_robot("panda")
    goal = K.transform_wrt_base(robot.chain, robot.q + 0.8, "e")
    run = K.simulate(robot.chain, robot.q, goal, duration=1.0, k_a=20, k_l=20)
    franka = np.array([2.1750] * 4 + [2.6100] * 3)  # rad/s, Franka's datasheet
    assert np.all(np.abs(run.qdot) <= franka + 1e-9)
    assert np.isclose(np.max(np.abs(run.qdot) / franka), 1.0)  # it does go as fast as allowed


def test_restarts_are_reproducible_by_seed_however_threaded():
    chain = K.get_robot("panda").chain
    lower, upper = published_limits(chain)
    goals = K.transform_wrt_base(chain, np.random.default_rng(4).uniform(lower, upper, (64, 7)),
                                 "e")
    start = np.full(7, -0.02)  # a poor first start, so that restarts are used
    a = K.inverse_kinematics(chain, goals, q0=start, seed=7)
    b = K.inverse_kinematics(chain, goals, q0=start, seed=7, threads=2)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.iterations, b.iterations)
    assert a.iterations.max() > 50  # some goals did need a restart
    other = K.inverse_kinematics(chain, goals, q0=start, seed=8)
    assert not np.array_equal(other.iterations, a.iterations)  # the seed matters


def test_inverse_kinematics_keeps_the_joint_limits(rng):
    chain = K.get_robot("panda").chain
    lower = np.array([-2.9, -1.76, -2.9, -3.07, -2.9, -0.02, -2.9])
    upper = np.array([2.9, 1.76, 2.9, -0.07, 2.9, 3.75, 2.9])
    Q = rng.uniform(lower, upper, size=(100, 7))
    goals = K.transform_wrt_base(chain, Q, "e")
    result = K.inverse_kinematics(chain, goals, limits=[lower, upper], seed=2)
    assert np.all(result.q >= lower) and np.all(result.q <= upper)
    assert result.success.mean() >= 0.95


def test_position_only_inverse_kinematics_of_a_planar_3r():
    links = [np.eye(4)] + [K.transform_from(np.eye(3), [0.5, 0, 0])] * 3
    chain = K.Chain.from_transforms(links, [0, 0, 0, "fixed"])
    goal = np.eye(4)
    goal[:3, 3] = [0.9, 0.6, 0.0]
    goal[:3, :3] = K.rotation_x(1.0)  # an orientation it cannot have: ignored by the mask
    result = K.inverse_kinematics(chain, goal, mask=[0, 0, 0, 1, 1, 1])
    assert result.success and result.angle_error == 0.0
    np.testing.assert_allclose(K.transform_wrt_base(chain, result.q, "e")[:3, 3], goal[:3, 3],
                               atol=1e-6)


def test_bad_inputs_are_named(arm):
    with pytest.raises(K.ConfigurationError, match="mask") as info:
        K.inverse_kinematics(arm.chain, np.eye(4), mask=[0] * 6)
    assert info.value.location == ("mask",)
    with pytest.raises(K.ConfigurationError, match="goal"):
        K.simulate(arm.chain, arm.q, np.eye(3))
    with pytest.raises(K.ConfigurationError, match="ypr"):
        K.with_tool(arm.chain, ypr=[0, 0])


def test_rotation_from_quaternion(rng):
    """(cos θ/2, sin θ/2 · h) is the rotation by θ about h; it inverts quaternion_from_rotation."""
    theta = 0.7
    np.testing.assert_allclose(K.rotation_from_quaternion(
        [np.cos(theta / 2), np.sin(theta / 2), 0, 0]), K.rotation_x(theta), atol=1e-15)
    for _ in range(20):
        R = random_rotation(rng)
        np.testing.assert_allclose(K.rotation_from_quaternion(K.quaternion_from_rotation(R)), R,
                                   atol=1e-12)
    with pytest.raises(K.InvalidTransformError, match="norm 1"):
        K.rotation_from_quaternion([1, 1, 0, 0])


def test_a_goal_too_far_to_compute_answers_infinite_residuals_not_garbage():
    chain = K.get_robot("panda").chain
    far = K.transform_from(np.eye(3), [1e200, 0.0, 0.0])
    with np.errstate(all="ignore"):
        result = K.inverse_kinematics(chain, far, restarts=2)
    assert not result.success and not result.reachable
    assert result.position_error == np.inf or result.position_error > 1e199
    lower, upper = K.joint_limits(chain)
    assert np.all(result.q >= lower) and np.all(result.q <= upper)


def test_a_diverging_simulation_is_an_argument_error_at_dt():
    """One slide along x, k_l dt = 1000: the error is multiplied by -999 a step (by hand),
    so the joint passes MAX_LENGTH (1e150 m) within 60 steps; with k_l dt = 1 it arrives."""
    slide = K.transform_from(K.rotation_y(np.pi / 2), [0, 0, 0])  # z of frame 1 along x
    chain = K.Chain.from_transforms([slide, np.eye(4)], ["prismatic", "fixed"])
    goal = K.transform_from(K.rotation_y(np.pi / 2), [1.0, 0, 0])
    with pytest.raises(K.ArgumentError, match="diverges at t = ") as caught:
        K.simulate(chain, [0.0], goal, dt=1.0, duration=200, k_l=1000)
    assert caught.value.location == ("dt",)
    assert K.simulate(chain, [0.0], goal, dt=1.0, duration=5, k_l=1.0).converged
