"""Built-in robots, available by name, each with its default configuration."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np

from ._types import FloatArray
from .chain import Chain
from .exceptions import KinematicsError

__all__ = ["ROBOTS", "Robot", "UnknownRobotError", "assignment_arm", "get_robot"]


class UnknownRobotError(KinematicsError):
    """No built-in robot has that name."""

    def __init__(self, name: str, valid: list[str]) -> None:
        super().__init__(f"unknown robot {name!r}; built-in robots are: {', '.join(valid)}")
        self.name = name
        self.valid = tuple(valid)


@dataclass(frozen=True, eq=False)
class Robot:
    """A named chain with its default q (radians, metres, read-only) and its data's source."""

    name: str
    chain: Chain
    q: FloatArray
    description: str
    source: str


def assignment_arm() -> Robot:
    """The 7-DoF arm of the course's second assignment (one prismatic joint, link 6).

    Zero-configuration transforms of its section 2.1.2; q of section 2.2.2 (the text once
    writes 0.015 for the prismatic joint, the printed matrices use 0.15).
    """
    transforms = [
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
    )
    q = np.array([np.pi / 4, -np.pi / 4, 0.0, -np.pi / 4, 0.0, 0.15, np.pi / 4])
    q.setflags(write=False)
    return Robot(
        name="assignment2",
        chain=chain,
        q=q,
        description="7-DoF industrial arm with one prismatic joint (joint 6)",
        source="Modelling and Control of Manipulators, University of Genoa, assignment 2, §2.1.2",
    )


ROBOTS: dict[str, Callable[[], Robot]] = {"assignment2": assignment_arm}
"""Factories of the built-in robots, by name."""


def get_robot(name: str) -> Robot:
    """The built-in robot called ``name`` (built once, then shared: it is immutable);
    raises :class:`UnknownRobotError`."""
    if name not in ROBOTS:
        raise UnknownRobotError(name, sorted(ROBOTS))
    return _built(name)


@cache
def _built(name: str) -> Robot:
    return ROBOTS[name]()
