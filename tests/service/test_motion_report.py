"""The motion report: the course's tool, the control law, a simulation whose comments match
the run, plots in SVG (Markdown) and pgfplots (LaTeX, compiled)."""

from __future__ import annotations

import math
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import kinematics as K
from service.reports.motion import MotionInput, build_motion_context
from service.reports.pdf import motion_pdf
from service.reports.render import render_motion

from ..kinematics.numpy_reference import reference
from .test_reports import ENGINES, pdf_bytes_text

ARM = K.assignment_arm()
OFFSET = np.array([0.3, -0.2, 0.1, 0.2, 0.3, 0.02, -0.2])


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "service.reports", "--assignment", "motion",
                           *args], capture_output=True, text=True, cwd=cwd, check=False)


def tool_chain():
    return K.with_tool(ARM.chain, ypr=[0, 0, math.pi / 10], origin=[0.2, 0, 0])


def test_markdown_states_the_tool_goal_and_the_run():
    result = run_cli()
    assert result.returncode == 0, result.stderr
    text = result.stdout
    c, s = math.cos(math.pi / 10), math.sin(math.pi / 10)
    assert f"{c:.4f} & {-s:.4f} & 0.0000" in text and f"{s:.4f} & {c:.4f} & 0.0000" in text
    goal = reference_pose(tool_chain(), ARM.q + OFFSET)
    steps = reference_arrival(tool_chain(), ARM.q, goal, k=2.0, dt=0.01, duration=20)
    assert f"reached the goal in {steps * 0.01:.3f} s ({steps} steps" in text
    assert text.count("data:image/svg+xml;base64,") == 8  # every plot, as an image GitHub shows
    assert "<svg" not in text


def test_the_trajectory_section_follows_the_straight_line_to_the_goal():
    """Its plotted q, by plain matrix products: the tool's origin on the segment from its
    start to the goal, in order; its orientation turning from the start's to the goal's."""
    goal = reference_pose(tool_chain(), ARM.q + OFFSET)
    context = build_motion_context(MotionInput(chain=ARM.chain, q0=ARM.q, goal=goal,
                                               duration=5.0))
    assert "at all its 500 samples" in context["trajectory_comments"][0]
    plot = next(p for p in context["plots"] if p.name == "trajectory_joints")
    assert plot.section == "trajectory"
    q = np.array([[y for _, y in points] for _, points in plot.series]).T
    start = reference_pose(tool_chain(), ARM.q)
    origins = np.array([reference_pose(tool_chain(), row)[:3, 3] for row in q])
    along = (origins - start[:3, 3]) @ (goal[:3, 3] - start[:3, 3]) / np.sum(
        (goal[:3, 3] - start[:3, 3]) ** 2)
    np.testing.assert_allclose(origins, start[:3, 3] + along[:, None] * (goal[:3, 3]
                                                                        - start[:3, 3]),
                               atol=1e-5)
    assert along[0] == pytest.approx(0, abs=1e-5) and along[-1] == pytest.approx(1, abs=1e-5)
    assert np.all(np.diff(along) >= -1e-9)
    np.testing.assert_allclose(reference_pose(tool_chain(), q[-1]), goal, atol=1e-5)


def reference_pose(chain: K.Chain, q: np.ndarray) -> np.ndarray:
    """The last frame's pose by plain matrix products (tests/kinematics/numpy_reference)."""
    return reference(chain, q)[1][-1]


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """θh of R from its angle (arccos) and skew part: fine away from θ = π."""
    theta = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2
    return w if theta < 1e-12 else w * theta / np.sin(theta)


def reference_arrival(chain: K.Chain, q0: np.ndarray, goal: np.ndarray, *, k: float,
                      dt: float, duration: float) -> int:
    """The course's law written out: Euler steps of q̇ = J⁺ [k ρ; k e] (numpy's pinv, the
    plain-numpy poses and Jacobian), q clamped to the arm's limits; the first step at which
    |e| ≤ 1e-4 m and |ρ| ≤ 1e-3 rad (the report's tolerances)."""
    lower, upper = K.joint_limits(chain)
    q = np.array(q0, dtype=float)
    for step in range(int(np.ceil(duration / dt)) + 1):
        _, poses, jacobians = reference(chain, q)
        T = poses[-1]
        rho = rotation_vector(goal[:3, :3] @ T[:3, :3].T)
        e = goal[:3, 3] - T[:3, 3]
        if np.linalg.norm(e) <= 1e-4 and np.linalg.norm(rho) <= 1e-3:
            return step
        q = np.clip(q + dt * np.linalg.pinv(jacobians[-1]) @ np.concatenate([k * rho, k * e]),
                    lower, upper)
    raise AssertionError("the reference did not arrive")


def test_an_unreachable_goal_is_reported_as_such():
    result = run_cli("--goal", "5 0 0 0 0 0", "--duration", "2")
    assert result.returncode == 0, result.stderr
    assert "did not reach the goal within 2.000 s" in result.stdout
    assert "reached the goal in" not in result.stdout


def test_clamped_joints_are_named():
    goal = K.transform_wrt_base(tool_chain(), ARM.q + OFFSET, "t")
    lower, upper = np.full(7, -np.inf), np.full(7, np.inf)
    upper[0] = ARM.q[0] + 0.1
    context = build_motion_context(MotionInput(chain=ARM.chain, q0=ARM.q, goal=goal,
                                               duration=5, limits=(lower, upper)))
    assert "Joint 1 was held at its position limit." in context["comments"]


def test_markdown_with_output_writes_each_plot(tmp_path):
    out = tmp_path / "motion.md"
    result = run_cli("--output", str(out))
    assert result.returncode == 0, result.stderr
    names = sorted(p.name for p in tmp_path.glob("motion-*.svg"))
    assert len(names) == 8 and all(name in out.read_text() for name in names)
    for name in names:
        root = ET.parse(tmp_path / name).getroot()
        lines = root.findall("{http://www.w3.org/2000/svg}polyline")
        assert lines and all(len(line.get("points").split()) >= 2 for line in lines)
    again = run_cli("--output", str(out))
    assert again.returncode == 2 and "--force" in again.stderr


@pytest.mark.parametrize("engine", ENGINES)
def test_the_pdf_report_shows_its_plots(engine):
    goal = K.transform_wrt_base(tool_chain(), ARM.q + OFFSET, "t")
    context = build_motion_context(MotionInput(chain=ARM.chain, q0=ARM.q, goal=goal,
                                               duration=20))
    if engine == "lualatex":
        tex = render_motion("latex", context)
        assert tex.count("\\begin{axis}") == 8 and "ymode=log" in tex
    else:
        assert render_motion("typst", context).count('sys.inputs.at("plot-') == 8
    text = " ".join(pdf_bytes_text(motion_pdf(context, engine=engine)).split())
    for caption in ("Joint positions", "Commanded joint velocities", "linear (m) and angular",
                    "top (x, y) view", "front (x, z) view", "side (y, z) view",
                    "The straight line: joint positions", "followed by inverse kinematics"):
        assert caption in text
    assert "reached the goal in" in text


@pytest.mark.parametrize("bad", [["--goal", "1 2 3"], ["--gains", "2"], ["--output", "/tmp"],
                                 ["--format", "latex", "--output", "/tmp"]])
def test_bad_arguments(bad):
    result = run_cli(*bad)
    assert result.returncode == 2 and "error" in result.stderr
