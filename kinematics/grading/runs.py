"""The robots and configurations a submission is run on.

The course arm at the assignment's q and at random q within its limits, then general chains
(1 to 8 joints) whose every ``iTj_0`` has a random rotation, so a prismatic joint's z is
turned by its link and a parent's axes are not the base's: an all-revolute chain, mixed
chains, and one with two prismatic joints in a row. The draw is seeded: every submission of
a class meets the same robots. Metres and radians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..chain import Chain, finite_bounds, joint_limits
from ..robots import assignment_arm
from ..transforms import rotation_from_rotation_vector, transform_from

__all__ = ["GENERAL_JOINT_TYPES", "Run", "course_runs", "general_runs", "standard_runs"]

SEED = 39
RANDOM_COURSE_CONFIGURATIONS = 2
GENERAL_JOINT_TYPES: tuple[tuple[int, ...], ...] = (
    (0,), (1,), (0, 1), (0, 0, 0), (1, 1, 0, 0), (0, 1, 0, 1, 0), (0, 0, 0, 0, 0, 0, 0, 0),
    (0, 1, 1, 0, 0, 1, 0, 0),
)
"""Course joint codes of the general chains: 0 revolute, 1 prismatic."""
PRISMATIC_RANGE = (-0.5, 0.5)
"""Where a general chain's prismatic q is drawn from (m); revolute q from (-π, π)."""


@dataclass(frozen=True, eq=False)
class Run:
    """One robot at one configuration: ``course`` tells the course arm from a general chain."""

    label: str
    chain: Chain
    q: np.ndarray
    course: bool

    @property
    def joint_codes(self) -> tuple[int, ...]:
        codes = tuple(kind.course_code for kind in self.chain.joint_types)
        assert all(code is not None for code in codes)
        return codes  # type: ignore[return-value]

    def describe(self) -> str:
        """The robot and q in words: where a difference was shown."""
        q = ", ".join(f"{value:.4g}" for value in self.q)
        return f"{self.label} at q = [{q}]"


def course_runs(rng: np.random.Generator, chain: Chain | None = None,
                q: np.ndarray | None = None, label: str = "the course arm") -> list[Run]:
    """The course arm (or ``chain``) at the assignment's q (or ``q``, default zero), then at
    random q within its limits (±π rad, ±0.3 m where it has none)."""
    q_name = "its q"
    if chain is None:
        robot = assignment_arm()
        chain, q, q_name = robot.chain, robot.q, "assignment q"
    q = np.zeros(chain.dof) if q is None else q
    lower, upper = finite_bounds(chain, *joint_limits(chain), angle=np.pi, travel=0.3)
    runs = [Run(f"{label} ({q_name})", chain, q, True)]
    for i in range(1, RANDOM_COURSE_CONFIGURATIONS + 1):
        runs.append(Run(f"{label} (random q {i})", chain, rng.uniform(lower, upper), True))
    return runs


def _random_transform(rng: np.random.Generator) -> np.ndarray:
    axis = rng.normal(size=3)
    angle = rng.uniform(0.3, np.pi - 0.3)  # well away from a rotation that keeps z
    return transform_from(rotation_from_rotation_vector(axis / np.linalg.norm(axis) * angle),
                          rng.uniform(-0.4, 0.4, size=3))


def general_runs(rng: np.random.Generator) -> list[Run]:
    """A chain for each :data:`GENERAL_JOINT_TYPES`, at one random q."""
    runs = []
    for codes in GENERAL_JOINT_TYPES:
        chain = Chain.from_transforms([_random_transform(rng) for _ in codes], list(codes))
        q = np.where(np.array(codes) == 0, rng.uniform(-np.pi, np.pi, len(codes)),
                     rng.uniform(*PRISMATIC_RANGE, len(codes)))
        kinds = "".join("RP"[code] for code in codes)
        runs.append(Run(f"a {len(codes)}-joint {kinds} chain", chain, q, False))
    return runs


def standard_runs(chain: Chain | None = None, q: np.ndarray | None = None,
                  label: str = "the course arm") -> list[Run]:
    """Every run a submission is graded on: the course arm's (or ``chain``'s) first, then the
    general chains."""
    rng = np.random.default_rng(SEED)
    return course_runs(rng, chain, q, label) + general_runs(rng)
