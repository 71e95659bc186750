"""Check my answers: a student's matrices against the model's, each mistake named.

Every wrong answer is built here from its mistake's definition, with this file's own numpy
(the plain formulas of ``numpy_reference``, the printed matrices of the assignment), rounded to
4 decimals as MATLAB's ``format short`` prints it, and must be diagnosed as that mistake and
no other. MATLAB and Octave text is written out by hand, as those programs print it.
"""

from __future__ import annotations

import numpy as np
import pytest

import kinematics as K

from ..reference import PRINTED_5T3, PRINTED_UPDATED, PRINTED_bTe
from .numpy_reference import joint_motion, reference

ARM = K.assignment_arm()
CHAIN, Q = ARM.chain, ARM.q


def printed(M: np.ndarray) -> K.PrintedMatrix:
    """As a student copies it from ``format short``: 4 decimals."""
    return K.printed_matrix(np.round(np.asarray(M, dtype=float), 4).tolist())


def poses_of(links: list[np.ndarray], reverse: bool = False) -> list[np.ndarray]:
    poses = [np.eye(4)]
    for A in links:
        poses.append(A @ poses[-1] if reverse else poses[-1] @ A)
    return poses


def links_at(q: np.ndarray, *, left: bool = False) -> list[np.ndarray]:
    """iTj_0 · M(q_j), or M(q_j) · iTj_0 with ``left``."""
    return [joint_motion(link.joint, value) @ link.transform if left
            else link.transform @ joint_motion(link.joint, value)
            for link, value in zip(CHAIN.links, q, strict=True)]


def rigid_inverse(T: np.ndarray) -> np.ndarray:
    inverse = np.eye(4)
    inverse[:3, :3], inverse[:3, 3] = T[:3, :3].T, -T[:3, :3].T @ T[:3, 3]
    return inverse


def jacobian_of(poses: list[np.ndarray], k: int = 7) -> np.ndarray:
    """Columns [z_j; z_j x (r_k - r_j)] (revolute) and [0; z_j] (joint 6, prismatic)."""
    J = np.zeros((6, 7))
    for j in range(1, k + 1):
        z, r = poses[j][:3, 2], poses[j][:3, 3]
        if j == 6:
            J[3:, j - 1] = z
        else:
            J[:3, j - 1], J[3:, j - 1] = z, np.cross(z, poses[k][:3, 3] - r)
    return J


_, POSES, JACOBIANS = reference(CHAIN, Q)
BTE, J = POSES[7], JACOBIANS[7]
T53 = rigid_inverse(POSES[5]) @ POSES[3]


def bte(value: np.ndarray) -> K.Answer:
    return K.Answer("bTe", "transform", printed(value), frame="e")


def jac(value: np.ndarray) -> K.Answer:
    return K.Answer("J", "jacobian", printed(value), frame="e")


def transposed(T: np.ndarray) -> np.ndarray:
    wrong = T.copy()
    wrong[:3, :3] = T[:3, :3].T
    return wrong


def with_revolute_q(convert) -> np.ndarray:
    q = Q.copy()
    q[[0, 1, 2, 3, 4, 6]] = convert(q[[0, 1, 2, 3, 4, 6]])
    return q


def joint_six_revolute() -> np.ndarray:
    links = list(CHAIN.links)
    links[5] = K.Link(links[5].transform, "revolute", name=links[5].name)
    return reference(K.Chain(links=tuple(links)), Q)[1][7]


def q_negated(column: int) -> np.ndarray:
    q = Q.copy()
    q[column] = -q[column]
    return q


def frame_axes(M: np.ndarray) -> np.ndarray:
    R = BTE[:3, :3]
    return np.vstack([R.T @ M[:3], R.T @ M[3:]])


def column_negated(column: int) -> np.ndarray:
    wrong = J.copy()
    wrong[:, column] = -wrong[:, column]
    return wrong


CASES = {  # code: (the wrong answer, the joint or frame the diagnosis names)
    "transposed_rotation": (bte(transposed(np.array(PRINTED_bTe))), None),
    "inverse": (K.Answer("5T3", "transform", printed(rigid_inverse(T53)), frame="3", wrt="5"),
                None),
    "degrees_as_radians": (bte(poses_of(links_at(with_revolute_q(np.degrees)))[7]), None),
    "radians_as_degrees": (bte(poses_of(links_at(with_revolute_q(np.radians)))[7]), None),
    "q_on_wrong_side": (bte(poses_of(links_at(Q, left=True))[7]), None),
    "joint_type": (bte(joint_six_revolute()), "6"),
    "joint_sign": (bte(poses_of(links_at(q_negated(1)))[7]), "2"),
    "reversed_product": (bte(poses_of(links_at(Q), reverse=True)[7]), None),
    "rows_swapped": (jac(np.vstack([J[3:], J[:3]])), None),
    "wrong_projection": (jac(frame_axes(J)), None),
    "column_sign": (jac(column_negated(0)), "1"),
    "columns_permuted": (jac(J[:, [0, 2, 1, 3, 4, 5, 6]]), None),
    "other_frame": (bte(POSES[6]), "6"),
}


def test_every_code_has_a_case_and_the_order_is_the_documented_one():
    codes = list(CASES)
    codes.insert(codes.index("q_on_wrong_side"), "prismatic_along_parent_axis")
    assert [code for code, _ in K.answers.MISTAKES] == codes


def test_a_prismatic_joint_moved_along_its_parents_z_is_named_where_its_link_turns_z():
    """Tz(q)·iTj_0 for the prismatic joint only: invisible on the course arm (its link 6
    keeps z where it was), named on a chain whose prismatic link turns z."""
    tilted = np.eye(4)
    tilted[:3, :3] = np.array([[1, 0, 0], [0, np.cos(0.6), -np.sin(0.6)],
                               [0, np.sin(0.6), np.cos(0.6)]])  # Rx(0.6)
    tilted[:3, 3] = [0.1, 0.2, 0.3]
    chain = K.Chain.from_transforms([np.eye(4), tilted], [0, 1])
    q = np.array([0.4, 0.25])
    Rz = joint_motion(K.JointType.REVOLUTE, q[0])
    Tz = joint_motion(K.JointType.PRISMATIC, q[1])
    wrong = Rz @ Tz @ tilted  # bT1 · (Tz(q2) · 1T2_0)
    for answer in (K.Answer("bTe", "transform", printed(wrong), frame="e"),
                   K.Answer("1T2", "link_transform", printed(Tz @ tilted), link=2)):
        verdict = K.check_answer(chain, q, answer)
        assert not verdict.correct
        assert verdict.diagnosis is not None
        assert verdict.diagnosis.code == "prismatic_along_parent_axis"
    arm_links = links_at(Q)
    arm_links[5] = joint_motion(K.JointType.PRISMATIC, Q[5]) @ CHAIN.links[5].transform
    assert K.check_answer(CHAIN, Q, bte(poses_of(arm_links)[7])).correct


@pytest.mark.parametrize("code", list(CASES))
def test_each_mistake_is_named_and_no_other(code):
    answer, named = CASES[code]
    verdict = K.check_answer(CHAIN, Q, answer)
    assert not verdict.correct and verdict.differing
    assert verdict.diagnosis is not None, code
    assert verdict.diagnosis.code == code, verdict.diagnosis
    if named is not None:
        assert named in (verdict.diagnosis.joint, verdict.diagnosis.frame), verdict.diagnosis


def test_a_mistake_in_every_joint_at_once_is_named():
    """Rz(-q) in every revolute joint; every prismatic joint taken as revolute (on a chain of
    two: the course arm has one)."""
    verdict = K.check_answer(CHAIN, Q, bte(poses_of(links_at(with_revolute_q(np.negative)))[7]))
    assert verdict.diagnosis is not None and verdict.diagnosis.code == "joint_sign"
    assert verdict.diagnosis.joint is None and "every revolute joint" in verdict.diagnosis.message
    slide = np.eye(4)
    slide[:3, 3] = [0.2, 0.0, 0.1]
    chain = K.Chain.from_transforms([slide, slide], [1, 1])
    q = np.array([0.3, 0.4])
    turned = [T @ joint_motion(K.JointType.REVOLUTE, value) for T, value in zip(
        chain.zero_transforms, q, strict=True)]
    verdict = K.check_answer(chain, q, K.Answer("bTe", "transform", printed(
        poses_of(turned)[2]), frame="e"))
    assert verdict.diagnosis is not None and verdict.diagnosis.code == "joint_type"
    assert "every prismatic joint" in verdict.diagnosis.message


def test_the_printed_matrices_check_clean():
    answers = [K.Answer("bTe", "transform", K.printed_matrix(PRINTED_bTe)),
               K.Answer("5T3", "transform", K.printed_matrix(PRINTED_5T3), frame="3", wrt="5"),
               *(K.Answer(f"{j - 1}T{j}", "link_transform", K.printed_matrix(M), link=j)
                 for j, M in enumerate(PRINTED_UPDATED, start=1)),
               K.Answer("J", "jacobian", printed(J))]
    verdicts = K.check_answers(CHAIN, Q, answers)
    assert all(v.correct for v in verdicts), [(v.name, v.max_difference) for v in verdicts]
    assert all(v.tolerance == pytest.approx(5e-5) for v in verdicts)


def test_a_wrong_link_transform_and_the_zero_configuration():
    T0 = CHAIN.links[1].transform  # 1T2_0, as the chain defines it
    right = K.check_answer(CHAIN, Q, K.Answer("1T2", "link_transform", printed(T0), link=2,
                                              at="zero"))
    assert right.correct
    moved = joint_motion(K.JointType.REVOLUTE, Q[1]) @ T0  # Rz(q2) · 1T2_0
    verdict = K.check_answer(CHAIN, Q, K.Answer("1T2", "link_transform", printed(moved),
                                                link=2))
    assert verdict.diagnosis is not None and verdict.diagnosis.code == "q_on_wrong_side"
    neighbour = K.check_answer(CHAIN, Q, K.Answer("1T2", "link_transform",
                                                  K.printed_matrix(PRINTED_UPDATED[2]), link=2))
    assert neighbour.diagnosis is not None and neighbour.diagnosis.code == "other_frame"
    assert neighbour.diagnosis.link == 3


def test_a_mistake_no_listed_one_explains():
    wrong = np.array(PRINTED_bTe)
    wrong[0, 3] += 0.3
    verdict = K.check_answer(CHAIN, Q, bte(wrong))
    assert not verdict.correct and verdict.diagnosis is None
    assert verdict.differing == [(0, 3)]
    assert verdict.max_difference == pytest.approx(0.3, abs=1e-4)


def test_tolerance_follows_the_printed_precision():
    one_unit_off = np.array(PRINTED_bTe)
    one_unit_off[0, 3] = -0.7040  # the exact -0.703939 rounds to -0.7039
    verdict = K.check_answer(CHAIN, Q, K.Answer("bTe", "transform",
                                                K.printed_matrix(one_unit_off.tolist())))
    assert not verdict.correct and verdict.differing == [(0, 3)]
    text = "\n".join(" ".join(f"{v:.2f}" for v in row) for row in BTE)  # 2 decimals
    answer = K.Answer("bTe", "transform", K.parse_matrix_text(text))
    assert answer.value.resolution == pytest.approx(5e-3)
    assert K.check_answer(CHAIN, Q, answer).correct
    off = np.array(BTE)
    off[1, 3] += 2e-4  # beyond 4 decimals' precision
    assert not K.check_answer(CHAIN, Q, K.Answer("bTe", "transform", printed(off))).correct


# ---- MATLAB and Octave text, as they print it -------------------------------------------------

BTE_DISPLAY = """
>> bTe = getTransformWrtBase(7)

bTe =

   -0.5000   -0.5000   -0.7071   -0.7039
    0.5000    0.5000   -0.7071   -0.7039
    0.7071   -0.7071         0    0.5155
         0         0         0    1.0000

"""
BTE_DISP = """   -0.5000   -0.5000   -0.7071   -0.7039
    0.5000    0.5000   -0.7071   -0.7039
    0.7071   -0.7071         0    0.5155
         0         0         0    1.0000
"""
BTE_LONG_G = """ans =

                      -0.5                      -0.5        -0.707106781186548        -0.703939212924651
                       0.5                       0.5        -0.707106781186547         -0.70393921292465
         0.707106781186548        -0.707106781186547      1.79380389039135e-16         0.515520382004283
                         0                         0                         0                         1
"""  # noqa: E501 (as MATLAB prints it)
BTE_LONG = """format long
bTe =

  -0.500000000000000  -0.500000000000000  -0.707106781186548  -0.703939212924651
   0.500000000000000   0.500000000000000  -0.707106781186547  -0.703939212924650
   0.707106781186548  -0.707106781186547   0.000000000000000   0.515520382004283
                   0                   0                   0   1.000000000000000
"""
SCALED = """A =

   1.0e+03 *

    0.0012    0.0000
   -0.0010    1.2500
"""
OCTAVE_COLUMNS = """J =

 Columns 1 through 4:

   0.0000  -0.7071  -0.5000  -0.7071
   0.0000   0.7071  -0.5000   0.7071
   1.0000        0   0.7071        0
   0.7039   0.2125   0.3475  -0.0000
  -0.7039   0.2125  -0.3475  -0.0000
        0   0.9955  -0.0000   0.6950

 Columns 5 through 7:

  -0.7071        0  -0.7071
  -0.7071        0  -0.7071
  -0.0000        0  -0.0000
   0.0000  -0.7071        0
  -0.0000  -0.7071        0
  -0.0000  -0.0000        0

"""
MATLAB_COLUMNS = OCTAVE_COLUMNS.replace(" Columns 1 through 4:", "  Columns 1 through 4") \
    .replace(" Columns 5 through 7:", "  Columns 5 through 7")


@pytest.mark.parametrize("text", [BTE_DISPLAY, BTE_DISP, BTE_LONG_G, BTE_LONG,
                                  "[-0.5 -0.5 -0.7071 -0.7039; 0.5 0.5 -0.7071 -0.7039\n"
                                  "0.7071, -0.7071, 0, 0.5155; 0 0 0 1]"],
                         ids=["bTe =", "disp", "format long g", "format long", "literal"])
def test_matlab_text_of_bTe_parses_and_checks_clean(text):
    value = K.parse_matrix_text(text)
    np.testing.assert_allclose(value.values, PRINTED_bTe, atol=5e-5)
    assert K.check_answer(CHAIN, Q, K.Answer("bTe", "transform", value)).correct


def test_format_long_keeps_its_precision():
    assert K.parse_matrix_text(BTE_LONG).resolution == pytest.approx(5e-16)
    assert K.parse_matrix_text(BTE_LONG_G).resolution == pytest.approx(5e-16)


def test_a_scale_line_multiplies_every_entry_and_its_precision():
    value = K.parse_matrix_text(SCALED)
    np.testing.assert_allclose(value.values, [[1.2, 0.0], [-1.0, 1250.0]])
    assert value.resolution == pytest.approx(0.05)


@pytest.mark.parametrize("text", [OCTAVE_COLUMNS, MATLAB_COLUMNS], ids=["octave", "matlab"])
def test_column_blocks_are_put_side_by_side(text):
    value = K.parse_matrix_text(text)
    assert value.values.shape == (6, 7)
    np.testing.assert_allclose(value.values[:, 4], [-0.7071, -0.7071, 0, 0, 0, 0])
    assert K.check_answer(CHAIN, Q, K.Answer("J", "jacobian", value)).correct


# ---- bad input ------------------------------------------------------------------------------

@pytest.mark.parametrize(("text", "line", "words"), [
    ("bTe =\n\n  1 0 0 0\n  0 1 x 0\n", 4, "'x' is not a number"),
    ("1 2 3\n4 5\n", 2, "this row has 2 numbers, the rows above 3"),
    ("hello", 1, "is not a row of numbers"),
    ("bTe =\n", None, "no rows of numbers"),
    # beyond float64: 1e99999999999 overflowed its precision 10 ** 99999999999 (500)
    ("bTe =\n  1e99999999999 0\n  0 1\n", 2, "'1e99999999999' is beyond float64"),
    ("bTe =\n  1 0\n  0 1e400\n", 3, "'1e400' is beyond float64"),
    ("bTe =\n  1e-400 0\n  0 1\n", 2, "'1e-400' is beyond float64"),  # its precision
    ("bTe =\n  0." + "0" * 400 + "1 0\n  0 1\n", 2, "is beyond float64"),
    ("bTe =\n  1e" + "9" * 5000 + " 0\n  0 1\n", 2, "is beyond float64"),  # no int()
    ("bTe =\n  1.0e+300 *\n  1e10 0\n", 3, "times the scale 1e+300 is beyond float64"),
    ("bTe =\n  1.0e-300 *\n  1e-30 0\n", 2, "1e-30 times the scale 1e-300 is beyond"),
    ("T = [1 0; 0 1e999]", 1, "span 1e-307 to 1e307 (row 2 of the literal)"),
    # digits are ASCII: float() reads Arabic-Indic and full-width digits as 1
    ("bTe =\n  \u0661 0\n  0 1\n", 2, "'\u0661' is not a number"),
    ("bTe =\n  1 0\n  0 \uff11\n", 3, "'\uff11' is not a number"),
    ("T = [1 0; 0 \uff11]", 1, "'\uff11' is not a number (row 2 of the literal)"),
])
def test_text_that_is_not_a_matrix_names_the_line(text, line, words):
    with pytest.raises(K.MatrixTextError) as caught:
        K.parse_matrix_text(text)
    assert caught.value.line == line and words in str(caught.value)
    if line is not None:
        assert str(caught.value).startswith(f"line {line}: ")


def test_wrong_sizes_unknown_frames_and_links_are_errors_at_their_fields():
    with pytest.raises(K.AnswerError, match="a jacobian is 6x7 here; the answer is 6x6") as e:
        K.check_answers(CHAIN, Q, [K.Answer("J", "jacobian", printed(J[:, :6]))])
    assert e.value.location == ("answers", 0, "value")
    with pytest.raises(K.UnknownFrameError) as f:
        K.check_answers(CHAIN, Q, [bte(BTE), K.Answer("x", "transform", printed(BTE),
                                                      frame="9")])
    assert f.value.location == ("answers", 1, "frame")
    with pytest.raises(K.AnswerError, match="unknown link 8; the chain has links 1 to 7"):
        K.check_answer(CHAIN, Q, K.Answer("7T8", "link_transform", printed(BTE), link=8))


@pytest.mark.parametrize("robot", list(K.ROBOTS))
def test_every_built_in_robot_checks_its_own_matrices(robot):
    """Right answers (this file's numpy) are correct; a transposed rotation and swapped rows
    are named, on every robot at a random q."""
    chain = K.get_robot(robot).chain
    q = np.random.default_rng(7).uniform(-1.0, 1.0, chain.dof)
    _, poses, jacobians = reference(chain, q)
    right_T, right_J = poses[-1], jacobians[-1]
    assert K.check_answer(chain, q, K.Answer("bTe", "transform", printed(right_T))).correct
    assert K.check_answer(chain, q, K.Answer("J", "jacobian", printed(right_J))).correct
    verdict = K.check_answer(chain, q, K.Answer("bTe", "transform",
                                                printed(transposed(right_T))))
    assert verdict.diagnosis is not None and verdict.diagnosis.code == "transposed_rotation"
    verdict = K.check_answer(chain, q, K.Answer("J", "jacobian",
                                                printed(np.vstack([right_J[3:], right_J[:3]]))))
    assert verdict.diagnosis is not None and verdict.diagnosis.code == "rows_swapped"


# ---- a session: every way MATLAB and Octave print or echo an assignment is one matrix --------

DISPLAY_THEN_LITERAL = """T_5_3 =

         0    0.7071   -0.7071    0.2298
   -1.0000         0         0         0
         0    0.7071    0.7071   -0.3248
         0         0         0    1.0000

T_1_2_0 = [0 1 0 0; 0 0 1 0; 1 0 0 0.11; 0 0 0 1]
"""


def test_a_literal_after_a_display_is_a_matrix_of_its_own():
    """The newcomer's case: the literal was read into T_5_3 (judged wrong) and T_1_2_0
    vanished. Values by hand from the assignment's 5T3 and 1T2_0 (section 2.1.2)."""
    named = K.parse_named_matrices(DISPLAY_THEN_LITERAL)
    assert [(name, line) for name, line, _ in named] == [("T_5_3", 1), ("T_1_2_0", 8)]
    np.testing.assert_array_equal(named[0][2].values, PRINTED_5T3)
    np.testing.assert_array_equal(named[1][2].values,
                                  [[0, 1, 0, 0], [0, 0, 1, 0], [1, 0, 0, 0.11], [0, 0, 0, 1]])
    assert named[1][2].resolution == pytest.approx(0.005)  # 0.11: two decimals
    assert K.check_answer(CHAIN, Q, K.Answer("T_5_3", "transform", named[0][2],
                                             frame="3", wrt="5")).correct


@pytest.mark.parametrize(("text", "expected"), [
    ("A = [1 2; 3 4]\n", [("A", 1, [[1, 2], [3, 4]])]),
    ("A = [1, 2\n     3, 4];\n", [("A", 1, [[1, 2], [3, 4]])]),
    (">> A = [1 2; 3 4]\nA =\n\n   1   2\n   3   4\n\n", [("A", 2, [[1, 2], [3, 4]])]),
    ("x = 0.5000\ny =\n\n   2\n", [("x", 1, [[0.5]]), ("y", 2, [[2]])]),
    ("octave:1> B = [5 6]\nB =\n\n   5   6\n\noctave:2> C = [7]\n",
     [("B", 2, [[5, 6]]), ("C", 6, [[7]])]),
    (">> bTe = gm.getTransformWrtBase(7);\n>> D =\n 1 2\n>> disp(1)\nE =\n 3\n",
     [("D", 2, [[1, 2]]), ("E", 5, [[3]])]),
    ("ans =\n\nans(:,:,1) =\n\n   1   0\n\nans(:,:,2) =\n\n   0   1\n\n",
     [("ans(:,:,1)", 3, [[1, 0]]), ("ans(:,:,2)", 7, [[0, 1]])]),
], ids=["literal", "literal-over-lines", "echoed-once", "scalar", "octave-prompts",
        "statements-end-a-display", "octave-pages"])
def test_each_form_of_an_assignment_is_one_matrix(text, expected):
    named = K.parse_named_matrices(text)
    assert [(n, line, m.values.tolist()) for n, line, m in named] == expected


def test_a_text_of_two_matrices_is_not_one_answer():
    with pytest.raises(K.MatrixTextError, match=r"2 matrices here: T_5_3 \(line 1\), "
                                                r"T_1_2_0 \(line 8\)") as caught:
        K.parse_matrix_text(DISPLAY_THEN_LITERAL)
    assert caught.value.line == 8
    with pytest.raises(K.MatrixTextError, match="'\\[' without '\\]'") as open_:
        K.parse_named_matrices("bTe =\n 1 2\nA = [1 2\n")
    assert open_.value.line == 3
