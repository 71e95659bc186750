"""The motion report (the course's next assignment): a tool frame, a goal, the cartesian
control law and its simulation, with plots and comments computed from the run.

The numbers come from the library (``K.with_tool``, ``K.simulate``, ``K.cartesian_line``
for the trajectory section: the straight line to the same goal); this module only picks
what the templates show and draws the SVG plots (LaTeX draws the same series with pgfplots).
"""

from __future__ import annotations

import math as _m
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import kinematics as K
from service.reports.comments import scientific
from service.reports.filters import number
from service.reports.prose import math, plain

COURSE_TOOL_YPR = (0.0, 0.0, np.pi / 10)
COURSE_TOOL_ORIGIN = (0.2, 0.0, 0.0)
"""The next assignment's tool: YPR (rad) and origin (m, in the end-effector's axes)."""
PLOT_POINTS = 200
"""Most points a plotted series keeps (evenly spaced in time, the last one always kept)."""
TRAJECTORY_SAMPLES = 500
"""Samples of the trajectory section's straight line."""
COINCIDE = 0.005
"""Two series closer than this fraction of the plot's y range at every sample coincide."""
_MINUS = "\u2212"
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


def nice_step(span: float, count: int = 5) -> float:
    """The 1-2-5 step (1, 2 or 5 times a power of ten) that cuts ``span`` into at most
    about ``count`` parts."""
    raw = max(span, 1e-12) / count
    power = 10.0 ** _m.floor(_m.log10(raw))
    return next(m * power for m in (1, 2, 5, 10) if m * power >= raw * (1 - 1e-9))


def nice_ticks(low: float, high: float, step: float) -> list[float]:
    """The multiples of ``step`` in [low, high]."""
    first, last = _m.ceil(low / step - 1e-9), _m.floor(high / step + 1e-9)
    return [k * step for k in range(first, last + 1)]


def tick_label(value: float, step: float) -> str:
    """``value`` with the decimals of ``step`` and a real minus sign."""
    return number(value, max(0, -_m.floor(_m.log10(step) + 1e-9))).replace("-", _MINUS)


def coinciding(series: list[list[float]]) -> dict[int, int]:
    """Series drawn on an earlier one (within :data:`COINCIDE` of the y range at every
    sample): index -> the index of the first series it lies on."""
    values = [np.asarray(ys) for ys in series]
    span = max((float(np.ptp(np.concatenate(values))) if values else 0.0), 1e-12)
    on: dict[int, int] = {}
    for j, ys in enumerate(values):
        for i in range(j):
            if i not in on and len(values[i]) == len(ys) and \
                    float(np.abs(values[i] - ys).max()) <= COINCIDE * span:
                on[j] = i
                break
    return on


@dataclass(frozen=True)
class Plot:
    """One plot: named series of (x, y) points, axis labels, a log y axis or not. Labels
    are prose (:mod:`.prose`: math marked), set as Unicode text in the SVG. A series that
    lies on an earlier one is dashed and said so in the caption (:func:`coinciding`)."""

    name: str
    caption: str
    xlabel: str
    ylabel: str
    series: list[tuple[str, list[tuple[float, float]]]]
    log_y: bool = False
    equal: bool = False  # the same scale on both axes (paths)
    section: str = "results"  # or "trajectory": the section of the report it is shown in
    on: dict[int, int] = field(default_factory=dict)  # series -> the series it lies on

    @staticmethod
    def of(name: str, caption: str, xlabel: str, ylabel: str,
           series: list[tuple[str, list[tuple[float, float]]]], **options: Any) -> Plot:
        """A plot whose caption ends by naming the series that lie on others."""
        on = coinciding([[y for _, y in points] for _, points in series])
        notes = [f"{series[j][0]} lies on {series[i][0]} (dashed)" for j, i in on.items()]
        if notes:
            caption += " " + "; ".join(notes).capitalize() + "."
        return Plot(name, caption, xlabel, ylabel, series, on=on, **options)

    def axis_ranges(self, w: float, h: float) -> tuple[tuple[float, float, float],
                                                       tuple[float, float, float]]:
        """(low, high, step) of x and of y (log10 for a log axis) in a plot area of w x h
        px: a time axis from 0, others out to the next 1-2-5 tick, a log axis to whole
        decades; equal scales keep their span and take the ticks inside."""
        xs = [x for _, pts in self.series for x, _ in pts]
        ys = [self._y(y) for _, pts in self.series for _, y in pts]
        x0, x1 = _span(xs)
        y0, y1 = _span(ys)
        if self.equal:  # same metres per pixel on both axes
            scale = max((x1 - x0) / w, (y1 - y0) / h)
            cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
            x0, x1 = cx - scale * w / 2, cx + scale * w / 2
            y0, y1 = cy - scale * h / 2, cy + scale * h / 2
            # no room to round out to a tick: a finer step keeps three ticks at least
            return (x0, x1, nice_step(x1 - x0, 8)), (y0, y1, nice_step(y1 - y0, 8))
        xstep = nice_step(x1 - x0)
        x = (_m.floor(x0 / xstep + 1e-9) * xstep, _m.ceil(x1 / xstep - 1e-9) * xstep, xstep)
        if self.log_y:
            low, high = _m.floor(y0 + 1e-9), _m.ceil(y1 - 1e-9)
            high = max(high, low + 1)
            return x, (low, high, float(max(1, _m.ceil((high - low) / 8))))
        ystep = nice_step(y1 - y0)
        return x, (_m.floor(y0 / ystep + 1e-9) * ystep, _m.ceil(y1 / ystep - 1e-9) * ystep,
                   ystep)

    def svg(self, width: float = 560, height: float = 300) -> str:
        """The plot as a standalone SVG document (axes, ticks, legend, polylines)."""
        left, right, top, bottom = 64.0, 110.0, 16.0, 44.0
        (x0, x1, xstep), (y0, y1, ystep) = self.axis_ranges(width - left - right,
                                                             height - top - bottom)

        def px(x: float) -> float:
            return left + (x - x0) / (x1 - x0) * (width - left - right)

        def py(y: float) -> float:
            return height - bottom - (y - y0) / (y1 - y0) * (height - top - bottom)

        out = [f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width:g} {height:g}" '
               f'width="{width:g}" height="{height:g}" font-family="sans-serif" '
               'font-size="11">', '<rect width="100%" height="100%" fill="white"/>',
               f'<rect x="{left}" y="{top}" width="{width - left - right}" '
               f'height="{height - top - bottom}" fill="none" stroke="black"/>']
        for tick in nice_ticks(x0, x1, xstep):
            out.append(f'<text x="{px(tick):.1f}" y="{height - bottom + 14}" '
                       f'text-anchor="middle">{tick_label(tick, xstep)}</text>')
        for tick in nice_ticks(y0, y1, ystep):
            exponent = str(round(tick)).replace("-", _MINUS)
            label = (f'10<tspan dy="-5" font-size="8">{exponent}</tspan>' if self.log_y
                     else tick_label(tick, ystep))
            out.append(f'<text x="{left - 4}" y="{py(tick) + 4:.1f}" '
                       f'text-anchor="end">{label}</text>')
        out.append(f'<text x="{(left + width - right) / 2:.1f}" y="{height - 8}" '
                   f'text-anchor="middle">{_xml(plain(self.xlabel))}</text>')
        out.append(f'<text x="14" y="{(top + height - bottom) / 2:.1f}" text-anchor="middle" '
                   f'transform="rotate(-90 14 {(top + height - bottom) / 2:.1f})">'
                   f'{_xml(plain(self.ylabel))}</text>')
        for i, (label, pts) in enumerate(self.series):
            colour = COLOURS[i % len(COLOURS)]
            dash = ' stroke-dasharray="6 4"' if i in self.on else ""
            line = " ".join(f"{px(x):.1f},{py(self._y(y)):.1f}" for x, y in pts)
            out.append(f'<polyline fill="none" stroke="{colour}" stroke-width="1.5"{dash} '
                       f'points="{line}"/>')
            ly = top + 12 + 14 * i
            out.append(f'<line x1="{width - right + 8}" y1="{ly - 4}" x2="{width - right + 24}" '
                       f'y2="{ly - 4}" stroke="{colour}" stroke-width="2"{dash}/>')
            out.append(f'<text x="{width - right + 28}" y="{ly}">{_xml(plain(label))}</text>')
        out.append("</svg>")
        return "\n".join(out) + "\n"

    def _y(self, y: float) -> float:
        return float(np.log10(max(y, 1e-16))) if self.log_y else y


def _span(values: list[float]) -> tuple[float, float]:
    low, high = min(values), max(values)
    if high - low < 1e-12:
        low, high = low - 0.5, high + 0.5
    return low, high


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
    t_label = f"{math('t')} (s)"
    plots = [
        Plot.of("joints", "Joint positions q(t) (rad; m for prismatic joints).", t_label,
                f"{math('q')} (rad; m)", [(math(f"q_{{{n}}}"),
                                           list(zip(t, run.q[picks, i], strict=True)))
                                          for i, n in enumerate(names)]),
        Plot.of("velocities", "Commanded joint velocities (rad/s; m/s for prismatic joints).",
                t_label, math(r"\dot{q}") + " (rad/s; m/s)",
                [(math(f"q_{{{n}}}"), list(zip(run.t[:-1][_sampled(len(run.qdot))],
                                               run.qdot[_sampled(len(run.qdot)), i],
                                               strict=True)))
                 for i, n in enumerate(names)]) if len(run.qdot) else None,
        Plot.of("errors", "Norms of the linear (m) and angular (rad) errors, log scale.",
                t_label, "error", [(f"{math('|e|')} (m)",
                                    list(zip(t, run.linear_error[picks], strict=True))),
                                   (math(r"|\rho|") + " (rad)",
                                    list(zip(t, run.angular_error[picks], strict=True)))],
                log_y=True),
    ]
    for a, b, view in ((0, 1, "top (x, y)"), (0, 2, "front (x, z)"), (1, 2, "side (y, z)")):
        plots.append(Plot(f"path_{'xyz'[a]}{'xyz'[b]}", f"Path of the tool, {view} view (m); "
                          "the goal's position is the last point.", f"{math('xyz'[a])} (m)",
                          f"{math('xyz'[b])} (m)", [("path", list(zip(position[picks, a],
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
    timed = (f"The straight line from the tool's start to the goal, timed by a quintic over "
             f"{number(spec.duration, 3)} s,")
    comments = [
        f"{timed} is followed by inverse kinematics at all its {TRAJECTORY_SAMPLES} samples, "
        "each from the one before." if failure is None else
        f"{timed} stops at sample {failure.index} of {TRAJECTORY_SAMPLES} (t = "
        f"{number(failure.t, 3)} s), {failure.reason}: {failure.message}."]
    if len(path.t) < 2:
        return [], comments
    violation = K.check_limits(chain, path, limits=limits)
    comments.append("Along it no joint passes its position or velocity limits." if violation
                    is None else f"Along it {violation.message()}.")
    picks = _sampled(len(path.t))
    t_label = f"{math('t')} (s)"
    plots = [Plot.of(f"trajectory_{name}", caption, t_label, label,
                     [(math(f"q_{{{n}}}"), list(zip(path.t[picks], values[picks, i],
                                                    strict=True)))
                      for i, n in enumerate(names)], section="trajectory")
             for name, caption, label, values in (
                 ("joints", "The straight line: joint positions q(t) (rad; m for prismatic "
                  "joints).", f"{math('q')} (rad; m)", path.q),
                 ("velocities", "The straight line: joint velocities (rad/s; m/s for "
                  "prismatic joints).", math(r"\dot{q}") + " (rad/s; m/s)", path.qd))]
    return plots, comments
