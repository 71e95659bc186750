"""The compiled kernel against the plain numpy formulas (and Pinocchio) on random chains of
1-256 links, single and batched, around every chunk boundary, whatever form q takes; results
are read-only and repeatable."""

from __future__ import annotations

import numpy as np
import pytest

import kinematics as K
from kinematics import _kernel

from ..conftest import random_chain, random_q
from .numpy_reference import reference

TOL = 1e-12


def chain_with_fixed_runs(rng: np.random.Generator, n: int) -> K.Chain:
    """A random chain whose first and last links are fixed and that has a run of fixed links
    in the middle (when long enough)."""
    chain = random_chain(rng, n)
    kinds = list(chain.joint_types)
    kinds[0] = kinds[-1] = K.JointType.FIXED
    for j in range(n // 2, min(n // 2 + 3, n - 1)):
        kinds[j] = K.JointType.FIXED
    kinds[1] = K.JointType.REVOLUTE  # n >= 3: at least one moving joint
    return K.Chain(links=tuple(K.Link(link.transform, kind)
                               for link, kind in zip(chain.links, kinds, strict=True)))


def assert_matches_reference(chain: K.Chain, q: np.ndarray) -> None:
    """Every output of the library for q (one or a batch) against the numpy formulas."""
    kin = K.forward_kinematics(chain, q, jacobian_of=chain.n_links)
    links = K.link_transforms(chain, q)
    batch = np.atleast_2d(q)
    for i, qi in enumerate(batch):
        ref_links, ref_poses, ref_J = reference(chain, qi)
        index = (i,) if q.ndim == 2 else ()
        np.testing.assert_allclose(kin.base_transforms[index], ref_poses, atol=TOL, rtol=0)
        np.testing.assert_allclose(links[index], ref_links, atol=TOL, rtol=0)
        np.testing.assert_allclose(kin.jacobian()[index], ref_J[-1], atol=TOL, rtol=0)
        middle = chain.n_links // 2
        np.testing.assert_allclose(K.jacobian(chain, q, middle)[index], ref_J[middle],
                                   atol=TOL, rtol=0)


@pytest.mark.parametrize("n", [1, 2, 3, 7, 30, 64, 256])
def test_single_configurations_against_numpy(rng, n):
    for _ in range(3):
        chain = random_chain(rng, n) if n < 3 else chain_with_fixed_runs(rng, n)
        if chain.dof:
            assert_matches_reference(chain, random_q(rng, chain))


@pytest.mark.parametrize("size", [1, _kernel.CHUNK - 1, _kernel.CHUNK, _kernel.CHUNK + 1,
                                  2 * _kernel.CHUNK + 3])
def test_batches_around_chunk_boundaries(rng, size):
    chain = chain_with_fixed_runs(rng, 12)
    q = random_q(rng, chain, size)
    kin = K.forward_kinematics(chain, q, jacobian_of=6)
    for i in range(0, size, max(1, size // 7)):
        _, ref_poses, ref_J = reference(chain, q[i])
        np.testing.assert_allclose(kin.base_transforms[i], ref_poses, atol=TOL, rtol=0)
        np.testing.assert_allclose(kin.jacobian(6)[i], ref_J[6], atol=TOL, rtol=0)
    _, ref_poses, _ = reference(chain, q[-1])
    np.testing.assert_allclose(kin.base_transforms[-1], ref_poses, atol=TOL, rtol=0)


def test_batch_of_a_256_link_chain(rng):
    chain = chain_with_fixed_runs(rng, 256)
    assert_matches_reference(chain, random_q(rng, chain, 5))


def test_parallel_threads_give_the_serial_answer(rng):
    chain = random_chain(rng, 9)
    q = random_q(rng, chain, 4 * _kernel.CHUNK + 17)
    serial = K.forward_kinematics(chain, q, jacobian_of=9)
    _kernel.set_threads(2)
    try:
        parallel = K.forward_kinematics(chain, q, jacobian_of=9)
    finally:
        _kernel.set_threads(1)
    np.testing.assert_array_equal(parallel.base_transforms, serial.base_transforms)
    np.testing.assert_array_equal(parallel.jacobian(), serial.jacobian())
    with pytest.raises(ValueError, match="at least 1"):
        _kernel.set_threads(0)


@pytest.mark.parametrize("form", ["list", "int", "float32", "strided", "fortran", "read_only"])
def test_any_form_of_q(arm, form):
    q64 = np.array([1.0, -1.0, 0.0, 2.0, 0.0, 0.25, 3.0])
    batch64 = np.stack([q64, -q64, 0.5 * q64])
    convert = {
        "list": lambda a: a.tolist(),
        "int": lambda a: np.round(a).astype(np.int64),
        "float32": lambda a: a.astype(np.float32),
        "strided": lambda a: np.repeat(a, 2, axis=-1)[..., ::2],
        "fortran": np.asfortranarray,
        "read_only": lambda a: _read_only_copy(a),
    }[form]
    for q in (q64, batch64):
        given = convert(q)
        expected = np.asarray(given, dtype=np.float64)  # the values q stands for
        kin = K.forward_kinematics(arm.chain, given, jacobian_of="e")
        for i, qi in enumerate(np.atleast_2d(expected)):
            _, ref_poses, ref_J = reference(arm.chain, qi)
            index = (i,) if expected.ndim == 2 else ()
            np.testing.assert_allclose(kin.base_transforms[index], ref_poses, atol=TOL, rtol=0)
            np.testing.assert_allclose(kin.jacobian()[index], ref_J[-1], atol=TOL, rtol=0)


def _read_only_copy(a: np.ndarray) -> np.ndarray:
    b = a.copy()
    b.setflags(write=False)
    return b


def test_results_are_read_only_and_repeatable(arm):
    kin = K.forward_kinematics(arm.chain, arm.q, jacobian_of="e")
    before = kin.transform("3", wrt="5").copy()
    handed_out = [kin.base_transforms, kin.pose("b"), kin.pose("e"), kin.jacobian(),
                  kin.link_transforms, kin.q, K.link_transforms(arm.chain, arm.q),
                  K.jacobian(arm.chain, arm.q), K.base_transforms(arm.chain, arm.q),
                  K.frame_poses(arm.chain, arm.q, ["3", "3", "e"]),
                  K.transform_wrt_base(arm.chain, arm.q, "e")]
    for array in handed_out:
        with pytest.raises(ValueError, match="read-only"):
            array[(0,) * array.ndim] = 5.0
    np.testing.assert_array_equal(kin.transform("3", wrt="5"), before)
    again = K.forward_kinematics(arm.chain, arm.q, jacobian_of="e")
    np.testing.assert_array_equal(again.base_transforms, kin.base_transforms)
    np.testing.assert_array_equal(again.jacobian(), kin.jacobian())


def test_q_changed_after_the_call_does_not_change_the_result(arm):
    q = arm.q.copy()
    kin = K.forward_kinematics(arm.chain, q)
    expected = reference(arm.chain, arm.q)[0]
    q[:] = 0.0
    np.testing.assert_allclose(kin.link_transforms, expected, atol=TOL, rtol=0)


def test_frame_poses_returns_the_frames_asked_in_order(rng):
    chain = random_chain(rng, 20)
    q = random_q(rng, chain)
    _, ref_poses, _ = reference(chain, q)
    frames = [5, "b", 5, 19, 2]
    got = K.frame_poses(chain, q, frames)
    np.testing.assert_allclose(got, ref_poses[[5, 0, 5, 19, 2]], atol=TOL, rtol=0)
    np.testing.assert_allclose(K.transform(chain, q, 2, wrt=7),
                               np.linalg.inv(ref_poses[7]) @ ref_poses[2], atol=1e-10, rtol=0)


def test_a_chain_of_fixed_links_takes_an_empty_q():
    chain = K.Chain.from_transforms([K.transform_from(np.eye(3), [0.1, 0.2, 0.3])] * 2,
                                    ["fixed", "fixed"])
    kin = K.forward_kinematics(chain, [], jacobian_of="e")
    np.testing.assert_allclose(kin.pose("e")[:3, 3], [0.2, 0.4, 0.6], atol=TOL)
    assert kin.jacobian().shape == (6, 0)
    assert K.forward_kinematics(chain, np.zeros((3, 0))).base_transforms.shape == (3, 3, 4, 4)
