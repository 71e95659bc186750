"""Checks of a sampled trajectory against joint position, velocity and acceleration limits:
the first violation, located."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._types import ArrayLike, FloatArray
from ..chain import Chain, joint_velocity_limits, position_bounds
from ..exceptions import ArgumentError
from .joint import Trajectory

__all__ = ["LIMIT_TOLERANCE", "Violation", "check_limits"]

LIMIT_TOLERANCE = 1e-9
"""A value beyond its limit by at most this (relative to the limit, at least absolute) is
within it: rounding, not a violation."""

Quantity = Literal["position", "velocity", "acceleration"]


@dataclass(frozen=True)
class Violation:
    """The first sample where a joint leaves its limits: ``index`` of the sample, its time
    ``t`` (s), the ``joint`` (index in q) and its name, the ``quantity``, its ``value`` and
    the ``limit`` it passed (rad, rad/s, rad/s² or m, m/s, m/s²; signed for a position)."""

    index: int
    t: float
    joint: int
    joint_name: str
    quantity: Quantity
    value: float
    limit: float

    def message(self) -> str:
        """One sentence for a user."""
        return (f"joint {self.joint_name} {self.quantity} {self.value:.6g} passes its limit "
                f"{self.limit:.6g} at sample {self.index} (t = {self.t:.6g} s)")


def check_limits(chain: Chain, trajectory: Trajectory, *, limits: ArrayLike | None = None,
                 velocity_limits: ArrayLike | None = None,
                 acceleration_limits: ArrayLike | None = None) -> Violation | None:
    """The first violation of the joint limits along ``trajectory``, or None: positions
    within ``limits`` [lower, upper] (default: the chain's), speeds within
    ``velocity_limits`` (dof,; default: the chain's, where it has them) and accelerations
    within ``acceleration_limits`` (dof,; the chains hold none: not checked unless given).
    The earliest sample first; within one, position before velocity before acceleration,
    then the first joint.

    Parameters
    ----------
    chain : Chain
        The serial chain.
    trajectory : Trajectory
        Samples (N, dof).
    limits : array_like, shape (2, dof), optional
        [lower, upper], rad or m.
    velocity_limits : array_like, shape (dof,), optional
        rad/s or m/s (inf: none).
    acceleration_limits : array_like, shape (dof,), optional
        rad/s² or m/s² (inf: none).

    Returns
    -------
    Violation or None
    """
    if trajectory.q.shape[1:] != (chain.dof,):
        raise ArgumentError(f"trajectory: {trajectory.q.shape[-1]} joints for a chain of "
                            f"{chain.dof}", location=("trajectory",))
    lower, upper = position_bounds(chain, limits)
    speed = (joint_velocity_limits(chain) if velocity_limits is None
             else _bounds(velocity_limits, chain.dof, "velocity_limits"))
    accel = None if acceleration_limits is None else _bounds(
        acceleration_limits, chain.dof, "acceleration_limits")
    found: list[tuple[int, int, int, float, float]] = []  # (sample, order, joint, value, limit)
    for order, (values, low, high) in enumerate([
            (trajectory.q, lower, upper),
            (trajectory.qd, None if speed is None else -speed, speed),
            (trajectory.qdd, None if accel is None else -accel, accel)]):
        if low is None or high is None:
            continue
        below, above = _beyond(values, low, -1), _beyond(values, high, 1)
        for side, bound in ((below, low), (above, high)):
            if side.any():
                sample, joint = np.argwhere(side)[0]
                found.append((int(sample), order, int(joint), float(values[sample, joint]),
                              float(bound[joint])))
    if not found:
        return None
    sample, order, joint, value, limit = min(found)
    quantity: Quantity = ("position", "velocity", "acceleration")[order]
    return Violation(index=sample, t=float(trajectory.t[sample]), joint=joint,
                     joint_name=chain.joint_names[joint], quantity=quantity, value=value,
                     limit=limit)


def _bounds(values: ArrayLike, dof: int, name: str) -> FloatArray:
    arr = np.asarray(values, dtype=np.float64)
    if arr.shape != (dof,) or np.any(np.isnan(arr)) or np.any(arr < 0):
        raise ArgumentError(f"{name}: expected {dof} non-negative values (inf: none)",
                            location=(name,))
    return arr


def _beyond(values: FloatArray, bound: FloatArray, sign: int) -> np.ndarray:
    """Where ``values`` pass ``bound`` (upward for ``sign`` 1, downward for −1) by more than
    :data:`LIMIT_TOLERANCE`."""
    slack = LIMIT_TOLERANCE * np.maximum(np.abs(bound), 1.0)
    with np.errstate(invalid="ignore"):  # an infinite bound: never passed
        return np.asarray(sign * (values - bound) > slack)
