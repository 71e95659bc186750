"""The library's structure: one home for rotations, modules by topic, moved names that still
work (with a warning), a chain that carries no cache, public run-time controls, and an error
class for arguments that are not q. Numbers come from hand-derived cases and identities."""

from __future__ import annotations

import gc
import importlib
import subprocess
import sys

import numpy as np
import pytest

import kinematics as K
from kinematics import _memo

from ..conftest import random_rotation


def test_skew_and_vee_are_the_cross_product_and_its_inverse():
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    assert np.allclose(K.skew(a) @ b[..., None], np.cross(a, b)[..., None], atol=1e-14)
    assert np.allclose(K.vee(K.skew(a)), a, atol=0)
    assert np.allclose(K.skew([1.0, 2.0, 3.0]), [[0, -3, 2], [3, 0, -1], [-2, 1, 0]], atol=0)


def test_the_exponential_of_a_rotation_vector_by_hand():
    """θ = π/2 about z is Rz(π/2); about the diagonal by 2π/3 it permutes the axes."""
    assert np.allclose(K.rotation_from_rotation_vector([0, 0, np.pi / 2]),
                       [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    turn = K.rotation_from_rotation_vector(np.ones(3) / np.sqrt(3) * 2 * np.pi / 3)
    assert np.allclose(turn, [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-15)
    assert np.allclose(K.rotation_from_rotation_vector(np.zeros(3)), np.eye(3), atol=0)
    tiny = K.rotation_from_rotation_vector([1e-9, 0, 0])  # the series branch: I + [w]×
    assert np.allclose(tiny, np.eye(3) + K.skew([1e-9, 0, 0]), atol=1e-18)


def test_exponential_and_logarithm_invert_each_other_in_a_batch():
    rng = np.random.default_rng(4)
    R = np.stack([random_rotation(rng) for _ in range(50)])
    assert np.allclose(K.rotation_from_rotation_vector(K.rotation_vector(R)), R, atol=1e-12)
    w = rng.normal(size=(50, 3))
    w *= (rng.uniform(0, np.pi - 1e-3, 50) / np.linalg.norm(w, axis=-1))[:, None]
    assert np.allclose(K.rotation_vector(K.rotation_from_rotation_vector(w)), w, atol=1e-10)


def test_yaw_pitch_roll_is_batched_and_agrees_with_one_at_a_time():
    rng = np.random.default_rng(5)
    R = np.stack([random_rotation(rng) for _ in range(20)])
    yaw, pitch, roll = K.ypr_from_rotation(R)
    assert yaw.shape == (20,)
    for i in range(20):
        one = K.ypr_from_rotation(R[i])
        assert all(isinstance(angle, float) for angle in one)
        assert np.allclose(one, (yaw[i], pitch[i], roll[i]), atol=0)
        assert np.allclose(K.rotation_from_ypr(*one), R[i], atol=1e-12)


def test_the_revolute_mask_of_the_assignment_arm():
    """Joints 1-5 and 7 revolute, joint 6 prismatic (the assignment's table)."""
    mask = K.assignment_arm().chain.revolute_mask
    assert mask.tolist() == [True, True, True, True, True, False, True]
    assert not mask.flags.writeable


def test_new_modules_import_without_warnings():
    """In a fresh interpreter, warnings as errors: every module imports quietly."""
    code = ("import kinematics, kinematics.jacobians, kinematics.analysis, kinematics.control, "
            "kinematics.simulation, kinematics.ik, kinematics.transforms, kinematics.runtime")
    subprocess.run([sys.executable, "-W", "error", "-c", code], check=True, timeout=120)


def test_the_chain_carries_no_cache_and_its_precomputed_data_goes_with_it():
    chain = K.Chain.from_transforms([np.eye(4)] * 3, [0, 1, 0])
    assert not any(isinstance(value, dict) for value in vars(chain).values())
    K.jacobian(chain, np.zeros(3))  # builds the kernel's plan
    assert id(chain) in _memo._CACHE
    key = id(chain)
    del chain
    gc.collect()
    assert key not in _memo._CACHE


def test_chain_with_tool_places_the_tool_by_hand():
    """ypr (π/2, 0, 0) and origin (0, 0, 0.1): eTt = Rz(90°) with z 0.1, written out."""
    arm = K.assignment_arm()
    tooled = arm.chain.with_tool(ypr=[np.pi / 2, 0, 0], origin=[0, 0, 0.1])
    eTt = np.array([[0.0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0.1], [0, 0, 0, 1]])
    assert tooled.frame_names[-1] == "t" and tooled.dof == arm.chain.dof
    np.testing.assert_allclose(K.transform_wrt_base(tooled, arm.q, "t"),
                               K.transform_wrt_base(arm.chain, arm.q, "e") @ eTt, atol=1e-12)
    assert np.array_equal(K.with_tool(arm.chain, eTt).zero_transforms[-1], eTt)


def test_a_bad_argument_that_is_not_q_is_an_argument_error():
    chain = K.assignment_arm().chain
    q = np.zeros(chain.dof)
    with pytest.raises(K.ArgumentError) as info:
        K.point_jacobian(chain, q, "e", [1.0, 2.0])
    assert isinstance(info.value, K.ConfigurationError)  # as before: still caught as one
    assert info.value.location == ("point",)
    with pytest.raises(K.ArgumentError):
        K.simulate(chain, q, np.eye(4), dt=0.0, duration=1.0)
    with pytest.raises(K.ArgumentError):
        K.inverse_kinematics(chain, np.eye(4), mask=[0, 0, 0, 0, 0, 0])
    with pytest.raises(K.ConfigurationError) as info:
        K.jacobian(chain, np.zeros(3))  # q itself: not an ArgumentError
    assert not isinstance(info.value, K.ArgumentError)


def test_threads_and_warm_up_are_public():
    K.warm_up()
    K.set_threads(2)
    try:
        from kinematics import runtime
        assert runtime.threads() == 2
    finally:
        K.set_threads(1)
    with pytest.raises(ValueError):
        K.set_threads(0)


def test_out_arrays_receive_what_fresh_ones_would_and_float32_is_rounded_from_float64():
    chain = K.assignment_arm().chain
    Q = np.random.default_rng(6).uniform(-1, 1, (300, chain.dof))  # more than one chunk
    fresh = K.forward_kinematics(chain, Q, jacobian_of="e")
    poses, J = np.empty((300, chain.n_links + 1, 4, 4)), np.empty((300, 6, chain.dof))
    given = K.forward_kinematics(chain, Q, jacobian_of="e", out=(poses, J))
    assert given.base_transforms is poses and given.jacobian() is J
    assert np.array_equal(poses, fresh.base_transforms) and np.array_equal(J, fresh.jacobian())
    single = np.empty((6, chain.dof), dtype=np.float32)
    K.jacobian(chain, Q[0], "e", out=single)
    assert np.array_equal(single, fresh.jacobian()[0].astype(np.float32))
    J_only = np.empty((300, 6, chain.dof))
    assert K.jacobian(chain, Q, "e", out=J_only) is J_only
    assert np.array_equal(J_only, fresh.jacobian())


@pytest.mark.parametrize("bad", [np.empty((300, 6, 6)), np.empty((300, 6, 7), dtype=np.int64),
                                 np.empty((300, 7, 6)).transpose(0, 2, 1), [[0.0]]])
def test_a_wrong_out_array_is_an_argument_error_at_out(bad):
    chain = K.assignment_arm().chain
    Q = np.zeros((300, chain.dof))
    with pytest.raises(K.ArgumentError, match="out: expected a writable C-contiguous") as info:
        K.jacobian(chain, Q, "e", out=bad)
    assert info.value.location == ("out",)
    with pytest.raises(K.ArgumentError, match="default layout only"):
        K.jacobian(chain, Q, "e", rows="linear_first", out=np.empty((300, 6, 7)))


def test_every_public_function_has_numpydoc_sections_naming_each_parameter():
    """Parameters (each of the signature's, with its type or shape) and Returns."""
    import inspect
    functions = [getattr(K, name) for name in K.__all__
                 if inspect.isfunction(getattr(K, name))]
    assert len(functions) >= 50
    for function in functions:
        doc = inspect.getdoc(function) or ""
        assert "\nReturns\n-------\n" in doc, function.__name__
        names = list(inspect.signature(function).parameters)
        if names:
            assert "\nParameters\n----------\n" in doc, function.__name__
            section = doc.split("\nParameters\n----------\n", 1)[1].split("\nReturns\n")[0]
            for name in names:
                assert f"\n{name} : " in f"\n{section}", (function.__name__, name)


# The workspace command's own modules (files: h5py; pictures: PNG) stay out of ``import
# kinematics``, which every user pays for; their names are reached through their modules.
APPLICATION_MODULES = {"workspace_cli", "workspace_files", "workspace_pictures"}


def test_every_public_name_of_every_module_is_at_the_front_door():
    """Each public module's ``__all__`` (read from the code) is in ``kinematics.__all__``, and
    each of those names is the module's own object."""
    import pkgutil

    for info in pkgutil.iter_modules(K.__path__):
        if info.name.startswith("_") or info.name in APPLICATION_MODULES:
            continue
        module = importlib.import_module(f"kinematics.{info.name}")
        assert hasattr(module, "__all__"), f"kinematics.{info.name} has no __all__"
        for name in module.__all__:
            assert name in K.__all__, f"kinematics.{info.name}.{name}"
            assert getattr(K, name) is getattr(module, name)


def test_the_service_imports_only_the_front_door():
    """``service`` names ``kinematics`` and nothing below it (read from every import)."""
    import ast
    from pathlib import Path

    below = []
    for path in Path("service").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([node.module or ""] if isinstance(node, ast.ImportFrom)
                     else [a.name for a in node.names] if isinstance(node, ast.Import) else [])
            below += [f"{path}: {n}" for n in names if n.startswith("kinematics.")]
    assert below == []
