"""Identities that hold for any chain: rigid inverses, composition, batch = one at a time."""

from __future__ import annotations

import numpy as np
import pytest

import kinematics as K

from ..conftest import random_chain, random_q


def test_poses_are_rigid_and_invert_to_identity(rng):
    for _ in range(30):
        chain = random_chain(rng)
        T = K.base_transforms(chain, random_q(rng, chain))
        R = T[:, :3, :3]
        np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape),
                                   atol=1e-12)
        np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
        np.testing.assert_allclose(T @ K.invert_transform(T), np.broadcast_to(np.eye(4), T.shape),
                                   atol=1e-12)
        np.testing.assert_allclose(K.invert_transform(T), np.linalg.inv(T), atol=1e-10)


def test_frame_to_frame_transforms_compose(rng):
    for _ in range(30):
        chain = random_chain(rng)
        kin = K.forward_kinematics(chain, random_q(rng, chain))
        a, c, d = rng.integers(0, chain.n_links + 1, size=3)
        np.testing.assert_allclose(kin.transform(c, wrt=a) @ kin.transform(d, wrt=c),
                                   kin.transform(d, wrt=a), atol=1e-12)
        np.testing.assert_allclose(kin.transform(d, wrt=0), kin.pose(d), atol=1e-12)


def test_base_transforms_are_the_product_of_link_transforms(rng):
    chain = random_chain(rng, 12)
    q = random_q(rng, chain)
    links = K.link_transforms(chain, q)
    product = np.eye(4)
    for k, link in enumerate(links, start=1):
        product = product @ link
        np.testing.assert_allclose(K.transform_wrt_base(chain, q, k), product, atol=1e-12)


@pytest.mark.parametrize("size", [1, 7, K._kernel.CHUNK + 1, 2 * 4096 + 5])
def test_batch_equals_one_at_a_time(rng, size):
    for n_links in (1, 5, 17):
        chain = random_chain(rng, n_links)
        Q = random_q(rng, chain, size)
        frame = int(rng.integers(0, n_links + 1))
        batch = K.forward_kinematics(chain, Q, jacobian_of=frame)
        rows = rng.choice(size, size=min(size, 4), replace=False)
        for i in rows:
            one = K.forward_kinematics(chain, Q[i])
            np.testing.assert_allclose(batch.base_transforms[i], one.base_transforms,
                                       rtol=0, atol=1e-12)
            np.testing.assert_allclose(batch.jacobian(frame)[i], one.jacobian(frame),
                                       rtol=0, atol=1e-12)
            np.testing.assert_allclose(batch.link_transforms[i], one.link_transforms,
                                       rtol=0, atol=1e-12)


def test_batch_jacobian_of_another_frame_after_the_pass(rng):
    chain = random_chain(rng, 10)
    Q = random_q(rng, chain, 300)
    batch = K.forward_kinematics(chain, Q, jacobian_of="e")
    for i in (0, 299):
        np.testing.assert_allclose(batch.jacobian(4)[i], K.jacobian(chain, Q[i], 4), atol=1e-12)


def test_results_have_the_batch_axis_first(arm):
    Q = np.stack([arm.q] * 3)
    assert K.base_transforms(arm.chain, Q).shape == (3, 8, 4, 4)
    assert K.link_transforms(arm.chain, Q).shape == (3, 7, 4, 4)
    assert K.jacobian(arm.chain, Q).shape == (3, 6, 7)
    assert K.transform(arm.chain, Q, "3", wrt="5").shape == (3, 4, 4)
    assert K.jacobian(arm.chain, arm.q).shape == (6, 7)


def test_fixed_links_anywhere(rng):
    """A fixed link is the same as folding its transform into the next link."""
    A = K.transform_from(K.rotation_x(0.3), [0.1, 0.2, 0.3])
    B = K.transform_from(K.rotation_y(-0.7), [0.0, 0.0, 0.4])
    with_fixed = K.Chain.from_transforms([np.eye(4), A, B], ["revolute", "fixed", "revolute"])
    folded = K.Chain.from_transforms([np.eye(4), A @ B], ["revolute", "revolute"])
    q = rng.uniform(-3, 3, size=2)
    np.testing.assert_allclose(K.transform_wrt_base(with_fixed, q, "e"),
                               K.transform_wrt_base(folded, q, "e"), atol=1e-12)
    np.testing.assert_allclose(K.jacobian(with_fixed, q), K.jacobian(folded, q), atol=1e-12)


def test_tool_frame_of_the_next_assignment(arm):
    """eTt = YPR [0, 0, π/10] with origin [0.2, 0, 0]: bTt = bTe · eTt, and the default
    Jacobian frame becomes the tool."""
    eTt = K.transform_from(K.rotation_from_ypr(0, 0, np.pi / 10), [0.2, 0, 0])
    links = [*arm.chain.links[:-1],
             K.Link(arm.chain.links[-1].transform, arm.chain.links[-1].joint, name="e"),
             K.Link(eTt, "fixed", name="t")]
    chain = K.Chain(links=tuple(links))
    kin = K.forward_kinematics(chain, arm.q)
    np.testing.assert_allclose(kin.pose("t"), kin.pose("e") @ eTt, atol=1e-12)
    np.testing.assert_allclose(kin.pose("e"), K.transform_wrt_base(arm.chain, arm.q, "e"),
                               atol=1e-12)
    J_t = kin.jacobian()
    J_e = kin.jacobian("e")
    # same angular part; v_t = v_e + ω × (p_t - p_e)
    r = kin.pose("t")[:3, 3] - kin.pose("e")[:3, 3]
    np.testing.assert_allclose(J_t[:3], J_e[:3], atol=1e-12)
    np.testing.assert_allclose(J_t[3:], J_e[3:] + np.cross(J_e[:3].T, r).T, atol=1e-12)
