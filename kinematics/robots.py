"""Built-in robots, available by name, each with its default configuration."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np

from ._types import FloatArray
from .chain import Chain, JointType
from .dh import DHConvention, DHRow, chain_from_dh
from .exceptions import UnknownRobotError
from .forward import check_chain_configuration

__all__ = [
    "ROBOTS",
    "Robot",
    "UnknownRobotError",
    "assignment_arm",
    "franka_panda",
    "get_robot",
    "puma560",
    "stanford_arm",
    "ur5",
]


@dataclass(frozen=True, eq=False)
class Robot:
    """A named chain with its default q (radians, metres; checked for the chain, read-only)
    and its data's source."""

    name: str
    chain: Chain
    q: FloatArray
    description: str
    source: str

    def __post_init__(self) -> None:  # q checked once, here: users take it as it is
        object.__setattr__(self, "q", check_chain_configuration(self.chain, self.q))


ASSIGNMENT_LIMITS = ([-np.pi] * 5 + [0.0, -np.pi], [np.pi] * 5 + [0.3, np.pi])
"""The assignment gives no limits: assumed ±π for the revolute joints (one turn) and 0 to
0.3 m for the prismatic joint 6 (the assignment's q6 = 0.15 m in the middle); no velocity
limits."""


def assignment_arm() -> Robot:
    """The 7-DoF arm of the course's second assignment (one prismatic joint, link 6).

    Zero-configuration transforms of its section 2.1.2; q of section 2.2.2 (the text once
    writes 0.015 for the prismatic joint, the printed matrices use 0.15).

    Returns
    -------
    Robot
        Its chain (7 links) and the assignment's q, shape (7,).
    """
    transforms: list[list[list[float]]] = [
        [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.105], [0, 0, 0, 1]],
        [[0, 1, 0, 0], [0, 0, 1, 0], [1, 0, 0, 0.110], [0, 0, 0, 1]],
        [[0, 0, 1, 0.100], [0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 1]],
        [[0, 0, 1, 0], [0, -1, 0, 0], [1, 0, 0, 0.325], [0, 0, 0, 1]],
        [[0, 0, 1, 0.095], [-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 0, 1]],
        [[-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 1, 0.095], [0, 0, 0, 1]],
        [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.355], [0, 0, 0, 1]],
    ]
    chain = Chain.from_transforms(
        transforms, [0, 0, 0, 0, 0, 1, 0], name="Assignment 2 arm (7-DoF, RRRRRPR)"
    ).with_limits(ASSIGNMENT_LIMITS[0], ASSIGNMENT_LIMITS[1])
    q = np.array([np.pi / 4, -np.pi / 4, 0.0, -np.pi / 4, 0.0, 0.15, np.pi / 4])
    return Robot(
        name="assignment2",
        chain=chain,
        q=q,
        description="7-DoF industrial arm with one prismatic joint (joint 6)",
        source="Modelling and Control of Manipulators, University of Genoa, assignment 2, §2.1.2",
    )


Limits = tuple[list[float], list[float], list[float] | None]
"""(lower, upper, velocity or None) per joint, in q order: rad or m, rad/s or m/s."""


def _dh_robot(name: str, table: list[tuple[float, float, float, float, str]],
              convention: DHConvention, q: list[float], *, title: str, description: str,
              source: str, limits: Limits, tool: FloatArray | None = None) -> Robot:
    rows = [DHRow(a=a, alpha=alpha, d=d, theta=theta, joint=JointType(joint))
            for a, alpha, d, theta, joint in table]
    q_arr = np.array(q, dtype=np.float64)
    chain = chain_from_dh(rows, convention, name=title, tool=tool).with_limits(*limits)
    return Robot(name=name, chain=chain, q=q_arr, description=description, source=source)


_DEG = np.pi / 180


_PI = np.pi


def puma560() -> Robot:
    """Unimation Puma 560, standard DH (metres).

    Returns
    -------
    Robot
        Its chain (with its joint limits), default q, description and source.
    """
    return _dh_robot("puma560", [
        (0.0, _PI / 2, 0.0, 0.0, "revolute"),
        (0.4318, 0.0, 0.0, 0.0, "revolute"),
        (0.0203, -_PI / 2, 0.15005, 0.0, "revolute"),
        (0.0, _PI / 2, 0.4318, 0.0, "revolute"),
        (0.0, -_PI / 2, 0.0, 0.0, "revolute"),
        (0.0, 0.0, 0.0, 0.0, "revolute"),
    ], DHConvention.STANDARD, [0.0, _PI / 4, -_PI, 0.0, _PI / 4, 0.0],
        title="Puma 560", description="6-DoF Unimation Puma 560 (standard DH); q is the "
        "Robotics Toolbox's nominal pose qn (q3 = -π, its turn within the limits)",
        limits=([-160 * _DEG, -45 * _DEG, -225 * _DEG, -110 * _DEG, -100 * _DEG, -266 * _DEG],
                [160 * _DEG, 225 * _DEG, 45 * _DEG, 170 * _DEG, 100 * _DEG, 266 * _DEG], None),
        source="Corke & Armstrong-Helouvry (1995), 'A search for consensus among model "
        "parameters reported for the PUMA 560 robot'; P. Corke, Robotics, Vision and Control, "
        "Puma 560 model (mdl_puma560); joint limits: the Robotics Toolbox's Puma560 model "
        "(from Wang & Chen 1991); no velocity limits given")


def stanford_arm() -> Robot:
    """The Stanford arm (RRPRRR), standard DH (metres).

    Returns
    -------
    Robot
        Its chain (with its joint limits), default q, description and source.
    """
    return _dh_robot("stanford", [
        (0.0, -_PI / 2, 0.0, 0.0, "revolute"),
        (0.0, _PI / 2, 0.154, 0.0, "revolute"),
        (0.0, 0.0, 0.0, 0.0, "prismatic"),
        (0.0, -_PI / 2, 0.0, 0.0, "revolute"),
        (0.0, _PI / 2, 0.0, 0.0, "revolute"),
        (0.0, 0.0, 0.263, 0.0, "revolute"),
    ], DHConvention.STANDARD, [0.0, _PI / 4, 0.5, 0.0, _PI / 4, 0.0],
        title="Stanford arm", description="6-DoF Stanford arm with a prismatic third joint "
        "(standard DH)",
        limits=([-170 * _DEG, -170 * _DEG, 12 * 0.0254, -170 * _DEG, -90 * _DEG, -170 * _DEG],
                [170 * _DEG, 170 * _DEG, 50 * 0.0254, 170 * _DEG, 90 * _DEG, 170 * _DEG], None),
        source="Spong, Hutchinson & Vidyasagar, Robot Modeling and Control (2006), Table 3.4; "
        "offsets d2 = 0.154 m, d6 = 0.263 m from Paul's Stanford arm data (Corke, Robotics "
        "Toolbox, mdl_stanford); joint limits: the Robotics Toolbox's Stanford model (±170°, "
        "±90° for joint 5, 12 to 50 in for the prismatic joint); no velocity limits given")


def ur5() -> Robot:
    """Universal Robots UR5, standard DH (metres).

    Returns
    -------
    Robot
        Its chain (with its joint limits), default q, description and source.
    """
    return _dh_robot("ur5", [
        (0.0, _PI / 2, 0.089159, 0.0, "revolute"),
        (-0.425, 0.0, 0.0, 0.0, "revolute"),
        (-0.39225, 0.0, 0.0, 0.0, "revolute"),
        (0.0, _PI / 2, 0.10915, 0.0, "revolute"),
        (0.0, -_PI / 2, 0.09465, 0.0, "revolute"),
        (0.0, 0.0, 0.0823, 0.0, "revolute"),
    ], DHConvention.STANDARD, [0.0, -_PI / 2, _PI / 2, -_PI / 2, -_PI / 2, 0.0],
        title="UR5", description="6-DoF Universal Robots UR5 (standard DH)",
        limits=([-2 * _PI] * 6, [2 * _PI] * 6, [_PI] * 6),
        source="Universal Robots, 'DH parameters for calculations of kinematics and dynamics' "
        "(UR5); limits: Universal Robots' UR5 technical specifications (every joint ±360°, "
        "180°/s)")


def franka_panda() -> Robot:
    """Franka Emika Panda, modified (Craig) DH (metres), with the flange as tool frame.

    Returns
    -------
    Robot
        Its chain (with its joint limits), default q, description and source.
    """
    flange = np.eye(4)
    flange[2, 3] = 0.107
    return _dh_robot("panda", [
        (0.0, 0.0, 0.333, 0.0, "revolute"),
        (0.0, -_PI / 2, 0.0, 0.0, "revolute"),
        (0.0, _PI / 2, 0.316, 0.0, "revolute"),
        (0.0825, _PI / 2, 0.0, 0.0, "revolute"),
        (-0.0825, -_PI / 2, 0.384, 0.0, "revolute"),
        (0.0, _PI / 2, 0.0, 0.0, "revolute"),
        (0.088, _PI / 2, 0.0, 0.0, "revolute"),
    ], DHConvention.MODIFIED, [0.0, -_PI / 4, 0.0, -3 * _PI / 4, 0.0, _PI / 2, _PI / 4],
        title="Franka Emika Panda", tool=flange,
        limits=([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973],
                [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973],
                [2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100]),
        description="7-DoF Franka Emika Panda (modified DH), flange as tool frame 't'; q is "
        "the 'ready' pose",
        source="Franka Control Interface documentation, 'Robot and interface specifications: "
        "Denavit-Hartenberg parameters' and its joint position and velocity limits")


ROBOTS: dict[str, Callable[[], Robot]] = {
    "assignment2": assignment_arm,
    "puma560": puma560,
    "stanford": stanford_arm,
    "ur5": ur5,
    "panda": franka_panda,
}
"""Factories of the built-in robots, by name."""


def get_robot(name: str) -> Robot:
    """The built-in robot called ``name`` (built once, then shared: it is immutable);
    raises :class:`UnknownRobotError`.

    Parameters
    ----------
    name : str
        One of :data:`ROBOTS`.

    Returns
    -------
    Robot
        Its chain (with its published limits) and a default q.
    """
    if name not in ROBOTS:
        raise UnknownRobotError(name, sorted(ROBOTS))
    return _built(name)


@cache
def _built(name: str) -> Robot:
    return ROBOTS[name]()
