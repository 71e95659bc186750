"""Differential kinematics against independent values: finite differences of the forward
kinematics, hand-derived planar cases, the Robotics Toolbox's published Puma 560 figures,
Pinocchio's Jacobian time variation, and the quaternion kinematic equation."""

from __future__ import annotations

import os

import numpy as np
import pytest

import kinematics as K
from kinematics import jacobians as D

from ..conftest import random_chain, random_q

H = 1e-6


def pose(chain, q, frame, point=None):
    T = np.array(K.transform_wrt_base(chain, q, frame))
    if point is not None:
        T[:3, 3] += T[:3, :3] @ point
    return T


def fd_twist(chain, q, qdot, frame, point=None):
    """The twist from finite differences of the pose along q̇: v from the origin (or point),
    ω from Ṙ Rᵀ."""
    T, Tp, Tm = (pose(chain, q + s * H * qdot, frame, point) for s in (0, 1, -1))
    dT = (Tp - Tm) / (2 * H)
    W = dT[:3, :3] @ T[:3, :3].T
    return np.concatenate([[W[2, 1], W[0, 2], W[1, 0]], dT[:3, 3]])


def planar_2r(l1=0.7, l2=0.4):
    return K.Chain.from_transforms(
        [np.eye(4), K.transform_from(np.eye(3), [l1, 0, 0]),
         K.transform_from(np.eye(3), [l2, 0, 0])], [0, 0, "fixed"])


def test_twist_against_finite_differences(rng, arm):
    cases = [(arm.chain, arm.q)] + [(c, random_q(rng, c)) for c in
                                    (random_chain(rng) for _ in range(100)) if c.dof]
    for chain, q in cases:
        qdot = rng.normal(size=chain.dof)
        point = rng.uniform(-0.3, 0.3, size=3)
        frame = int(rng.integers(0, chain.n_links + 1))
        np.testing.assert_allclose(K.twist(chain, q, qdot, frame), fd_twist(chain, q, qdot,
                                   frame), atol=1e-6, rtol=0)
        np.testing.assert_allclose(K.twist(chain, q, qdot, frame, point),
                                   fd_twist(chain, q, qdot, frame, point), atol=1e-6, rtol=0)


def test_twist_on_the_frame_axes_and_in_degrees(arm):
    qdot = np.array([0.1, -0.2, 0.3, 0.1, 0.5, 0.05, -0.4])
    R = K.transform_wrt_base(arm.chain, arm.q, "e")[:3, :3]
    base = K.twist(arm.chain, arm.q, qdot)
    local = K.twist(arm.chain, arm.q, qdot, reference="frame", rows="linear_first")
    np.testing.assert_allclose(local, np.concatenate([R.T @ base[3:], R.T @ base[:3]]),
                               atol=1e-12)
    revolute = [c for c in range(7) if c != 5]
    q_deg, qdot_deg = arm.q.copy(), qdot.copy()
    q_deg[revolute] = np.degrees(q_deg[revolute])
    qdot_deg[revolute] = np.degrees(qdot_deg[revolute])
    np.testing.assert_allclose(K.twist(arm.chain, q_deg, qdot_deg, degrees=True), base,
                               atol=1e-12)


def test_point_jacobian_moves_the_point(rng, arm):
    point = np.array([0.2, 0.0, 0.0])
    Jp = K.point_jacobian(arm.chain, arm.q, "e", point)
    for _ in range(5):
        qdot = rng.normal(size=7)
        np.testing.assert_allclose(Jp @ qdot, fd_twist(arm.chain, arm.q, qdot, "e", point),
                                   atol=1e-6)


def test_batches_equal_one_at_a_time(rng):
    chain = random_chain(rng, 12)
    Q, Qd = random_q(rng, chain, 9), rng.normal(size=(9, chain.dof))
    batch_twist = K.twist(chain, Q, Qd, 8, [0.1, 0, 0.2])
    batch_Jd, batch_drift = K.jacobian_derivative(chain, Q, Qd, 8)
    batch_Ja, _ = K.analytic_jacobian(chain, Q, 8, "quaternion")
    for i in range(9):
        np.testing.assert_allclose(batch_twist[i], K.twist(chain, Q[i], Qd[i], 8, [0.1, 0, 0.2]),
                                   atol=1e-12, rtol=0)
        Jd, drift = K.jacobian_derivative(chain, Q[i], Qd[i], 8)
        np.testing.assert_allclose(batch_Jd[i], Jd, atol=1e-12, rtol=0)
        np.testing.assert_allclose(batch_drift[i], drift, atol=1e-12, rtol=0)
        np.testing.assert_allclose(batch_Ja[i], K.analytic_jacobian(chain, Q[i], 8,
                                   "quaternion")[0], atol=1e-12, rtol=0)


@pytest.mark.parametrize("reference", ["base", "frame"])
def test_jacobian_derivative_against_finite_differences(rng, arm, reference):
    cases = [(arm.chain, arm.q)] + [(c, random_q(rng, c)) for c in
                                    (random_chain(rng) for _ in range(40)) if c.dof]
    for chain, q in cases:
        qdot = rng.normal(size=chain.dof)
        frame = int(rng.integers(1, chain.n_links + 1))
        point = rng.uniform(-0.3, 0.3, size=3)
        for offset in (None, point):
            Jd, drift = K.jacobian_derivative(chain, q, qdot, frame, offset, reference=reference)
            J = [K.point_jacobian(chain, q + s * H * qdot, frame, offset, reference=reference)
                 for s in (1, -1)]
            np.testing.assert_allclose(Jd, (J[0] - J[1]) / (2 * H), atol=1e-6, rtol=0)
            np.testing.assert_allclose(drift, Jd @ qdot, atol=1e-12)


if os.environ.get("CI") == "true":
    import pinocchio as pin
else:
    pin = pytest.importorskip("pinocchio")


def test_jacobian_derivative_against_pinocchio_on_random_chains(rng):
    for _ in range(30):
        chain = random_chain(rng)
        if chain.dof:
            check_derivative_against_pinocchio(rng, chain)


@pytest.mark.parametrize("name", list(K.ROBOTS))
def test_jacobian_derivative_against_pinocchio(rng, name):
    check_derivative_against_pinocchio(rng, K.get_robot(name).chain)


def check_derivative_against_pinocchio(rng, chain):
    """Pinocchio's frame Jacobian time variation (LOCAL_WORLD_ALIGNED, linear rows first)."""
    model = pin.buildModelFromXML(K.chain_to_urdf(chain))
    data = model.createData()
    tip = model.getFrameId(chain.frame_names[-1])
    for _ in range(4):
        q = rng.uniform(-np.pi, np.pi, size=chain.dof)
        qdot = rng.normal(size=chain.dof)
        q_pin = pin.integrate(model, pin.neutral(model), q)
        pin.computeJointJacobiansTimeVariation(model, data, q_pin, qdot)
        pin.updateFramePlacements(model, data)
        Jd_pin = np.asarray(pin.getFrameJacobianTimeVariation(
            model, data, tip, pin.LOCAL_WORLD_ALIGNED)).reshape(6, model.nv)  # 6 x 1 comes as (6,)
        Jd, _ = K.jacobian_derivative(chain, q, qdot, rows="linear_first")
        np.testing.assert_allclose(Jd, Jd_pin, atol=1e-10, rtol=0)


def test_batch_analysis_equals_one_at_a_time(rng, arm):
    Q = rng.uniform(-np.pi, np.pi, size=(4, 7))
    for one, q in zip(K.analyze(arm.chain, Q), Q, strict=True):
        alone = K.analyze(arm.chain, q)
        np.testing.assert_allclose(one.singular_values, alone.singular_values, atol=1e-12)
        assert one.rank == alone.rank and one.coincident == alone.coincident


def test_manipulability_of_a_planar_2r():
    """w = l1 l2 |sin q2| for the planar position rows (Yoshikawa's own example)."""
    chain, l1, l2 = planar_2r(), 0.7, 0.4
    for q2 in (0.3, 1.2, -2.0, np.pi / 2):
        result = K.analyze(chain, [0.4, q2], rows=["vx", "vy"])
        assert result.manipulability["all"] == pytest.approx(l1 * l2 * abs(np.sin(q2)))
        assert result.rank == 2 and not result.singular
    stretched = K.analyze(chain, [0.4, 0.0], rows=["vx", "vy"])
    assert stretched.rank == 1 and stretched.singular
    assert stretched.manipulability["all"] == pytest.approx(0.0, abs=1e-15)
    # the lost direction is along the stretched arm: (cos q1, sin q1)
    np.testing.assert_allclose(np.abs(stretched.lost_directions[0]), [np.cos(0.4), np.sin(0.4)],
                               atol=1e-12)
    assert stretched.condition_number == float("inf")


def test_puma560_against_the_robotics_toolbox():
    """The Robotics Toolbox's test values for its DH Puma 560 at qn (4 decimals)."""
    robot = K.get_robot("puma560")
    result = K.analyze(robot.chain, robot.q)
    assert result.manipulability["all"] == pytest.approx(0.0786, abs=1e-4)
    assert result.manipulability["trans"] == pytest.approx(0.111181, abs=1e-4)
    assert result.manipulability["rot"] == pytest.approx(2.44949, abs=1e-4)


def test_the_assignment_arm_at_zero_has_rank_4(arm):
    result = K.analyze(arm.chain, np.zeros(7))
    assert result.rank == 4 and result.singular and len(result.lost_directions) == 2
    J = K.jacobian(arm.chain, np.zeros(7))
    for direction in result.lost_directions:  # no joint speed produces it
        np.testing.assert_allclose(direction @ J, 0.0, atol=1e-12)
    # singular values are ≥ 0, and a zero one is +0.0 (LAPACK gave -0.0: JSON said "-0.0")
    assert not np.signbit(result.singular_values).any(), result.singular_values


def test_coincident_and_parallel_joints(arm, rng):
    """Joints 5 and 7 of the assignment arm turn about one line (joint 6 slides along it):
    their columns are equal at every q. A planar arm's axes are all parallel; a random
    chain's are not."""
    for q in (arm.q, rng.uniform(-np.pi, np.pi, size=7)):
        result = K.analyze(arm.chain, q)
        assert ("5", "7") in result.coincident
        assert any({"5", "7"} <= set(group) for group in result.parallel)
        J = K.jacobian(arm.chain, q)
        np.testing.assert_allclose(J[:, 4], J[:, 6], atol=1e-12)
    planar = K.analyze(planar_2r(), [0.4, 1.0])
    assert planar.parallel == (("1", "2"),) and planar.coincident == ()
    chain = K.Chain.from_transforms([K.transform_from(K.rotation_x(0.5), [0, 0, 0.1])] * 3,
                                    [0, 0, 0])
    crooked = K.analyze(chain, [0.1, 0.2, 0.3])
    assert crooked.parallel == () and crooked.coincident == ()


@pytest.mark.parametrize("representation", ["zyx", "rpy", "quaternion"])
def test_analytic_jacobians_against_finite_differences(rng, arm, representation):
    def angles(q):
        R = pose(arm.chain, q, "e")[:3, :3]
        if representation == "quaternion":
            return K.quaternion_from_rotation(R)
        yaw, pitch, roll = K.ypr_from_rotation(R)
        return np.array([yaw, pitch, roll] if representation == "zyx" else [roll, pitch, yaw])

    for _ in range(5):
        q = rng.uniform(-1, 1, size=7)
        Ja, labels = K.analytic_jacobian(arm.chain, q, "e", representation)
        assert labels[-3:] == ("vx", "vy", "vz") and len(labels) == Ja.shape[0]
        for j in range(7):
            dq = np.zeros(7)
            dq[j] = H
            rate = (angles(q + dq) - angles(q - dq)) / (2 * H)
            np.testing.assert_allclose(Ja[:-3, j], rate, atol=1e-6)
            np.testing.assert_allclose(Ja[-3:, j], K.jacobian(arm.chain, q)[3:, j], atol=1e-12)


def test_quaternion_rates_follow_the_kinematic_equation(rng, arm):
    """q̇uat = ½ Ω(ω) quat, with Ω(ω) the matrix of [0; ω] ⊗ ·."""
    q, qdot = rng.uniform(-1, 1, size=7), rng.normal(size=7)
    Ja, _ = K.analytic_jacobian(arm.chain, q, representation="quaternion")
    w, x, y, z = K.quaternion_from_rotation(pose(arm.chain, q, "e")[:3, :3])
    wx, wy, wz = K.twist(arm.chain, q, qdot)[:3]
    omega = np.array([[0, -wx, -wy, -wz], [wx, 0, -wz, wy], [wy, wz, 0, -wx],
                      [wz, -wy, wx, 0]])  # [0; ω] ⊗ quat, ω on the base axes
    np.testing.assert_allclose(Ja[:4] @ qdot, 0.5 * omega @ [w, x, y, z], atol=1e-12)


def test_the_zyx_singularity_is_an_error(arm):
    chain = K.Chain.from_transforms([K.transform_from(K.rotation_y(np.pi / 2), [0, 0, 0.1])],
                                    [0])
    for representation in ("zyx", "rpy"):
        with pytest.raises(D.RepresentationSingularityError, match="pitch = ±π/2"):
            K.analytic_jacobian(chain, [0.0], representation=representation)
    Ja, _ = K.analytic_jacobian(chain, [0.0], representation="quaternion")
    assert np.isfinite(Ja).all()


def test_bad_inputs_are_named(arm):
    with pytest.raises(K.ConfigurationError, match="qdot") as info:
        K.twist(arm.chain, arm.q, [0.0] * 6)
    assert info.value.location == ("qdot",)
    with pytest.raises(K.ConfigurationError, match="qdot"):
        K.twist(arm.chain, arm.q, [0.0] * 6 + [float("nan")])
    with pytest.raises(K.ConfigurationError, match="does not match"):
        K.twist(arm.chain, arm.q, [[0.0] * 7] * 2)
    with pytest.raises(K.ConfigurationError, match="point") as info:
        K.twist(arm.chain, arm.q, [0.0] * 7, point=[0, 0])
    assert info.value.location == ("point",)
    with pytest.raises(K.ConfigurationError, match="rows"):
        K.analyze(arm.chain, arm.q, rows=["vx", "speed"])


def test_rates_are_bounded_and_located_like_displacements():
    """q̇ beyond MAX_RATE (1e50) could make J̇ q̇ infinite: a ConfigurationError at its entry,
    for a revolute joint too (q's bound is on displacements only); shapes as for q."""
    chain, q = K.get_robot("panda").chain, np.zeros(7)
    for qdot, where in (([0, 0, 1e160, 0, 0, 0, 0], ("qdot", 2)),
                        ([[0.0] * 7, [0, 0, 0, 0, 0, 0, -1e51]], ("qdot", 1, 6)),
                        ([0.0] * 6, ("qdot",)), ([0, 0, 0, float("nan"), 0, 0, 0], ("qdot",))):
        q_of = np.zeros(np.shape(qdot)) if np.ndim(qdot) == 2 else q
        for call in (K.twist, K.jacobian_derivative):
            with pytest.raises(K.ConfigurationError, match=r"^qdot: ") as caught:
                call(chain, q_of, qdot)
            assert caught.value.location == where
    rates = np.full(7, 1e50)
    assert np.isfinite(K.jacobian_derivative(chain, q, rates)[1]).all()
    assert not K.check_joint_rates(chain, rates).flags.writeable and rates.flags.writeable
