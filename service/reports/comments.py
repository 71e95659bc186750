"""The report's comments, each generated from the numbers it comments on (never canned).

Every function takes values computed by the library and returns sentences whose symbols and
signed numbers are marked as math (:func:`.prose.math`); each template sets them in its
format (LaTeX, Markdown, Typst).
"""

from __future__ import annotations

import math as _m
from collections.abc import Iterable, Sequence

import numpy as np

import kinematics as K
from service.reports.filters import length, number, wrap_angle
from service.reports.prose import math

AXES = ("x", "y", "z")
ROW_SYMBOLS = {"wx": r"\omega_x", "wy": r"\omega_y", "wz": r"\omega_z",
               "vx": "v_x", "vy": "v_y", "vz": "v_z"}
ALIGNED = 1e-9


def aligned_axis(vector: np.ndarray) -> tuple[int, bool] | None:
    """(index of the axis, positive?) when ``vector`` is ±x, ±y or ±z; else None."""
    main = int(np.argmax(np.abs(vector)))
    if abs(abs(vector[main]) - 1.0) < ALIGNED:
        return main, bool(vector[main] > 0)
    return None


def vector_text(vector: Iterable[float] | np.ndarray) -> str:
    """A direction or twist as math: ``(0.7071, -0.7071, 0.0000)``."""
    return math(f"({', '.join(number(float(c)) for c in vector)})")


def position_text(vector: Iterable[float] | np.ndarray) -> str:
    """A position as math, one precision for all its coordinates (a length's: 3 decimals, or
    4 where one needs the 4th), then its unit: ``(0.000, 0.095, 0.100) m``."""
    values = [float(c) for c in vector]
    decimals = 4 if any(len(length(v).rpartition(".")[2]) == 4 for v in values) else 3
    return math(f"({', '.join(number(v, decimals) for v in values)})") + " m"


def axis_name(index: int) -> str:
    """``$z$-axis``."""
    return f"{math(AXES[index])}-axis"


def signed(value: float, decimals: int = 4) -> str:
    """A number as math, so that a negative one has a real minus sign."""
    return math(number(value, decimals))


def metres(value: float) -> str:
    """A length as math, then ``m``."""
    return f"{math(length(value))} m"


DEGREE = r"^\circ"


def _degrees(value: float) -> str:
    return math(number(_m.degrees(value), 2) + DEGREE)


def angle(value: float) -> str:
    """Radians and degrees as math, ``0.7854 rad (45.00°)``; outside (-pi, pi] the wrapped
    angle too: ``7.0000 rad (401.07°, i.e. 0.7168 rad = 41.07°)``."""
    text = f"{signed(value)} rad ({_degrees(value)}"
    wrapped = wrap_angle(value)
    if abs(wrapped - value) > 1e-12:
        text += f", i.e. {signed(wrapped)} rad = {_degrees(wrapped)}"
    return text + ")"


def scientific(value: float) -> str:
    """Two significant digits as math: ``3.1 \\times 10^{-10}`` (``0`` for zero)."""
    if not _m.isfinite(value):
        return str(value)
    if value == 0:
        return math("0")
    mantissa, exponent = f"{value:.1e}".split("e")
    return math(f"{mantissa} \\times 10^{{{int(exponent)}}}")


def axis_direction(vector: np.ndarray, parent: str) -> str:
    """'the positive $z$-axis of frame 1' or '$(0.7071, 0.7071, 0.0000)$ in frame 1'."""
    aligned = aligned_axis(vector)
    if aligned is None:
        return f"{vector_text(vector)} in {parent}"
    return f"the {'positive' if aligned[1] else 'negative'} {axis_name(aligned[0])} of {parent}"


def axis_sentences(T: np.ndarray, child: str, parent: str) -> list[str]:
    """The assignment's description of a transform: where each axis of ``child`` points in
    ``parent`` and where its origin is."""
    sentences = []
    for k in range(3):
        column = T[:3, k]
        verb = "is aligned with" if aligned_axis(column) is not None else "points along"
        sentences.append(f"The {axis_name(k)} of {child} {verb} "
                         f"{axis_direction(column, parent)}.")
    p = T[:3, 3]
    nonzero = [i for i in range(3) if abs(p[i]) > ALIGNED]
    if not nonzero:
        sentences.append(f"The origin of {child} coincides with the origin of {parent}.")
    elif len(nonzero) == 1:
        i = nonzero[0]
        sign = "" if p[i] > 0 else "negative "
        sentences.append(f"The translation is along the {sign}{axis_name(i)} of {parent}"
                         f" by {metres(abs(p[i]))}.")
    else:
        sentences.append(f"The origin of {child} is at {position_text(p)} in {parent}.")
    return sentences


def link_motion(joint: K.JointType, index: int, zero: np.ndarray, updated: np.ndarray,
                value: float | None) -> str:
    """What joint ``index`` did to its link transform at q (Q1.2), read off the two
    matrices: the rotation between them (about z) and the move of the origin."""
    turned = float(np.linalg.norm(K.rotation_vector(zero[:3, :3].T @ updated[:3, :3])))
    moved = updated[:3, 3] - zero[:3, 3]
    if joint is K.JointType.FIXED or value is None:
        return (f"Link {index} is fixed: its transform does not depend on {math('q')} and "
                "equals its zero-configuration value.")
    if joint is K.JointType.REVOLUTE:
        if abs(wrap_angle(value)) < 1e-12:
            return (f"{math(f'q_{{{index}}} = 0')} (modulo a full turn): the transform equals "
                    "its zero-configuration value.")
        origin = ("the origin stays where it was" if np.linalg.norm(moved) < ALIGNED else
                  f"the origin moved by {scientific(float(np.linalg.norm(moved)))} m")
        return (f"Joint {index} is revolute: frame {index} is turned by {angle(value)} about its "
                f"own {axis_name(2)}, so the rotation block differs from that of the zero "
                f"configuration by a rotation of {_degrees(turned)} and {origin}.")
    rotation = ("the rotation block is unchanged" if turned < ALIGNED else
                f"the rotation block turned by {_degrees(turned)}")
    return (f"Joint {index} is prismatic: frame {index} slides {metres(value)} along its own "
            f"{axis_name(2)}, {vector_text(zero[:3, 2])} in its parent, so {rotation} and the "
            f"origin moves from {position_text(zero[:3, 3])[:-2]} to "
            f"{position_text(updated[:3, 3])}.")


def pose_sentences(T: np.ndarray, frame: str, reference: str) -> list[str]:
    """Where ``frame`` is in ``reference`` and which way its axes point (Q1.3)."""
    p = T[:3, 3]
    sentences = [f"The origin of {frame} is at {position_text(p)} in {reference}, "
                 f"{metres(float(np.linalg.norm(p)))} from its origin."]
    for k in range(3):
        sentences.append(f"Its {axis_name(k)} points along "
                         f"{axis_direction(T[:3, k], reference)}.")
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
        name, q = chain.joint_names[col], math(f"q_{{{col + 1}}}")
        if joint is K.JointType.PRISMATIC:
            sentences.append(
                f"{q} (joint {name}, prismatic): at 1 m/s the end-effector does not turn "
                f"(angular part {vector_text(w)}) and its origin moves at 1 m/s along the "
                f"joint axis {vector_text(v)}.")
        else:
            speed = number(float(np.linalg.norm(v)))
            moves = ("its origin does not move (zero linear velocity: the joint axis passes "
                     "through it)" if float(speed) == 0 else
                     f"its origin moves at {math(speed)} m/s along {vector_text(v)} m/s")
            sentences.append(
                f"{q} (joint {name}, revolute): at 1 rad/s the end-effector turns about "
                f"the joint axis {vector_text(w)} and {moves}.")
    return sentences


def _base_axis(vector: np.ndarray) -> str:
    """'the $y$-axis of the base' for ±y, else the direction as math on the base axes."""
    aligned = aligned_axis(vector / np.linalg.norm(vector))
    if aligned is None:
        return f"the direction {vector_text(vector / np.linalg.norm(vector))} of the base axes"
    return f"the {axis_name(aligned[0])} of the base"


def lost_direction(direction: np.ndarray) -> str:
    """A twist direction ``[w; v]`` that J cannot produce, in words: 'cannot translate along
    the $y$-axis of the base', 'cannot turn about …', or both combined."""
    w, v = direction[:3], direction[3:]
    turning, sliding = np.linalg.norm(w) > ALIGNED, np.linalg.norm(v) > ALIGNED
    if turning and sliding:
        return (f"cannot turn about {_base_axis(w)} while translating along {_base_axis(v)} "
                f"in the ratio of the twist direction {vector_text(direction)}")
    if turning:
        return f"cannot turn about {_base_axis(w)}"
    return f"cannot translate along {_base_axis(v)}"


def _any_of(vectors: list[str]) -> str:
    """'(…)', or 'any combination of (…) and (…)'."""
    if len(vectors) == 1:
        return vectors[0]
    return f"any combination of {', '.join(vectors[:-1])} and {vectors[-1]}"


def analysis_sentences(analysis: K.Analysis, where: str) -> list[str]:
    """Rank, singular values, manipulability and the joints whose axes meet (Q1.4)."""
    sigma = math(", ".join(number(float(s)) for s in analysis.singular_values))
    rows = len(analysis.rows)
    J, manipulability = math("J"), math(r"\sqrt{\det(J J^\top)}")
    sentences = [f"{where.capitalize()}, the singular values of {J} are {sigma}; its rank is "
                 f"{analysis.rank} (singular values above {scientific(analysis.tolerance)})"
                 f" and its manipulability, {manipulability}, is "
                 f"{math(number(analysis.manipulability['all']))}."]
    for group in analysis.coincident:
        sentences.append(f"{joint_list(group).capitalize()} have identical columns {where}: "
                         "they produce the same end-effector twist (revolute joints whose "
                         "axes lie on one line), so only the sum of their velocities matters.")
    coincident = {frozenset(g) for g in analysis.coincident}
    for group in analysis.parallel:
        if frozenset(group) not in coincident:
            sentences.append(f"The axes of {joint_list(group)} are parallel {where}.")
    if analysis.singular:
        lost = "; ".join(lost_direction(np.asarray(d)) for d in analysis.lost_directions)
        rows_text = math(", ".join(ROW_SYMBOLS[r] for r in analysis.rows))
        sentences.append(
            f"{J} is rank-deficient {where} (rank {analysis.rank}, less than "
            f"{min(rows, analysis.joint_count)}): the arm is at a singular configuration. "
            f"The end-effector {lost}: no joint velocity gives a twist along "
            f"{_any_of([vector_text(d) for d in analysis.lost_directions])} (rows "
            f"{rows_text}), and near it some joint velocities grow without bound for a "
            "finite end-effector velocity.")
    elif analysis.joint_count > analysis.rank:
        sentences.append(
            f"{J} has full rank {analysis.rank} {where}: the end-effector can move in every "
            f"direction, and the {analysis.joint_count} joints leave a "
            f"{analysis.joint_count - analysis.rank}-dimensional null space (joint motions "
            "that do not move the end-effector).")
    else:
        sentences.append(f"{J} has full rank {analysis.rank} {where}.")
    return sentences


def check_sentences(verdict: K.Verdict) -> list[str]:
    """What the check of one answer found: its verdict, by how much, and the mistake."""
    precision = scientific(verdict.tolerance)
    if verdict.correct:
        return [f"Correct: every entry is within {precision} of the model's (the precision "
                f"it is printed to); the largest difference is "
                f"{scientific(verdict.max_difference)}."]
    count = len(verdict.differing)
    entries = ", ".join(math(f"({i + 1}, {j + 1})") for i, j in verdict.differing[:8])
    more = f" and {count - 8} more" if count > 8 else ""
    sentences = [f"Wrong: {count} {'entry differs' if count == 1 else 'entries differ'} from "
                 f"the model's by more than {precision}, by up to "
                 f"{signed(verdict.max_difference)} (entries {entries}{more}, row and column "
                 "from 1)."]
    if verdict.diagnosis is None:
        sentences.append("None of the usual mistakes explains it (transposed rotation, "
                         "inverse, degrees for radians, joint motion on the wrong side, a "
                         "joint's type or sign, the product's order, the Jacobian's rows, "
                         "axes, columns, or another frame): recompute it step by step.")
    else:
        sentences.append(f"The mistake: {verdict.diagnosis.message}.")
    return sentences
