"""Everything a report template shows, computed from the chain and q (never typed by hand)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

import kinematics as K

from .figure import Figure, build_figure
from .filters import angle, length, number

AXES = ("x", "y", "z")
_ALIGNED = 1e-9


@dataclass(frozen=True)
class ReportInput:
    """What to report on: a chain, q, and the frame pair of the frame-to-frame transform."""

    chain: K.Chain
    q: np.ndarray
    frame: str | int | None = None  # c in aTc; default "3"
    wrt: str | int | None = None  # a in aTc; default "5"
    title: str | None = None


def frame_label(chain: K.Chain, index: int) -> str:
    """'the base frame' or 'frame 3'."""
    return "the base frame" if index == 0 else f"frame {chain.frame_names[index]}"


def aligned_axis(vector: np.ndarray) -> tuple[int, bool] | None:
    """(index of the axis, positive?) when ``vector`` is ±x, ±y or ±z; else None."""
    main = int(np.argmax(np.abs(vector)))
    if abs(abs(vector[main]) - 1.0) < _ALIGNED:
        return main, bool(vector[main] > 0)
    return None


def axis_sentences(chain: K.Chain, j: int) -> list[str]:
    """The assignment's hand-written description of iTj_0, generated from its numbers."""
    T = chain.zero_transforms[j - 1]
    child, parent = f"frame {chain.frame_names[j]}", frame_label(chain, j - 1)
    sentences = []
    for k, axis in enumerate(AXES):
        column = T[:3, k]
        aligned = aligned_axis(column)
        if aligned is not None:
            sign = "positive" if aligned[1] else "negative"
            sentences.append(f"The {axis}-axis of {child} is aligned with the {sign} "
                             f"{AXES[aligned[0]]}-axis of {parent}.")
        else:
            vector = ", ".join(number(c) for c in column)
            sentences.append(f"The {axis}-axis of {child} points along ({vector}) in {parent}.")
    p = T[:3, 3]
    nonzero = [i for i in range(3) if abs(p[i]) > _ALIGNED]
    if not nonzero:
        sentences.append(f"The origin of {child} coincides with the origin of {parent}.")
    elif len(nonzero) == 1:
        i = nonzero[0]
        sign = "" if p[i] > 0 else "negative "
        sentences.append(f"The translation is along the {sign}{AXES[i]}-axis of {parent}"
                         f" by {length(abs(p[i]))} m.")
    else:
        vector = ", ".join(length(c) for c in p)
        sentences.append(f"The origin of {child} is at ({vector}) m in {parent}.")
    return sentences


def joint_axis(chain: K.Chain, j: int) -> str:
    """Joint j's axis (z of frame j) in frame j-1, e.g. '+y of frame 1'."""
    column = chain.zero_transforms[j - 1][:3, 2]
    aligned = aligned_axis(column)
    if aligned is not None:
        return f"{'+' if aligned[1] else '-'}{AXES[aligned[0]]} of {chain.frame_names[j - 1]}"
    return f"({', '.join(number(c) for c in column)}) in {chain.frame_names[j - 1]}"


def default_pair(chain: K.Chain) -> tuple[int, int]:
    """(c, a) of the frame-to-frame transform: the assignment's 5T3 where the chain has those
    frames, else the first link frame with respect to the last one."""
    names = chain.frame_names
    if "3" in names and "5" in names:
        return names.index("3"), names.index("5")
    return min(1, chain.n_links), chain.n_links


def build_context(request: ReportInput) -> dict[str, Any]:
    """The template context. Matrices are nested lists of floats; text is not yet escaped."""
    chain = request.chain
    q = K.check_chain_configuration(chain, request.q)
    if q.ndim != 1:
        raise K.JointCountError("a report takes one configuration", expected=chain.dof,
                                got=q.shape)
    c_default, a_default = default_pair(chain)
    c = c_default if request.frame is None else chain.frame_index(request.frame)
    a = a_default if request.wrt is None else chain.frame_index(request.wrt)
    kin = K.forward_kinematics(chain, q, jacobian_of=chain.n_links)
    names = list(chain.frame_names)
    q_of = {link: float(q[col]) for col, link in enumerate(chain.moving_links)}
    links = []
    for j in range(1, chain.n_links + 1):
        joint = chain.joint_types[j - 1]
        value = q_of.get(j)
        links.append({
            "index": j,
            "name": names[j],
            "parent": names[j - 1],
            "joint": joint.value,
            "code": joint.course_code,
            "axis": joint_axis(chain, j),
            "q": value,
            "q_text": None if value is None else (
                angle(value) if joint is K.JointType.REVOLUTE else f"{number(value)} m"),
            "zero": chain.zero_transforms[j - 1].tolist(),
            "updated": kin.link_transforms[j - 1].tolist(),
            "sentences": axis_sentences(chain, j),
        })
    J = kin.jacobian()
    fd_error = float(np.abs(J - K.numerical_jacobian(chain, q)).max())
    figure: Figure = build_figure(kin.base_transforms, names)
    return {
        "title": request.title or chain.name or "Serial manipulator",
        "n_links": chain.n_links,
        "dof": chain.dof,
        "base": names[0],
        "end": names[-1],
        "links": links,
        "joint_codes": [link["code"] for link in links],
        "q": [float(v) for v in q],
        "bTe": kin.pose(chain.n_links).tolist(),
        "pair": {"frame": names[c], "wrt": names[a],
                 "T": kin.transform(c, a).tolist()},
        "jacobian": {
            "matrix": J.tolist(),
            "rows": list(K.row_labels()),
            "columns": list(chain.joint_names),
            "fd_error": fd_error,
            "fd_error_text": f"{fd_error:.1e}",
        },
        "figure": figure,
    }
