"""Shared fixtures: a seeded random generator and random chains."""

from __future__ import annotations

import numpy as np
import pytest

from kinematics import Chain, JointType, Link, assignment_arm


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random proper rotation, from a normalised random quaternion."""
    w, x, y, z = rng.normal(size=4)
    n = np.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def random_chain(rng: np.random.Generator, n_links: int | None = None) -> Chain:
    """A chain of 1-30 links mixing revolute, prismatic and fixed joints (at least one moving)."""
    n = int(rng.integers(1, 31)) if n_links is None else n_links
    types = (JointType.REVOLUTE, JointType.PRISMATIC, JointType.FIXED)
    kinds = [types[i] for i in rng.choice(3, size=n, p=[0.6, 0.2, 0.2])]
    if all(k is JointType.FIXED for k in kinds):
        kinds[int(rng.integers(n))] = JointType.REVOLUTE
    links = []
    for kind in kinds:
        T = np.eye(4)
        T[:3, :3] = random_rotation(rng)
        T[:3, 3] = rng.uniform(-0.5, 0.5, size=3)
        links.append(Link(transform=T, joint=kind))
    return Chain(links=tuple(links))


def random_q(rng: np.random.Generator, chain: Chain, size: int | None = None) -> np.ndarray:
    """Random q: angles in [-π, π], displacements in [-0.5, 0.5] m."""
    shape = (chain.dof,) if size is None else (size, chain.dof)
    q = rng.uniform(-np.pi, np.pi, size=shape)
    for col, link in enumerate(chain.moving_links):
        if chain.joint_types[link - 1] is JointType.PRISMATIC:
            q[..., col] = rng.uniform(-0.5, 0.5, size=shape[:-1])
    return q


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


@pytest.fixture(scope="session")
def arm():
    return assignment_arm()
