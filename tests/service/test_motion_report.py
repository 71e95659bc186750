"""The motion report: the course's tool, the control law, a simulation whose comments match
the run, plots in SVG (Markdown) and pgfplots (LaTeX, compiled)."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import kinematics as K
from service.reports.motion import MotionInput, build_motion_context
from service.reports.pdf import motion_pdf
from service.reports.prose import plain
from service.reports.render import render_motion

from ..kinematics.numpy_reference import reference
from .test_reports import ENGINES, needs_pdftotext, pdf_bytes_text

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
    (tmp_path / names[0]).write_text("stale")
    again = run_cli("--output", str(out))  # the same command again: every file rewritten
    assert again.returncode == 0, again.stderr
    assert again.stderr.count("wrote ") == len(names) + 1  # the plots and the report
    assert (tmp_path / names[0]).read_text().startswith("<svg")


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


SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def course_run():
    goal = K.transform_wrt_base(tool_chain(), ARM.q + OFFSET, "t")
    return build_motion_context(MotionInput(chain=ARM.chain, q0=ARM.q, goal=goal, duration=20))


def tick_labels(svg: str) -> tuple[list[str], list[str]]:
    """(x tick labels, y tick labels) of a plot: the texts under and left of its frame."""
    root = ET.fromstring(svg)
    frame = root.findall(f"{SVG}rect")[1]
    left = float(frame.get("x"))
    bottom = float(frame.get("y")) + float(frame.get("height"))
    xs, ys = [], []
    for text in root.findall(f"{SVG}text"):
        words = "".join(text.itertext())
        if float(text.get("y")) == bottom + 14:
            xs.append(words)
        elif float(text.get("x")) == left - 4:
            ys.append(words)
    return xs, ys


def is_nice_run(labels: list[str]) -> bool:
    """Evenly spaced ticks whose step is 1, 2 or 5 times a power of ten."""
    values = [float(label.replace("\u2212", "-")) for label in labels]
    steps = np.diff(values)
    step = float(steps[0])
    mantissa = step / 10 ** math.floor(math.log10(step))
    return len(values) >= 3 and np.allclose(steps, step) and \
        any(abs(mantissa - m) < 1e-6 for m in (1, 2, 5))


def test_plot_axes_have_round_ticks_time_from_zero_decades_and_real_symbols(course_run):
    for plot in course_run["plots"]:
        svg = plot.svg()
        xs, ys = tick_labels(svg)
        assert is_nice_run(xs), (plot.name, xs)
        if plot.name in ("joints", "velocities", "errors"):
            assert xs[0] == "0", (plot.name, xs)  # time starts at 0 s
        if plot.log_y:  # decades only: 10 with a whole exponent
            assert ys and all(re.fullmatch("10(\u2212?\\d+)", y) for y in ys), ys
        else:
            assert is_nice_run(ys), (plot.name, ys)
        text = " ".join(ET.fromstring(svg).itertext())
        assert "-" not in text and "qdot" not in text and "rho" not in text, text
    labels = {plot.name: plot.ylabel for plot in course_run["plots"]}
    assert "q\u0307" in plain(labels["velocities"])
    errors = next(p for p in course_run["plots"] if p.name == "errors")
    assert [plain(label) for label, _ in errors.series] == ["|e| (m)", "|\u03c1| (rad)"]


def test_a_curve_on_another_is_dashed_and_said(course_run):
    """At the course's run joints 5 and 7 are commanded the same velocity throughout (their
    axes are one line at q): q7's curve lies on q5's."""
    velocities = next(p for p in course_run["plots"] if p.name == "velocities")
    q5, q7 = (np.array([y for _, y in velocities.series[k][1]]) for k in (4, 6))
    spread = np.ptp([y for _, points in velocities.series for _, y in points])
    assert np.abs(q5 - q7).max() < 0.005 * spread  # the reference: the run's own numbers
    assert velocities.on == {6: 4}
    assert "q7 lies on q5 (dashed)" in plain(velocities.caption)
    root = ET.fromstring(velocities.svg())
    dashed = [line for line in root.findall(f"{SVG}polyline") if line.get("stroke-dasharray")]
    assert len(dashed) == 1
    assert "dashed" in render_motion("latex", course_run)
    joints = next(p for p in course_run["plots"] if p.name == "joints")
    assert joints.on == {} and "lies on" not in joints.caption


@needs_pdftotext
def test_the_typst_motion_report_fills_its_pages(course_run):
    """Eight plots (six of the run, two of the trajectory) and the text on four pages (floats
    had left pages 2-4 of six plots mostly empty; looked at: each page holds two or three
    plots, the last the trajectory's two)."""
    data = motion_pdf(course_run)
    pages = subprocess.run(["pdfinfo", "-"], input=data, capture_output=True, check=True)
    assert re.search(rb"Pages:\s+4\n", pages.stdout), pages.stdout
