"""DH tables: each row against the textbook's closed-form matrix, and built-in robots against
published or hand-derived poses."""

from __future__ import annotations

import numpy as np
import pytest

import kinematics as K


def standard_matrix(a, alpha, d, theta):
    """Spong et al. (2006) eq. 3.10: A_i = Rz(θ) Tz(d) Tx(a) Rx(α), multiplied out."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0, sa, ca, d],
                     [0, 0, 0, 1]])


def modified_matrix(a, alpha, d, theta):
    """Craig (2005) eq. 3.6: Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i) Tz(d_i), multiplied out."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st, 0, a],
                     [st * ca, ct * ca, -sa, -sa * d],
                     [st * sa, ct * sa, ca, ca * d],
                     [0, 0, 0, 1]])


def random_table(rng, n):
    rows = []
    for _ in range(n):
        rows.append({"a": rng.uniform(-0.5, 0.5), "alpha": rng.uniform(-np.pi, np.pi),
                     "d": rng.uniform(-0.5, 0.5), "theta": rng.uniform(-np.pi, np.pi),
                     "joint": "prismatic" if rng.random() < 0.3 else "revolute"})
    return rows


@pytest.mark.parametrize(("convention", "closed_form"), [("standard", standard_matrix),
                                                         ("modified", modified_matrix)])
def test_dh_chains_match_the_closed_form(rng, convention, closed_form):
    for _ in range(40):
        rows = random_table(rng, int(rng.integers(1, 9)))
        chain = K.chain_from_dh(rows, convention)
        q = rng.uniform(-np.pi, np.pi, size=len(rows))
        poses = K.forward_kinematics(chain, q)
        T = np.eye(4)
        for i, (row, qi) in enumerate(zip(rows, q, strict=True), start=1):
            theta = row["theta"] + (qi if row["joint"] == "revolute" else 0)
            d = row["d"] + (qi if row["joint"] == "prismatic" else 0)
            T = T @ closed_form(row["a"], row["alpha"], d, theta)
            np.testing.assert_allclose(poses.pose(str(i)), T, atol=1e-12)  # frame i, textbook
            np.testing.assert_allclose(K.dh_transform(K.DHRow.from_mapping(row, i), convention,
                                                      qi),
                                       closed_form(row["a"], row["alpha"], d, theta), atol=1e-12)
        assert chain.frame_names[0] == "0" and chain.dof == len(rows)


def test_puma560_at_zero_matches_the_robotics_toolbox():
    """Corke, Robotics, Vision and Control: p560.fkine(qz) = [1 0 0 0.4521; 0 1 0 -0.1500;
    0 0 1 0.4318] (a2 + a3, -d3, d4)."""
    robot = K.get_robot("puma560")
    T = K.transform_wrt_base(robot.chain, np.zeros(6), "e")
    np.testing.assert_allclose(T, [[1, 0, 0, 0.4521], [0, 1, 0, -0.15005], [0, 0, 1, 0.4318],
                                   [0, 0, 0, 1]], atol=1e-12)


def test_ur5_at_zero():
    """By hand from UR's table: p = (a2 + a3, -(d4 + d6), d1 - d5), R = Rx(π/2)."""
    T = K.transform_wrt_base(K.get_robot("ur5").chain, np.zeros(6), "e")
    np.testing.assert_allclose(T[:3, 3], [-0.425 - 0.39225, -(0.10915 + 0.0823),
                                          0.089159 - 0.09465], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], K.rotation_x(np.pi / 2), atol=1e-12)


def test_panda_flange_at_zero():
    """Franka's documented flange pose at q = 0: (0.088, 0, 0.926) m, z pointing down."""
    T = K.transform_wrt_base(K.get_robot("panda").chain, np.zeros(7), "t")
    np.testing.assert_allclose(T[:3, 3], [0.088, 0, 0.926], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], np.diag([1, -1, -1]), atol=1e-12)


def test_stanford_arm_matches_spongs_closed_form(rng):
    """Spong, Hutchinson & Vidyasagar (2006), eq. 3.17-3.19: the Stanford arm's origin."""
    chain = K.get_robot("stanford").chain
    d2, d6 = 0.154, 0.263
    for q in rng.uniform(-np.pi, np.pi, size=(20, 6)):
        q[2] = abs(q[2]) / 3
        c1, s1, c2, s2 = np.cos(q[0]), np.sin(q[0]), np.cos(q[1]), np.sin(q[1])
        c4, s4, c5, s5 = np.cos(q[3]), np.sin(q[3]), np.cos(q[4]), np.sin(q[4])
        d3 = q[2]
        expected = [
            c1 * s2 * d3 - s1 * d2 + d6 * (c1 * c2 * c4 * s5 + c1 * c5 * s2 - s1 * s4 * s5),
            s1 * s2 * d3 + c1 * d2 + d6 * (c1 * s4 * s5 + c2 * c4 * s1 * s5 + c5 * s1 * s2),
            c2 * d3 + d6 * (c2 * c5 - c4 * s2 * s5),
        ]
        np.testing.assert_allclose(K.transform_wrt_base(chain, q, "e")[:3, 3], expected,
                                   atol=1e-12)


def test_built_in_robots_jacobians_match_finite_differences():
    from .finite_differences import numerical_jacobian
    for name in K.ROBOTS:
        robot = K.get_robot(name)
        np.testing.assert_allclose(K.jacobian(robot.chain, robot.q),
                                   numerical_jacobian(robot.chain, robot.q,
                                                      robot.chain.n_links), atol=1e-6)


@pytest.mark.parametrize(("rows", "message"), [
    ([{"a": 0, "alpha": 0, "d": 0}], "DH row 1: missing theta"),
    ([{"a": 0, "alpha": 0, "theta": 0}], "DH row 1: missing d"),
    ([{"a": 0, "alpha": 0, "d": 0, "theta": 0}, {"alpha": 0}], "DH row 2: missing a, d, theta"),
    ([{"a": "x", "alpha": 0, "d": 0, "theta": 0}], "DH row 1: a must be a finite number"),
    ([{"a": float("nan"), "alpha": 0, "d": 0, "theta": 0}], "a must be a finite number"),
    ([[0, 0, 0, 0]], "DH row 1: expected an object"),
    ([], "at least one row"),
])
def test_malformed_tables(rows, message):
    with pytest.raises(K.DHFormatError, match=message):
        K.chain_from_dh(rows)


def test_bad_joint_and_convention():
    row = {"a": 0, "alpha": 0, "d": 0, "theta": 0}
    with pytest.raises(K.JointTypeError, match="DH row 1: unknown joint type 'ball'"):
        K.chain_from_dh([{**row, "joint": "ball"}])
    with pytest.raises(K.JointTypeError, match="revolute or prismatic"):
        K.chain_from_dh([{**row, "joint": "fixed"}])
    with pytest.raises(K.DHFormatError, match="unknown DH convention 'craig'"):
        K.chain_from_dh([row], "craig")


def test_dh_text_rows_read_as_the_page_writes_them():
    text = ("# a alpha d theta joint\n"
            "0, 1.5708, 0.3, 0, revolute\n"
            "\n"
            "0.4 0 0 0 P   # elbow\r\n"
            "1e-1 .5 -2. +3 1\n"
            "0\t0\t0\t0\t0\n")
    assert K.parse_dh_text(text) == [
        {"a": 0.0, "alpha": 1.5708, "d": 0.3, "theta": 0.0, "joint": "revolute"},
        {"a": 0.4, "alpha": 0.0, "d": 0.0, "theta": 0.0, "joint": "prismatic"},
        {"a": 0.1, "alpha": 0.5, "d": -2.0, "theta": 3.0, "joint": 1},
        {"a": 0.0, "alpha": 0.0, "d": 0.0, "theta": 0.0, "joint": 0}]
    chain = K.chain_from_dh(K.parse_dh_text("0.7 0 0 0 r\n0.4 0 0 0 r"))
    t1, t2 = 0.3, -0.9  # the planar 2R arm, by hand
    np.testing.assert_allclose(K.transform_wrt_base(chain, [t1, t2], "2")[:2, 3],
                               [0.7 * np.cos(t1) + 0.4 * np.cos(t1 + t2),
                                0.7 * np.sin(t1) + 0.4 * np.sin(t1 + t2)], atol=1e-12)


@pytest.mark.parametrize(("text", "message"), [
    ("0 0 0 0 r\n0 0 0 r", r'line 2: DH row \'0 0 0 r\': expected "a alpha d theta joint"'),
    ("0 0 0 0 r 1", "line 1: DH row '0 0 0 0 r 1'"),
    ("0 0 x 0 r", "line 1: DH row '0 0 x 0 r'"),
    ("0 0 1e999 0 r", "four finite numbers"),
    ("0 0 inf 0 r", "four finite numbers"),
    ("0 0 1_0 0 r", "four finite numbers"),
    ("\n\n0 0 0 0 fixed", r"line 3: unknown joint type .fixed.; expected r\(evolute\), "
                          r"p\(rismatic\), 0 or 1"),
])
def test_dh_text_that_is_not_a_table_names_its_line(text, message):
    with pytest.raises(K.DHFormatError, match=message):
        K.parse_dh_text(text)
