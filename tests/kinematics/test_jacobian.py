"""The geometric Jacobian against central finite differences of the forward kinematics."""

from __future__ import annotations

import numpy as np
import pytest

import kinematics as K

from ..conftest import random_chain, random_q
from .finite_differences import numerical_jacobian

FD_TOL = 1e-6


def test_assignment_arm_matches_finite_differences(arm):
    for frame in range(arm.chain.n_links + 1):
        J = K.jacobian(arm.chain, arm.q, frame)
        np.testing.assert_allclose(J, numerical_jacobian(arm.chain, arm.q, frame), atol=FD_TOL)


def test_random_chains_match_finite_differences(rng):
    for _ in range(120):
        chain = random_chain(rng)
        q = random_q(rng, chain)
        frame = int(rng.integers(0, chain.n_links + 1))
        for target in {frame, chain.n_links}:
            J = K.jacobian(chain, q, target)
            expected = numerical_jacobian(chain, q, target)
            np.testing.assert_allclose(J, expected, atol=FD_TOL, err_msg=f"frame {target}")


def test_joints_after_the_frame_give_zero_columns(arm):
    J = K.jacobian(arm.chain, arm.q, "3")
    assert np.all(J[:, 3:] == 0.0)
    assert np.any(J[:, :3] != 0.0)


def test_base_frame_has_a_zero_jacobian(arm):
    assert np.all(K.jacobian(arm.chain, arm.q, "b") == 0.0)


def test_frame_projection_rotates_both_blocks(rng):
    chain = random_chain(rng, 8)
    q = random_q(rng, chain)
    J_base = K.jacobian(chain, q)
    R = K.transform_wrt_base(chain, q, "e")[:3, :3]
    J_local = K.jacobian(chain, q, reference=K.Reference.FRAME)
    np.testing.assert_allclose(R @ J_local[:3], J_base[:3], atol=1e-12)
    np.testing.assert_allclose(R @ J_local[3:], J_base[3:], atol=1e-12)


def test_frame_projection_matches_finite_differences_in_the_frame(rng):
    """LOCAL: ω from Rᵀ Ṙ and v from Rᵀ ṗ, both measured in the frame's own axes."""
    chain = random_chain(rng, 6)
    q = random_q(rng, chain)
    R = K.transform_wrt_base(chain, q, "e")[:3, :3]
    fd = numerical_jacobian(chain, q, chain.n_links)
    J_local = K.jacobian(chain, q, "e", reference="frame")
    np.testing.assert_allclose(J_local, np.vstack([R.T @ fd[:3], R.T @ fd[3:]]), atol=FD_TOL)


def test_linear_first_swaps_the_blocks(arm):
    J = K.jacobian(arm.chain, arm.q)
    J_lin = K.jacobian(arm.chain, arm.q, rows=K.RowOrder.LINEAR_FIRST)
    np.testing.assert_array_equal(J_lin, np.vstack([J[3:], J[:3]]))
    assert K.row_labels("linear_first") == ("vx", "vy", "vz", "wx", "wy", "wz")
    assert K.row_labels() == ("wx", "wy", "wz", "vx", "vy", "vz")


@pytest.mark.parametrize("size", [5, K._kernel.CHUNK, K._kernel.CHUNK + 1, 4099])
def test_batch_jacobian_matches_finite_differences(rng, size):
    chain = random_chain(rng, 9)
    Q = random_q(rng, chain, size)
    J = K.jacobian(chain, Q)
    for i in rng.choice(size, size=3, replace=False):
        np.testing.assert_allclose(J[i], numerical_jacobian(chain, Q[i], 9), atol=FD_TOL)


def test_library_numerical_jacobian_agrees_with_the_test_oracle(rng):
    for _ in range(10):
        chain = random_chain(rng)
        q = random_q(rng, chain)
        np.testing.assert_allclose(K.numerical_jacobian(chain, q),
                                   numerical_jacobian(chain, q, chain.n_links), atol=1e-8)
    with pytest.raises(ValueError, match="one configuration"):
        K.numerical_jacobian(chain, random_q(rng, chain, 2))


@pytest.mark.parametrize("form", ["list", "read-only", "strided", "float32", "writable"])
def test_one_configuration_in_any_form_gives_the_same_jacobian(arm, form):
    q = np.array(arm.q, dtype=np.float64)
    given = {"list": q.tolist(), "strided": np.repeat(q, 2)[::2], "float32": q.astype(np.float32),
             "writable": q, "read-only": q.copy()}[form]
    if form == "read-only":
        given.setflags(write=False)
    expected = numerical_jacobian(arm.chain, np.asarray(given, dtype=np.float64), "e")
    J = K.jacobian(arm.chain, given, "e")
    np.testing.assert_allclose(J, expected, atol=FD_TOL)
    assert not J.flags.writeable
    if form == "writable":
        np.testing.assert_array_equal(q, arm.q)  # the caller's q is left as it was


@pytest.mark.parametrize("bad", ["nan", "inf", "far prismatic"])
def test_one_configuration_with_a_bad_value_is_refused(arm, bad):
    q = np.array(arm.q, dtype=np.float64)
    joint = 5 if bad == "far prismatic" else 2  # joint 6 slides
    q[joint] = {"nan": np.nan, "inf": np.inf, "far prismatic": 1e200}[bad]
    with pytest.raises(K.ConfigurationError):
        K.jacobian(arm.chain, q, "e")
