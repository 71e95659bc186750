"""Every validation error: its class, its root, and a message naming the link or field."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import kinematics as K


def chain_with(T, joint="revolute", n_good=2) -> K.Chain:
    links = [K.Link(np.eye(4))] * n_good + [K.Link(T, joint)]
    return K.Chain(links=tuple(links))


def rz(angle: float) -> np.ndarray:
    return K.transform_from(K.rotation_z(angle), [0, 0, 0.1])


@pytest.mark.parametrize(
    ("T", "error", "message"),
    [
        (np.eye(3), K.TransformShapeError, r"link 3: expected shape \(4, 4\), got \(3, 3\)"),
        ([[1, 2], [3]], K.TransformShapeError, "link 3: not a numeric 4x4 matrix"),
        ("abc", K.TransformShapeError, "link 3: not a numeric 4x4 matrix"),
        (np.where(np.eye(4) == 1, np.nan, 0), K.NonFiniteTransformError, "link 3: holds NaN"),
        (np.diag([1, 1, 1, np.inf]), K.NonFiniteTransformError, "link 3: holds NaN or infinity"),
        (np.vstack([np.eye(4)[:3], [0, 0, 1, 1]]), K.BottomRowError,
         r"link 3: last row must be \[0, 0, 0, 1\]"),
        (np.diag([1.0, 2.0, 1.0, 1.0]), K.ImproperRotationError, "link 3: .*not orthonormal"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), K.ImproperRotationError,
         "link 3: rotation block has determinant -1"),
    ],
)
def test_bad_transforms(T, error, message):
    with pytest.raises(error, match=message) as info:
        chain_with(T)
    assert isinstance(info.value, K.InvalidTransformError)
    assert isinstance(info.value, K.KinematicsError)
    assert isinstance(info.value, ValueError)
    assert info.value.link == 3


def test_rotation_tolerance_is_1e_6():
    T = rz(0.3)
    T[0, 0] += 5e-7
    chain_with(T)  # accepted
    T[0, 0] += 5e-6
    with pytest.raises(K.ImproperRotationError, match="tolerance 1e-06"):
        chain_with(T)


@pytest.mark.parametrize("joint", ["hinge", 2, -1, True, 0.5, None])
def test_unknown_joint_type(joint):
    with pytest.raises(K.JointTypeError, match="link 3: unknown joint type"):
        chain_with(np.eye(4), joint)


@pytest.mark.parametrize(("value", "expected"), [
    (0, K.JointType.REVOLUTE), (1, K.JointType.PRISMATIC), (np.int64(1), K.JointType.PRISMATIC),
    ("Revolute", K.JointType.REVOLUTE), ("rotational", K.JointType.REVOLUTE),
    ("prismatic", K.JointType.PRISMATIC), ("fixed", K.JointType.FIXED),
])
def test_joint_type_spellings(value, expected):
    assert K.JointType.parse(value) is expected


def test_duplicate_frame_names():
    links = (K.Link(np.eye(4), name="a"), K.Link(np.eye(4), name="a"))
    with pytest.raises(K.FrameNameError, match="'a' is used by frame 1 and frame 2"):
        K.Chain(links=links)


def test_name_clashing_with_a_default():
    links = (K.Link(np.eye(4)), K.Link(np.eye(4), name="1"))
    with pytest.raises(K.FrameNameError, match="'1' is used by frame 1 and frame 2"):
        K.Chain(links=links)


@pytest.mark.parametrize("name", ["", "   ", 3])
def test_bad_frame_name(name):
    with pytest.raises(K.FrameNameError, match="link 1: frame name must be a non-empty string"):
        K.Chain(links=(K.Link(np.eye(4), name=name),))


def test_empty_chain():
    with pytest.raises(K.EmptyChainError, match="at least one link"):
        K.Chain(links=())


def test_mismatched_course_lists():
    with pytest.raises(K.JointTypeError, match="2 transforms but 3 joint types"):
        K.Chain.from_transforms([np.eye(4)] * 2, [0, 0, 1])


@pytest.mark.parametrize("q", [np.zeros(6), np.zeros(8), np.zeros((2, 6)), np.zeros((2, 2, 7)),
                               np.zeros((0, 7)), 0.5, [[1, 2], [3]]])
def test_q_of_the_wrong_shape(arm, q):
    with pytest.raises(K.JointCountError, match=r"7 joint values|shape .*7") as info:
        K.jacobian(arm.chain, q)
    assert info.value.expected == 7


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_q(arm, bad):
    q = arm.q.copy()
    q[3] = bad
    with pytest.raises(K.NonFiniteConfigurationError, match=r"q: NaN or infinity at index \[3\]"):
        K.base_transforms(arm.chain, q)
    Q = np.stack([arm.q] * 100)
    Q[42, 5] = bad
    with pytest.raises(K.NonFiniteConfigurationError, match=r"index \[42, 5\]"):
        K.base_transforms(arm.chain, Q)


def test_huge_but_finite_angles_are_accepted(arm):
    q = np.full(7, 1e308)
    q[5] = 0.1  # the prismatic joint: see test_lengths_that_would_overflow_are_refused
    assert np.isfinite(K.base_transforms(arm.chain, q)).all()


@pytest.mark.parametrize("frame", ["x", "8", 8, -1, True, 2.0])
def test_unknown_frame_lists_the_valid_names(arm, frame):
    with pytest.raises(K.UnknownFrameError, match="valid frames are: b, 1, 2, 3, 4, 5, 6, 7, e"):
        K.transform(arm.chain, arm.q, frame, wrt="b")


def test_unknown_robot_lists_the_built_in_ones():
    with pytest.raises(K.UnknownRobotError,
                       match="built-in robots are: assignment2, panda, puma560"):
        K.get_robot("puma")


def test_a_robot_default_q_is_checked_when_the_robot_is_made(arm):
    # the service answers a robot's default q as it is: the robot must not hold a bad one
    with pytest.raises(K.JointCountError):
        K.Robot("short", arm.chain, np.zeros(6), "", "")
    with pytest.raises(K.NonFiniteConfigurationError):
        K.Robot("nan", arm.chain, np.array([0, 0, 0, np.nan, 0, 0, 0.0]), "", "")
    robot = K.Robot("lists", arm.chain, [0.1] * 7, "", "")  # type: ignore[arg-type]
    assert robot.q.dtype == np.float64 and not robot.q.flags.writeable
    np.testing.assert_array_equal(robot.q, np.full(7, 0.1))


def test_chain_is_immutable(arm):
    with pytest.raises(ValueError, match="read-only"):
        arm.chain.links[0].transform[0, 0] = 2.0
    with pytest.raises(AttributeError):
        arm.chain.name = "other"  # type: ignore[misc]


def test_lengths_that_would_overflow_are_refused(arm):
    """|p| ≤ Σ|r_j| + Σ|q_j|: bounding both by 1e150 m keeps every result finite."""
    huge = K.transform_from(np.eye(3), [1e200, 0, 0])
    with pytest.raises(K.TranslationRangeError, match=r"link 3: translation of 1e\+200 m"):
        chain_with(huge)
    big = K.transform_from(np.eye(3), [9e149, 0, 0])
    with pytest.raises(K.ChainError, match=r"add up to 1.8e\+150 m"):
        K.Chain(links=(K.Link(big), K.Link(big)))
    q = arm.q.copy()
    q[5] = 1e200
    with pytest.raises(K.ConfigurationError, match=r"prismatic displacement is beyond 1e\+150"):
        K.jacobian(arm.chain, q)
    q[5], q[0] = 0.1, 1e200  # a huge angle is still a finite rotation
    assert np.isfinite(K.jacobian(arm.chain, q)).all()


_VALUES = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(
    [0.0, -0.0, 1e150, -1e150, 1.0000000000000002e150, 2e149, 1e308, -1e308, 0.3]),
    st.integers(-10**6, 10**6))


@given(st.lists(_VALUES, min_size=7, max_size=7))
@settings(max_examples=300, deadline=None)
def test_a_list_q_is_accepted_by_the_rule(values):
    """q as a list (as parsed from JSON): accepted exactly when every value is finite and the
    prismatic one (joint 6) is within 1e150 m, the rule written out here; the values come
    back as float64, unchanged."""
    arm = K.assignment_arm()
    finite = all(math.isfinite(v) for v in values)
    if finite and abs(values[5]) <= 1e150:
        q = K.check_chain_configuration(arm.chain, values)
        assert q.dtype == np.float64 and not q.flags.writeable
        assert q.tolist() == [float(v) for v in values]
    else:
        with pytest.raises(K.ConfigurationError):
            K.check_chain_configuration(arm.chain, values)


def test_an_integer_beyond_float64_is_refused_as_not_finite(arm):
    """JSON may hold an integer of 400 digits: it has no float64, and q refuses it by name
    (it raised OverflowError)."""
    with pytest.raises(K.NonFiniteConfigurationError, match="beyond float64's range"):
        K.check_chain_configuration(arm.chain, [10**400] + [0] * 6)
    with pytest.raises(K.NonFiniteConfigurationError, match="beyond float64's range"):
        K.jacobian(arm.chain, [[0] * 7, [10**400] + [0] * 6])


def polar_by_newton(M: np.ndarray) -> np.ndarray:
    """The orthogonal polar factor of a nonsingular M by Newton's iteration X ← (X + X⁻ᵀ)/2
    (Higham): no SVD, an independent reference for :func:`K.nearest_rotation`."""
    X = np.array(M, dtype=float)
    for _ in range(100):
        X = (X + np.linalg.inv(X).T) / 2
    return X


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    return K.rotation_from_quaternion(q / np.linalg.norm(q))


def test_the_nearest_rotation_is_the_polar_factor_and_nearer_than_any_other(rng):
    for _ in range(50):
        R0 = random_rotation(rng)
        M = R0 + rng.normal(scale=1e-3, size=(3, 3))
        R, moved = K.nearest_rotation(M)
        np.testing.assert_allclose(R, polar_by_newton(M), atol=1e-12)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
        assert moved == pytest.approx(np.linalg.norm(M - R), abs=1e-15)
        for other in (R0, R0 @ K.rotation_z(1e-4), K.rotation_x(1e-4) @ R):
            assert moved <= np.linalg.norm(M - other) + 1e-15
    R, moved = K.nearest_rotation(np.diag([1.0, 1.0, -1.0]))  # a reflection: det +1 still
    assert np.linalg.det(R) == pytest.approx(1.0) and moved == pytest.approx(2.0)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(
    lambda q: sum(v * v for v in q) > 1e-3),
    st.lists(st.floats(-10, 10), min_size=3, max_size=3))
def test_any_pose_printed_at_4_decimals_is_taken_as_its_nearest_rotation(quaternion, origin):
    """MATLAB's format short: 4 decimals, each entry within 5e-5, the block within 1.5e-4 of
    the true rotation (Frobenius) and so of the nearest one."""
    R0 = K.rotation_from_quaternion(np.array(quaternion) / np.linalg.norm(quaternion))
    printed = np.round(K.transform_from(R0, origin), 4)
    T, moved = K.check_printed_transform(printed)
    assert moved <= 1.5e-4 < K.PRINTED_ROTATION_TOLERANCE
    if moved == 0.0:  # a rotation to ROTATION_TOLERANCE as printed: taken as it is
        np.testing.assert_array_equal(T, printed)
    else:
        np.testing.assert_allclose(T[:3, :3], polar_by_newton(printed[:3, :3]), atol=1e-12)
    np.testing.assert_array_equal(T[:3, 3], printed[:3, 3])
    assert np.linalg.norm(T[:3, :3] - R0) <= 3e-4  # both within 1.5e-4 of the printed block


def test_a_printed_transform_that_is_a_rotation_is_taken_as_it_is():
    T = K.transform_from(K.rotation_z(0.3), [1, 2, 3])
    T[0, 0] += 5e-7  # within ROTATION_TOLERANCE
    checked, moved = K.check_printed_transform(T)
    assert moved == 0.0
    np.testing.assert_array_equal(checked, T)


@pytest.mark.parametrize(("R", "words"), [
    (np.diag([1.0, 1.01, 1.0]), "rotation block is 0.01 from the nearest rotation"),
    (K.rotation_z(0.3) + 0.001, "beyond the 0.001 that printed decimals explain"),
    (np.diag([1.0, 1.0, -1.0]), "its determinant is not positive: not a rotation"),
    (np.zeros((3, 3)), "its determinant is not positive"),
])
def test_a_printed_transform_beyond_printings_rounding_is_refused(R, words):
    with pytest.raises(K.ImproperRotationError, match=words):
        K.check_printed_transform(K.transform_from(R, [0, 0, 0]))


@pytest.mark.parametrize(("T", "error"), [
    (np.eye(3), K.TransformShapeError),
    (np.diag([1, 1, 1, np.nan]), K.NonFiniteTransformError),
    (np.vstack([np.eye(4)[:3], [0, 0, 1e-3, 1]]), K.BottomRowError),
])
def test_a_printed_transform_is_checked_as_any_transform(T, error):
    with pytest.raises(error):
        K.check_printed_transform(T)


def test_printed_transforms_at_once_are_each_judged_as_alone(rng):
    """The vectorised batch gives what each transform gives alone, and refuses the first at
    fault with its own error, located at its index."""
    printed = [np.round(K.transform_from(random_rotation(rng), rng.uniform(-1, 1, 3)), 4)
               for _ in range(20)] + [np.eye(4)]
    stack, moved = K.check_printed_transforms(printed)
    for T, change, one in zip(stack, moved, printed, strict=True):
        alone, alone_change = K.check_printed_transform(one)
        np.testing.assert_allclose(T, alone, atol=1e-14)
        assert change == pytest.approx(alone_change, abs=1e-14)
    assert moved[-1] == 0.0 and moved[:-1].max() > 0
    for index, bad, error in [
        (3, K.transform_from(np.diag([1.0, 1.01, 1.0]), [0, 0, 0]), K.ImproperRotationError),
        (5, np.diag([1.0, 1.0, -1.0, 1.0]), K.ImproperRotationError),
        (7, np.vstack([np.eye(4)[:3], [0, 0, 0.5, 1]]), K.BottomRowError),
        (9, np.where(np.eye(4) == 1, np.nan, 0), K.NonFiniteTransformError),
        (11, K.transform_from(np.eye(3), [1e150, 1e150, 0]), K.TranslationRangeError),
    ]:
        batch = [*printed[:index], bad, *printed[index:], bad]  # the first one is named
        with pytest.raises(error) as info:
            K.check_printed_transforms(batch)
        assert info.value.location == (index,)
        with pytest.raises(error) as alone:
            K.check_printed_transform(bad)
        assert str(alone.value) == str(info.value)
