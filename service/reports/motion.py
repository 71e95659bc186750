"""The motion report (the course's next assignment): a tool frame, a goal, the cartesian
control law and its simulation, with plots and comments computed from the run.

The numbers come from the library (``K.with_tool``, ``K.simulate``, ``K.cartesian_line``
for the trajectory section: the straight line to the same goal); this module only picks
what the templates show and draws the SVG plots (LaTeX draws the same series with pgfplots).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

import kinematics as K
from service.reports.comments import scientific
from service.reports.filters import number

COURSE_TOOL_YPR = (0.0, 0.0, np.pi / 10)
COURSE_TOOL_ORIGIN = (0.2, 0.0, 0.0)
"""The next assignment's tool: YPR (rad) and origin (m, in the end-effector's axes)."""
PLOT_POINTS = 200
"""Most points a plotted series keeps (evenly spaced in time, the last one always kept)."""
TRAJECTORY_SAMPLES = 500
"""Samples of the trajectory section's straight line."""
COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf")


@dataclass(frozen=True)
class MotionInput:
    """What the motion report simulates: the chain, its start, the tool and the goal."""

    chain: K.Chain
    q0: np.ndarray
    goal: np.ndarray  # 4x4, base frame
    tool_ypr: tuple[float, float, float] = COURSE_TOOL_YPR
    tool_origin: tuple[float, float, float] = COURSE_TOOL_ORIGIN
    k_a: float = 2.0
    k_l: float = 2.0
    dt: float = 0.01
    duration: float = 10.0
    title: str | None = None
    limits: tuple[np.ndarray, np.ndarray] | None = field(default=None)


@dataclass(frozen=True)
class Plot:
    """One plot: named series of (x, y) points, axis labels, a log y axis or not."""

    name: str
    caption: str
    xlabel: str
    ylabel: str
    series: list[tuple[str, list[tuple[float, float]]]]
    log_y: bool = False
    equal: bool = False  # the same scale on both axes (paths)
    section: str = "results"  # or "trajectory": the section of the report it is shown in

    def svg(self, width: float = 560, height: float = 300) -> str:
        """The plot as a standalone SVG document (axes, ticks, legend, polylines)."""
        left, right, top, bottom = 64.0, 110.0, 16.0, 44.0
        xs = [x for _, pts in self.series for x, _ in pts]
        ys = [self._y(y) for _, pts in self.series for _, y in pts]
        x0, x1 = _span(xs)
        y0, y1 = _span(ys)
        if self.equal:  # same metres per pixel on both axes
            w, h = width - left - right, height - top - bottom
            scale = max((x1 - x0) / w, (y1 - y0) / h)
            cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
            x0, x1 = cx - scale * w / 2, cx + scale * w / 2
            y0, y1 = cy - scale * h / 2, cy + scale * h / 2

        def px(x: float) -> float:
            return left + (x - x0) / (x1 - x0) * (width - left - right)

        def py(y: float) -> float:
            return height - bottom - (y - y0) / (y1 - y0) * (height - top - bottom)

        out = [f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width:g} {height:g}" '
               f'width="{width:g}" height="{height:g}" font-family="sans-serif" '
               'font-size="11">', '<rect width="100%" height="100%" fill="white"/>',
               f'<rect x="{left}" y="{top}" width="{width - left - right}" '
               f'height="{height - top - bottom}" fill="none" stroke="black"/>']
        for tick in np.linspace(x0, x1, 5):
            out.append(f'<text x="{px(tick):.1f}" y="{height - bottom + 14}" '
                       f'text-anchor="middle">{number(tick, 3)}</text>')
        for tick in np.linspace(y0, y1, 5):
            label = f"1e{tick:.1f}" if self.log_y else number(tick, 3)
            out.append(f'<text x="{left - 4}" y="{py(tick) + 4:.1f}" '
                       f'text-anchor="end">{label}</text>')
        out.append(f'<text x="{(left + width - right) / 2:.1f}" y="{height - 8}" '
                   f'text-anchor="middle">{_xml(self.xlabel)}</text>')
        out.append(f'<text x="14" y="{(top + height - bottom) / 2:.1f}" text-anchor="middle" '
                   f'transform="rotate(-90 14 {(top + height - bottom) / 2:.1f})">'
                   f'{_xml(self.ylabel)}</text>')
        for i, (label, pts) in enumerate(self.series):
            colour = COLOURS[i % len(COLOURS)]
            line = " ".join(f"{px(x):.1f},{py(self._y(y)):.1f}" for x, y in pts)
            out.append(f'<polyline fill="none" stroke="{colour}" stroke-width="1.5" '
                       f'points="{line}"/>')
            ly = top + 12 + 14 * i
            out.append(f'<line x1="{width - right + 8}" y1="{ly - 4}" x2="{width - right + 24}" '
                       f'y2="{ly - 4}" stroke="{colour}" stroke-width="2"/>')
            out.append(f'<text x="{width - right + 28}" y="{ly}">{_xml(label)}</text>')
        out.append("</svg>")
        return "\n".join(out) + "\n"

    def _y(self, y: float) -> float:
        return float(np.log10(max(y, 1e-16))) if self.log_y else y


def _span(values: list[float]) -> tuple[float, float]:
    low, high = min(values), max(values)
    if high - low < 1e-12:
        low, high = low - 0.5, high + 0.5
    pad = 0.04 * (high - low)
    return low - pad, high + pad


def _xml(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _sampled(count: int) -> np.ndarray:
    """Indices of at most PLOT_POINTS samples of ``count``, the last one included."""
    if count <= PLOT_POINTS:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, PLOT_POINTS).round().astype(int))


def build_motion_context(spec: MotionInput) -> dict[str, Any]:
    """Everything the motion templates show, from one simulation run."""
    chain = K.with_tool(spec.chain, ypr=spec.tool_ypr, origin=spec.tool_origin)
    limits = None if spec.limits is None else np.array(spec.limits)
    run = K.simulate(chain, spec.q0, spec.goal, dt=spec.dt, duration=spec.duration,
                     k_a=spec.k_a, k_l=spec.k_l, limits=limits)
    names = chain.joint_names
    picks = _sampled(len(run.t))
    t = run.t[picks]
    steps = int(run.steps)
    converged = bool(run.converged)
    position = run.poses[:, :3, 3]
    plots = [
        Plot("joints", "Joint positions q(t) (rad; m for prismatic joints).", "t (s)",
             "q", [(f"q{n}", list(zip(t, run.q[picks, i], strict=True)))
                   for i, n in enumerate(names)]),
        Plot("velocities", "Commanded joint velocities (rad/s; m/s for prismatic joints).",
             "t (s)", "qdot", [(f"q{n}", list(zip(run.t[:-1][_sampled(len(run.qdot))],
                                                   run.qdot[_sampled(len(run.qdot)), i],
                                                   strict=True)))
                               for i, n in enumerate(names)]) if len(run.qdot) else None,
        Plot("errors", "Norms of the linear (m) and angular (rad) errors, log scale.",
             "t (s)", "error", [("|e| (m)", list(zip(t, run.linear_error[picks],
                                                           strict=True))),
                                      ("|rho| (rad)", list(zip(t, run.angular_error[picks],
                                                               strict=True)))], log_y=True),
    ]
    for a, b, view in ((0, 1, "top (x, y)"), (0, 2, "front (x, z)"), (1, 2, "side (y, z)")):
        plots.append(Plot(f"path_{'xyz'[a]}{'xyz'[b]}", f"Path of the tool, {view} view (m); "
                          "the goal's position is the last point.", f"{'xyz'[a]} (m)",
                          f"{'xyz'[b]} (m)", [("path", list(zip(position[picks, a],
                                                                 position[picks, b],
                                                                 strict=True)))],
                          equal=True))
    clamped = [names[j] for j in np.flatnonzero(run.clamped)]
    speeds = np.abs(run.qdot).max(axis=0) if len(run.qdot) else np.zeros(chain.dof)
    fastest = int(np.argmax(speeds))
    final = steps if converged else -1
    linear = scientific(float(run.linear_error[final]))
    angular = scientific(float(run.angular_error[final]))
    comments = [
        (f"The tool reached the goal in {number(steps * spec.dt, 3)} s ({steps} steps of "
         f"{number(spec.dt, 3)} s): the linear error fell to {linear} m and the angular error "
         f"to {angular} rad.") if converged else
        (f"The tool did not reach the goal within {number(spec.duration, 3)} s: the errors "
         f"ended at {linear} m and {angular} rad."),
        (f"Joint {clamped[0]} was held at its position limit." if len(clamped) == 1 else
         f"Joints {', '.join(clamped)} were held at their position limits." if clamped else
         "No joint reached a position limit."),
        f"The fastest joint was {names[fastest]}, at {number(speeds[fastest], 3)} "
        f"{'m/s' if fastest in chain.prismatic_columns else 'rad/s'}.",
    ]
    trajectory_plots, trajectory_comments = _trajectory(chain, spec, run.poses[0], limits)
    return {
        "title": spec.title or f"Cartesian control of {chain.name or 'the arm'}",
        "tool_ypr": [number(v) for v in spec.tool_ypr],
        "tool_origin": [number(v) for v in spec.tool_origin],
        "eTt": chain.zero_transforms[-1].tolist(), "goal": np.asarray(spec.goal).tolist(),
        "q0": np.asarray(spec.q0).tolist(),
        "k_a": number(spec.k_a), "k_l": number(spec.k_l), "dt": number(spec.dt),
        "duration": number(spec.duration), "converged": converged,
        "plots": [p for p in plots if p is not None] + trajectory_plots,
        "comments": comments, "trajectory_comments": trajectory_comments,
        "trajectory_samples": TRAJECTORY_SAMPLES,
        "joint_names": list(names), "final_q": run.q[-1].tolist(),
    }


def _trajectory(chain: K.Chain, spec: MotionInput, start: np.ndarray,
                limits: np.ndarray | None) -> tuple[list[Plot], list[str]]:
    """The straight line from the tool's start to the goal over the same duration (a quintic
    law), followed by IK from q0 on one branch: its q(t) and q̇(t), and what became of it."""
    line = K.cartesian_line(chain, start, spec.goal, duration=spec.duration, q0=spec.q0,
                            samples=TRAJECTORY_SAMPLES, limits=limits)
    path, names = line.trajectory, chain.joint_names
    failure = line.failure
    comments = [
        f"The straight line from the tool's start to the goal, timed by a quintic over "
        f"{number(spec.duration, 3)} s, is followed by inverse kinematics at all its "
        f"{TRAJECTORY_SAMPLES} samples, each from the one before." if failure is None else
        f"The straight line from the tool's start to the goal, timed by a quintic over "
        f"{number(spec.duration, 3)} s, stops at sample {failure.index} of "
        f"{TRAJECTORY_SAMPLES} (t = {number(failure.t, 3)} s), {failure.reason}: "
        f"{failure.message}."]
    if len(path.t) < 2:
        return [], comments
    violation = K.check_limits(chain, path, limits=limits)
    comments.append("Along it no joint passes its position or velocity limits." if violation
                    is None else f"Along it {violation.message()}.")
    picks = _sampled(len(path.t))
    plots = [Plot(f"trajectory_{name}", caption, "t (s)", label,
                  [(f"q{n}", list(zip(path.t[picks], values[picks, i], strict=True)))
                   for i, n in enumerate(names)], section="trajectory")
             for name, caption, label, values in (
                 ("joints", "The straight line: joint positions q(t) (rad; m for prismatic "
                  "joints).", "q", path.q),
                 ("velocities", "The straight line: joint velocities (rad/s; m/s for "
                  "prismatic joints).", "qdot", path.qd))]
    return plots, comments
