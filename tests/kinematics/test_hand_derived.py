"""Chains whose forward kinematics and Jacobian have a closed form derived by hand."""

from __future__ import annotations

import numpy as np

import kinematics as K

L1, L2 = 0.7, 0.4


def planar_2r() -> K.Chain:
    """Two revolute joints about parallel z axes, links L1 and L2 along x, and a fixed tool."""
    def tx(d: float) -> np.ndarray:
        return K.transform_from(np.eye(3), [d, 0, 0])
    return K.Chain.from_transforms(
        [np.eye(4), tx(L1), tx(L2)], ["revolute", "revolute", "fixed"],
        names=["shoulder", "elbow", "tool"],
    )


def test_planar_2r_forward_kinematics(rng):
    chain = planar_2r()
    for t1, t2 in rng.uniform(-np.pi, np.pi, size=(20, 2)):
        T = K.transform_wrt_base(chain, [t1, t2], "tool")
        expected_p = [L1 * np.cos(t1) + L2 * np.cos(t1 + t2),
                      L1 * np.sin(t1) + L2 * np.sin(t1 + t2), 0.0]
        np.testing.assert_allclose(T[:3, 3], expected_p, atol=1e-12)
        np.testing.assert_allclose(T[:3, :3], K.rotation_z(t1 + t2), atol=1e-12)


def test_planar_2r_jacobian(rng):
    chain = planar_2r()
    for t1, t2 in rng.uniform(-np.pi, np.pi, size=(20, 2)):
        s1, c1 = np.sin(t1), np.cos(t1)
        s12, c12 = np.sin(t1 + t2), np.cos(t1 + t2)
        expected = np.array([
            [0, 0], [0, 0], [1, 1],
            [-L1 * s1 - L2 * s12, -L2 * s12],
            [L1 * c1 + L2 * c12, L2 * c12],
            [0, 0],
        ])
        np.testing.assert_allclose(K.jacobian(chain, [t1, t2]), expected, atol=1e-12)
        assert K.jacobian(chain, [t1, t2], "tool").shape == (6, 2)


def gantry() -> K.Chain:
    """Cartesian XYZ: prismatic joints along the base x, y and z axes, with offsets."""
    R1 = K.rotation_y(np.pi / 2)  # third column (1, 0, 0): z1 = base x
    R2 = K.rotation_x(-np.pi / 2)  # third column (0, 1, 0): z2 = base y
    R3 = np.eye(3)  # z3 = base z
    T01 = K.transform_from(R1, [0.1, 0, 0])
    T12 = K.transform_from(R1.T @ R2, R1.T @ [0, 0.2, 0])
    T23 = K.transform_from(R2.T @ R3, R2.T @ [0, 0, 0.3])
    return K.Chain.from_transforms([T01, T12, T23], [1, 1, 1])


def test_gantry_axes_are_the_base_axes():
    chain = gantry()
    poses = K.base_transforms(chain, np.zeros(3))
    np.testing.assert_allclose(poses[1, :3, 2], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(poses[2, :3, 2], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(poses[3, :3, 2], [0, 0, 1], atol=1e-12)


def test_gantry_forward_kinematics_and_jacobian(rng):
    chain = gantry()
    offset = np.array([0.1, 0.2, 0.3])
    for q in rng.uniform(-1, 1, size=(20, 3)):
        T = K.transform_wrt_base(chain, q, "e")
        np.testing.assert_allclose(T[:3, 3], offset + q, atol=1e-12)
        np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-12)  # translation only
        expected = np.vstack([np.zeros((3, 3)), np.eye(3)])
        np.testing.assert_allclose(K.jacobian(chain, q), expected, atol=1e-12)
