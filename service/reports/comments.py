"""The report's comments, each generated from the numbers it comments on (never canned).

Every function takes values computed by the library and returns plain sentences; the
templates escape them.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

import kinematics as K

from .filters import angle, length, number, scientific, wrap_angle

AXES = ("x", "y", "z")
ALIGNED = 1e-9


def aligned_axis(vector: np.ndarray) -> tuple[int, bool] | None:
    """(index of the axis, positive?) when ``vector`` is ±x, ±y or ±z; else None."""
    main = int(np.argmax(np.abs(vector)))
    if abs(abs(vector[main]) - 1.0) < ALIGNED:
        return main, bool(vector[main] > 0)
    return None


def vector_text(vector: Iterable[float] | np.ndarray, unit: str = "") -> str:
    return f"({', '.join(number(float(c)) for c in vector)}){unit}"


def axis_direction(vector: np.ndarray, parent: str) -> str:
    """'the positive z-axis of frame 1' or '(0.7071, 0.7071, 0.0000) in frame 1'."""
    aligned = aligned_axis(vector)
    if aligned is None:
        return f"{vector_text(vector)} in {parent}"
    return f"the {'positive' if aligned[1] else 'negative'} {AXES[aligned[0]]}-axis of {parent}"


def axis_sentences(T: np.ndarray, child: str, parent: str) -> list[str]:
    """The assignment's description of a transform: where each axis of ``child`` points in
    ``parent`` and where its origin is."""
    sentences = []
    for k, axis in enumerate(AXES):
        column = T[:3, k]
        if aligned_axis(column) is not None:
            sentences.append(f"The {axis}-axis of {child} is aligned with "
                             f"{axis_direction(column, parent)}.")
        else:
            sentences.append(f"The {axis}-axis of {child} points along "
                             f"{axis_direction(column, parent)}.")
    p = T[:3, 3]
    nonzero = [i for i in range(3) if abs(p[i]) > ALIGNED]
    if not nonzero:
        sentences.append(f"The origin of {child} coincides with the origin of {parent}.")
    elif len(nonzero) == 1:
        i = nonzero[0]
        sign = "" if p[i] > 0 else "negative "
        sentences.append(f"The translation is along the {sign}{AXES[i]}-axis of {parent}"
                         f" by {length(abs(p[i]))} m.")
    else:
        sentences.append(f"The origin of {child} is at "
                         f"({', '.join(length(c) for c in p)}) m in {parent}.")
    return sentences


def link_motion(joint: K.JointType, index: int, zero: np.ndarray, updated: np.ndarray,
                value: float | None) -> str:
    """What joint ``index`` did to its link transform at q (Q1.2), read off the two
    matrices: the rotation between them (about z) and the move of the origin."""
    turned = float(np.linalg.norm(K.rotation_vector(zero[:3, :3].T @ updated[:3, :3])))
    moved = updated[:3, 3] - zero[:3, 3]
    if joint is K.JointType.FIXED or value is None:
        return (f"Link {index} is fixed: its transform does not depend on q and equals its "
                "zero-configuration value.")
    if joint is K.JointType.REVOLUTE:
        if abs(wrap_angle(value)) < 1e-12:
            return (f"q{index} = 0 (modulo a full turn): the transform equals its "
                    "zero-configuration value.")
        origin = ("the origin stays where it was" if np.linalg.norm(moved) < ALIGNED else
                  f"the origin moved by {scientific(float(np.linalg.norm(moved)))} m")
        return (f"Joint {index} is revolute: frame {index} is turned by {angle(value)} about its "
                f"own z-axis, so the rotation block differs from the zero configuration's by a "
                f"rotation of {number(np.degrees(turned), 2)}° and {origin}.")
    direction = zero[:3, 2]
    rotation = ("the rotation block is unchanged" if turned < ALIGNED else
                f"the rotation block turned by {number(np.degrees(turned), 2)}°")
    return (f"Joint {index} is prismatic: frame {index} slides {length(value)} m along its own "
            f"z-axis, {vector_text(direction)} in its parent, so {rotation} and the origin "
            f"moves from ({', '.join(length(c) for c in zero[:3, 3])}) to "
            f"({', '.join(length(c) for c in updated[:3, 3])}) m.")


def pose_sentences(T: np.ndarray, frame: str, reference: str) -> list[str]:
    """Where ``frame`` is in ``reference`` and which way its axes point (Q1.3)."""
    p = T[:3, 3]
    sentences = [f"The origin of {frame} is at ({', '.join(length(c) for c in p)}) m in "
                 f"{reference}, {length(float(np.linalg.norm(p)))} m from its origin."]
    for k, axis in enumerate(AXES):
        sentences.append(f"Its {axis}-axis points along {axis_direction(T[:3, k], reference)}.")
    return sentences


def joint_list(names: Sequence[str]) -> str:
    """'joints 1, 3 and 5'."""
    names = list(names)
    if len(names) == 1:
        return f"joint {names[0]}"
    return f"joints {', '.join(names[:-1])} and {names[-1]}"


def column_sentences(chain: K.Chain, J: np.ndarray) -> list[str]:
    """What each column of the end-effector Jacobian means, with its numbers (Q1.4)."""
    sentences = []
    for col, joint in enumerate(chain.moving_joint_types):
        w, v = J[:3, col], J[3:, col]
        name = chain.joint_names[col]
        if joint is K.JointType.PRISMATIC:
            sentences.append(
                f"q{col + 1} (joint {name}, prismatic): at 1 m/s the end-effector does not turn "
                f"(angular part {vector_text(w)}) and its origin moves at 1 m/s along the "
                f"joint axis {vector_text(v)}.")
        else:
            sentences.append(
                f"q{col + 1} (joint {name}, revolute): at 1 rad/s the end-effector turns about "
                f"the joint axis {vector_text(w)} and its origin moves at "
                f"{number(float(np.linalg.norm(v)))} m/s along {vector_text(v)} m/s.")
    return sentences


def analysis_sentences(analysis: K.Analysis, where: str) -> list[str]:
    """Rank, singular values, manipulability and the joints whose axes meet (Q1.4)."""
    sigma = ", ".join(number(float(s)) for s in analysis.singular_values)
    rows = len(analysis.rows)
    sentences = [f"{where.capitalize()}, the singular values of J are {sigma}; its rank is "
                 f"{analysis.rank} (singular values above {scientific(analysis.tolerance)})"
                 f" and its manipulability, the square root of det(J J^T), is "
                 f"{number(analysis.manipulability['all'])}."]
    for group in analysis.coincident:
        sentences.append(f"{joint_list(group).capitalize()} have identical columns {where}: "
                         "they produce the same end-effector twist (revolute joints whose "
                         "axes lie on one line), so only the sum of their velocities matters.")
    coincident = {frozenset(g) for g in analysis.coincident}
    for group in analysis.parallel:
        if frozenset(group) not in coincident:
            sentences.append(f"The axes of {joint_list(group)} are parallel {where}.")
    if analysis.singular:
        lost = "; ".join(vector_text(d) for d in analysis.lost_directions)
        sentences.append(
            f"J is rank-deficient {where} (rank {analysis.rank}, less than "
            f"{min(rows, analysis.joint_count)}): the arm is at a singular configuration. "
            f"No joint velocity moves the end-effector along {lost} (twist directions, "
            "rows wx wy wz vx vy vz), and near it some joint velocities grow without bound "
            "for a finite end-effector velocity.")
    elif analysis.joint_count > analysis.rank:
        sentences.append(
            f"J has full rank {analysis.rank} {where}: the end-effector can move in every "
            f"direction, and the {analysis.joint_count} joints leave a "
            f"{analysis.joint_count - analysis.rank}-dimensional null space (joint motions "
            "that do not move the end-effector).")
    else:
        sentences.append(f"J has full rank {analysis.rank} {where}.")
    return sentences
