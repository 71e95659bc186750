"""The assignment's printed matrices (sections 2.2.2 and 2.3), to the 4 decimals it prints."""

from __future__ import annotations

import numpy as np
import pytest

import kinematics as K

from ..reference import PRINTED_5T3, PRINTED_UPDATED, TOL, PRINTED_bTe


@pytest.mark.parametrize("link", range(1, 8))
def test_updated_link_transforms_match_section_2_2_2(arm, link):
    T = K.link_transforms(arm.chain, arm.q)[link - 1]
    np.testing.assert_allclose(T, PRINTED_UPDATED[link - 1], atol=TOL)


def test_bTe_matches_section_2_3_1(arm):
    np.testing.assert_allclose(K.transform_wrt_base(arm.chain, arm.q, "e"), PRINTED_bTe, atol=TOL)


def test_5T3_matches_section_2_3_2(arm):
    T = K.transform(arm.chain, arm.q, "3", wrt="5")
    np.testing.assert_allclose(T, PRINTED_5T3, atol=TOL)


def test_5T3_in_a_batch(arm):
    q = np.stack([arm.q] * (K._kernel.CHUNK + 3))
    T = K.forward_kinematics(arm.chain, q).transform("3", wrt="5")
    np.testing.assert_allclose(T, np.broadcast_to(PRINTED_5T3, T.shape), atol=TOL)


def test_zero_configuration_gives_the_zero_transforms(arm):
    np.testing.assert_array_equal(
        K.link_transforms(arm.chain, np.zeros(7)), arm.chain.zero_transforms
    )


def test_chain_reads_the_course_joint_codes(arm):
    assert [jt.course_code for jt in arm.chain.joint_types] == [0, 0, 0, 0, 0, 1, 0]
    assert arm.chain.frame_names == ("b", "1", "2", "3", "4", "5", "6", "7")
    assert arm.chain.frame_index("e") == 7


def test_end_effector_jacobian_by_hand(arm):
    """Columns 1, 6 and 7 of the Jacobian, derived by hand from the printed matrices.

    Joint 1 turns about the base z axis through the origin: w = (0, 0, 1) and
    v = z × p_e = (-p_y, p_x, 0). Joint 6 is prismatic along z_6 = z_e (bTe's third column,
    since 6T7 keeps z): v = z_e. Joint 7 turns about z_e through p_e: v = 0.
    """
    J = K.jacobian(arm.chain, arm.q)
    bTe = np.array(PRINTED_bTe)
    p, z_e = bTe[:3, 3], bTe[:3, 2]
    np.testing.assert_allclose(J[:, 0], [0, 0, 1, -p[1], p[0], 0], atol=TOL)
    np.testing.assert_allclose(J[:, 5], [0, 0, 0, *z_e], atol=TOL)
    np.testing.assert_allclose(J[:, 6], [*z_e, 0, 0, 0], atol=TOL)
