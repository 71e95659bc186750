"""Pinocchio as an independent engine: every frame's pose and the end-effector Jacobian of the
built-in robots and of 200 random chains (exported to URDF), and of random URDFs with arbitrary
axes (read by both), agree to 1e-10.

Pinocchio's frame Jacobian in LOCAL_WORLD_ALIGNED is ours with reference="base", rows
linear first; its continuous joints take q as (cos, sin), so q goes through pin.integrate.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import kinematics as K

from ..conftest import random_chain, random_q, random_rotation

if os.environ.get("CI") == "true":
    import pinocchio as pin  # in CI a missing oracle is a failure, not a skip
else:
    pin = pytest.importorskip("pinocchio")

TOL = 1e-10


def pinocchio_results(urdf: str, q: np.ndarray, frames: list[str], tip: str):
    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    q_pin = pin.integrate(model, pin.neutral(model), q)
    pin.forwardKinematics(model, data, q_pin)
    pin.updateFramePlacements(model, data)
    poses = {name: data.oMf[model.getFrameId(name)].homogeneous for name in frames}
    J = pin.computeFrameJacobian(model, data, q_pin, model.getFrameId(tip),
                                 pin.LOCAL_WORLD_ALIGNED)
    return poses, np.asarray(J).reshape(6, model.nv)  # a 6 x 1 result comes back as (6,)


def check_against_pinocchio(chain: K.Chain, urdf: str, q: np.ndarray) -> None:
    names = list(chain.frame_names)
    poses, J_pin = pinocchio_results(urdf, q, names, names[-1])
    kin = K.forward_kinematics(chain, q)
    for name in names:
        np.testing.assert_allclose(kin.pose(name), poses[name], atol=TOL, rtol=0,
                                   err_msg=f"frame {name}")
    np.testing.assert_allclose(kin.jacobian(rows="linear_first"), J_pin, atol=TOL, rtol=0)


@pytest.mark.parametrize("name", list(K.ROBOTS))
def test_built_in_robots(name, rng):
    robot = K.get_robot(name)
    urdf = K.chain_to_urdf(robot.chain)
    check_against_pinocchio(robot.chain, urdf, np.asarray(robot.q))
    for q in rng.uniform(-np.pi, np.pi, size=(5, robot.chain.dof)):
        check_against_pinocchio(robot.chain, urdf, q)


@pytest.mark.parametrize("name", list(K.ROBOTS))
def test_the_exported_built_ins_carry_their_limits_into_pinocchio(name):
    """Revolute joints with limits (not continuous): nq = dof, and the same bounds."""
    chain = K.get_robot(name).chain
    model = pin.buildModelFromXML(K.chain_to_urdf(chain))
    assert model.nq == chain.dof == model.nv
    limits = [chain.links[j - 1].limits for j in chain.moving_links]
    np.testing.assert_allclose(model.lowerPositionLimit, [lim.lower for lim in limits])
    np.testing.assert_allclose(model.upperPositionLimit, [lim.upper for lim in limits])


def test_200_random_chains(rng):
    for _ in range(200):
        chain = random_chain(rng)
        check_against_pinocchio(chain, K.chain_to_urdf(chain), random_q(rng, chain))


@pytest.mark.parametrize("n", [64, 256])
def test_long_random_chains(rng, n):
    chain = random_chain(rng, n)
    check_against_pinocchio(chain, K.chain_to_urdf(chain), random_q(rng, chain))


def random_urdf(rng: np.random.Generator, n: int) -> str:
    """A serial URDF with random origins, rpy, axes (not z) and joint types."""
    parts = ['<robot name="random">'] + [f'<link name="L{i}"/>' for i in range(n + 1)]
    for i in range(n):
        kind = rng.choice(["revolute", "continuous", "prismatic", "fixed"], p=[0.4, 0.2, 0.2, 0.2])
        xyz = " ".join(repr(float(v)) for v in rng.uniform(-0.4, 0.4, size=3))
        rpy = " ".join(repr(float(v)) for v in rng.uniform(-np.pi, np.pi, size=3))
        axis = " ".join(repr(float(v)) for v in random_rotation(rng)[:, 0] * rng.uniform(0.5, 2))
        limit = ('<limit lower="-3" upper="3" effort="1" velocity="1"/>'
                 if kind in ("revolute", "prismatic") else "")
        parts.append(f'<joint name="J{i}" type="{kind}"><parent link="L{i}"/>'
                     f'<child link="L{i + 1}"/><origin xyz="{xyz}" rpy="{rpy}"/>'
                     f'<axis xyz="{axis}"/>{limit}</joint>')
    return "".join(parts) + "</robot>"


def test_random_urdfs_with_arbitrary_axes(rng):
    checked = 0
    while checked < 60:
        n = int(rng.integers(1, 15))
        urdf = random_urdf(rng, n)
        chain = K.chain_from_urdf(urdf)
        if chain.dof == 0:
            continue
        q = random_q(rng, chain)
        links = [f"L{i}" for i in range(n + 1)]
        poses, J_pin = pinocchio_results(urdf, q, links, links[-1])
        kin = K.forward_kinematics(chain, q)
        for name in links:
            np.testing.assert_allclose(kin.pose(name), poses[name], atol=TOL, rtol=0)
        np.testing.assert_allclose(kin.jacobian(rows="linear_first"), J_pin, atol=TOL, rtol=0)
        checked += 1
