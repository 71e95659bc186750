"""Joint-space trajectories: a quintic polynomial, a trapezoidal velocity profile (LSPB) and
straight segments through via points with quintic blends (the Robotics Toolbox's ``mstraj``);
every joint arrives at the same time. Seconds, radians (revolute) and metres (prismatic).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._types import ArrayLike, FloatArray
from ..exceptions import ArgumentError
from ..validation import check_configuration

__all__ = ["Trajectory", "quintic", "sample_times", "trapezoidal", "via_points"]

QUINTIC_PEAK_VELOCITY = 15 / 8
"""Largest ṡ of the rest-to-rest quintic ``s = 10τ³ − 15τ⁴ + 6τ⁵`` times its duration."""
QUINTIC_PEAK_ACCELERATION = 10 / math.sqrt(3)
"""Largest |s̈| of that quintic times its duration squared (at τ = (3 ± √3) / 6)."""
BLEND_PEAK_ACCELERATION = 1.5
"""Largest |q̈| of a via-point blend times its duration over the change of velocity."""
MAX_FIT_ROUNDS = 100
"""Rounds of :func:`via_points` lengthening segments until blends fit: each lowers the
velocities and so the blends; the measured cases need fewer than ten."""


@dataclass(frozen=True)
class Trajectory:
    """A joint trajectory sampled at ``t`` (N,) s: ``q``, ``qd``, ``qdd`` (N, dof) in rad,
    rad/s, rad/s² (revolute) or m, m/s, m/s² (prismatic); ``duration`` s."""

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    duration: float


def sample_times(duration: float, samples: int | None = None, rate: float | None = None
                 ) -> FloatArray:
    """Times (N,) s from 0 to ``duration``: ``samples`` equally spaced (default 100), or every
    1 / ``rate`` s (Hz) with ``duration`` itself last. A duration of 0 is one sample.

    Parameters
    ----------
    duration : float
        Seconds.
    samples : int, optional
        Samples in all, equally spaced from 0 to the duration (default 100).
    rate : float, optional
        Samples per second (Hz) instead: every 1 / rate s, the duration itself last.

    Returns
    -------
    ndarray, shape (N,)
        Seconds, increasing.
    """
    if samples is not None and rate is not None:
        raise ArgumentError("give samples or rate, not both", location=("rate",))
    if rate is not None and not (math.isfinite(rate) and rate > 0):
        raise ArgumentError(f"rate: a positive number of samples per second, got {rate}",
                            location=("rate",))
    if samples is not None and samples < 2:
        raise ArgumentError(f"samples: at least 2, got {samples}", location=("samples",))
    if duration == 0:
        return np.zeros(1)
    if rate is None:
        return np.linspace(0.0, duration, 100 if samples is None else samples)
    t = np.arange(math.floor(duration * rate + 1e-9) + 1) / rate
    return t if duration - t[-1] <= 1e-9 / rate else np.append(t, duration)


def _ends(q0: ArrayLike, q1: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """q0 (dof,) and q1 − q0, checked."""
    start = check_configuration(q0, np.size(q0))
    if start.ndim != 1:
        raise ArgumentError(f"q0: one configuration, got shape {start.shape}", location=("q0",))
    try:
        end = check_configuration(q1, start.size)
    except ArgumentError as exc:
        raise exc.at("q1") from None
    except ValueError as exc:  # shape or NaN: the error names q; this is q1
        raise ArgumentError(f"q1: {exc}".replace(": q:", ":"), location=("q1",)) from None
    if end.ndim != 1:
        raise ArgumentError(f"q1: one configuration, got shape {end.shape}", location=("q1",))
    return start, end - start


def _rates(values: ArrayLike | None, dof: int, name: str, *, positive: bool = False
           ) -> FloatArray:
    """``values`` (dof,) checked: zeros when None; positive (inf allowed) for limits."""
    if values is None:
        return np.zeros(dof)
    arr = np.array(values, dtype=np.float64)
    arr = np.broadcast_to(arr, (dof,)).copy() if arr.ndim == 0 else arr
    if arr.shape != (dof,):
        raise ArgumentError(f"{name}: expected {dof} values, got shape {arr.shape}",
                            location=(name,))
    bad = ~(arr > 0) if positive else ~np.isfinite(arr)
    if np.any(bad):
        raise ArgumentError(f"{name}: {'positive' if positive else 'finite'} values only, got "
                            f"{arr[bad][0]} at joint {int(np.flatnonzero(bad)[0])}",
                            location=(name, int(np.flatnonzero(bad)[0])))
    return arr


def _duration(duration: float | None) -> float:
    if duration is None or not (math.isfinite(duration) and duration > 0):
        raise ArgumentError(f"duration: a positive number of seconds, got {duration}",
                            location=("duration",))
    return float(duration)


def _timing(duration: float | None, velocity_limits: ArrayLike | None,
            acceleration_limits: ArrayLike | None) -> bool:
    """True when timed by the limits (both given), False by ``duration``."""
    by_limits = velocity_limits is not None or acceleration_limits is not None
    if by_limits == (duration is not None):
        raise ArgumentError("give duration, or velocity_limits and acceleration_limits",
                            location=("duration",))
    if by_limits and (velocity_limits is None or acceleration_limits is None):
        raise ArgumentError("a trajectory timed by limits needs velocity_limits and "
                            "acceleration_limits", location=(
                                "velocity_limits" if velocity_limits is None
                                else "acceleration_limits",))
    return by_limits


def _scaled(t: FloatArray, q0: FloatArray, delta: FloatArray, s: FloatArray, sd: FloatArray,
            sdd: FloatArray, duration: float) -> Trajectory:
    """``q0 + s(t) Δq``: every joint on the straight line, in phase."""
    return Trajectory(t=t, q=q0 + s[:, None] * delta, qd=sd[:, None] * delta,
                      qdd=sdd[:, None] * delta, duration=duration)


def _limit_ratios(delta: FloatArray, velocity_limits: ArrayLike | None,
                  acceleration_limits: ArrayLike | None) -> tuple[float, float]:
    """The largest ṡ and s̈ of a path parameter ``q0 + s Δq`` that keep every moving joint
    within its limits (checked; inf when none binds)."""
    velocity = _rates(velocity_limits, delta.size, "velocity_limits", positive=True)
    acceleration = _rates(acceleration_limits, delta.size, "acceleration_limits", positive=True)
    moving = delta != 0
    d = np.abs(delta[moving])
    return (float(np.min(velocity[moving] / d, initial=np.inf)),
            float(np.min(acceleration[moving] / d, initial=np.inf)))


def quintic(q0: ArrayLike, q1: ArrayLike, *, duration: float | None = None,
            qd0: ArrayLike | None = None, qd1: ArrayLike | None = None,
            qdd0: ArrayLike | None = None, qdd1: ArrayLike | None = None,
            velocity_limits: ArrayLike | None = None,
            acceleration_limits: ArrayLike | None = None, samples: int | None = None,
            rate: float | None = None) -> Trajectory:
    """The quintic polynomial from ``q0`` to ``q1`` (dof,) with the boundary velocities and
    accelerations ``qd0, qd1, qdd0, qdd1`` (default 0), over ``duration`` s (the Robotics
    Toolbox's ``jtraj``); or, at rest at both ends, in the least time that keeps every joint
    within ``velocity_limits`` and ``acceleration_limits`` (dof,; rad/s, rad/s², inf: none):
    ``T = max_j max(15/8 |Δq_j| / v_j, √(10/√3 |Δq_j| / a_j))``.

    Parameters
    ----------
    q0 : array_like, shape (dof,)
        The start: rad (revolute), m (prismatic).
    q1 : array_like, shape (dof,)
        The end: rad (revolute), m (prismatic).
    duration : float, optional
        Seconds (or give both limits instead).
    qd0 : array_like, shape (dof,), optional
        Velocity at the start, rad/s or m/s.
    qd1 : array_like, shape (dof,), optional
        Velocity at the end.
    qdd0 : array_like, shape (dof,), optional
        Acceleration at the start, rad/s² or m/s².
    qdd1 : array_like, shape (dof,), optional
        Acceleration at the end.
    velocity_limits : array_like, shape (dof,), optional
        Velocity limits: rad/s (revolute), m/s (prismatic); inf where none.
    acceleration_limits : array_like, shape (dof,), optional
        Acceleration limits: rad/s² (revolute), m/s² (prismatic); inf where none.
    samples : int, optional
        Samples in all, equally spaced from 0 to the duration (default 100).
    rate : float, optional
        Samples per second (Hz) instead: every 1 / rate s, the duration itself last.

    Returns
    -------
    Trajectory
        t (N,) s; q, qd, qdd (N, dof) in rad, rad/s, rad/s² or m, m/s, m/s²; the duration.
    """
    start, delta = _ends(q0, q1)
    dof = start.size
    v0, v1 = _rates(qd0, dof, "qd0"), _rates(qd1, dof, "qd1")
    a0, a1 = _rates(qdd0, dof, "qdd0"), _rates(qdd1, dof, "qdd1")
    if _timing(duration, velocity_limits, acceleration_limits):
        if np.any(v0) or np.any(v1) or np.any(a0) or np.any(a1):
            raise ArgumentError("a quintic timed by limits is at rest at both ends: give "
                                "duration for boundary velocities or accelerations",
                                location=("duration",))
        v_max, a_max = _limit_ratios(delta, velocity_limits, acceleration_limits)
        if math.isinf(v_max) and math.isinf(a_max) and np.any(delta):
            raise ArgumentError("velocity_limits: a finite velocity or acceleration limit on "
                                "some moving joint is needed", location=("velocity_limits",))
        T = max(QUINTIC_PEAK_VELOCITY / v_max, math.sqrt(QUINTIC_PEAK_ACCELERATION / a_max))
    else:
        T = _duration(duration)
    t = sample_times(T, samples, rate)
    if T == 0:
        return _scaled(t, start, delta, np.zeros(1), np.zeros(1), np.zeros(1), 0.0)
    # q(t) = Σ c_k t^k; c_3..c_5 from q, q̇, q̈ at t = T
    c = np.empty((6, dof))
    c[0], c[1], c[2] = start, v0, a0 / 2
    c[3] = (20 * delta - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T**2) / (2 * T**3)
    c[4] = (-30 * delta + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T**2) / (2 * T**4)
    c[5] = (12 * delta - 6 * (v1 + v0) * T - (a0 - a1) * T**2) / (2 * T**5)
    powers = t[:, None] ** np.arange(6)
    k = np.arange(6.0)
    return Trajectory(t=t, q=powers @ c, qd=powers[:, :5] @ (k[1:, None] * c[1:]),
                      qdd=powers[:, :4] @ ((k[2:] * k[1:-1])[:, None] * c[2:]), duration=T)


def trapezoidal(q0: ArrayLike, q1: ArrayLike, *, duration: float | None = None,
                velocity_limits: ArrayLike | None = None,
                acceleration_limits: ArrayLike | None = None, samples: int | None = None,
                rate: float | None = None) -> Trajectory:
    """A trapezoidal velocity profile (linear segment with parabolic blends, LSPB) from rest
    at ``q0`` to rest at ``q1`` (dof,), every joint in phase on the straight line: over
    ``duration`` s with blends of a third of it (peak velocity 1.5 Δq / T, the Robotics
    Toolbox's default), or in the least time within ``velocity_limits`` and
    ``acceleration_limits`` (dof,; inf: none) — a triangle when the top speed is not reached.

    Parameters
    ----------
    q0 : array_like, shape (dof,)
        The start: rad (revolute), m (prismatic).
    q1 : array_like, shape (dof,)
        The end: rad (revolute), m (prismatic).
    duration : float, optional
        Seconds (or give both limits instead).
    velocity_limits : array_like, shape (dof,), optional
        Velocity limits: rad/s (revolute), m/s (prismatic); inf where none.
    acceleration_limits : array_like, shape (dof,), optional
        Acceleration limits: rad/s² (revolute), m/s² (prismatic); inf where none.
    samples : int, optional
        Samples in all, equally spaced from 0 to the duration (default 100).
    rate : float, optional
        Samples per second (Hz) instead: every 1 / rate s, the duration itself last.

    Returns
    -------
    Trajectory
        t (N,) s; q, qd, qdd (N, dof) in rad, rad/s, rad/s² or m, m/s, m/s²; the duration.
    """
    start, delta = _ends(q0, q1)
    if _timing(duration, velocity_limits, acceleration_limits):
        v_max, a_max = _limit_ratios(delta, velocity_limits, acceleration_limits)
        if math.isinf(a_max) and np.any(delta):
            raise ArgumentError("acceleration_limits: a finite limit on some moving joint "
                                "is needed", location=("acceleration_limits",))
        if v_max * v_max >= a_max:  # the top speed is not reached: a triangle
            blend = math.sqrt(1 / a_max)
            T = 2 * blend
        else:
            blend = v_max / a_max
            T = 1 / v_max + blend
    else:
        T = _duration(duration)
        blend = T / 3
    t = sample_times(T, samples, rate)
    if T == 0:
        return _scaled(t, start, delta, np.zeros(1), np.zeros(1), np.zeros(1), 0.0)
    speed = 1 / (T - blend)
    accel = speed / blend
    rise, fall = t < blend, t > T - blend
    left = np.where(rise, t, 0.0)
    right = np.where(fall, T - t, 0.0)
    s = np.where(rise, accel * left**2 / 2,
                 np.where(fall, 1 - accel * right**2 / 2, speed * (t - blend / 2)))
    sd = np.where(rise, accel * left, np.where(fall, accel * right, speed))
    sdd = np.where(rise, accel, np.where(fall, -accel, 0.0))
    return _scaled(t, start, delta, s, sd, sdd, T)


def via_points(points: ArrayLike, *, durations: ArrayLike | None = None,
               velocity_limits: ArrayLike | None = None, blend: ArrayLike | None = None,
               acceleration_limits: ArrayLike | None = None, samples: int | None = None,
               rate: float | None = None) -> Trajectory:
    """Straight segments through ``points`` (M + 1, dof) — the first the start, the last the
    goal —, each joint at constant velocity between them, joined by quintic blends that cut
    the corners: the Robotics Toolbox's ``mstraj``, at rest at both ends.

    Segment k lasts ``durations[k]`` s (M,), or as long as its slowest joint needs within
    ``velocity_limits`` (dof,). The blend at point k lasts ``blend`` s (a number, or (M + 1,)),
    or the least time within ``acceleration_limits`` (dof,): a blend from velocity ``va`` to
    ``vb`` over ``b`` s has ``q̈`` at most ``1.5 |vb − va| / b``. Segments are lengthened where
    their blends would overlap. The line through point k passes it half the first blend after
    it would at a start in motion: the trajectory starts at rest at the first point at t = 0,
    reaches the line at ``blend[0]``, and ends at rest at the last.

    Parameters
    ----------
    points : array_like, shape (M + 1, dof)
        The start, the via points and the goal: rad (revolute), m (prismatic).
    durations : array_like, shape (M,), optional
        Seconds per segment (or give ``velocity_limits``).
    velocity_limits : array_like, shape (dof,), optional
        Velocity limits: rad/s (revolute), m/s (prismatic); inf where none.
    blend : float or array_like, shape (M + 1,), optional
        Seconds of the blend at each point (or give ``acceleration_limits``).
    acceleration_limits : array_like, shape (dof,), optional
        Acceleration limits: rad/s² (revolute), m/s² (prismatic); inf where none.
    samples : int, optional
        Samples in all, equally spaced from 0 to the duration (default 100).
    rate : float, optional
        Samples per second (Hz) instead: every 1 / rate s, the duration itself last.

    Returns
    -------
    Trajectory
        t (N,) s; q, qd, qdd (N, dof) in rad, rad/s, rad/s² or m, m/s, m/s²; the duration.
    """
    P = np.asarray(points, dtype=np.float64)
    if P.ndim != 2 or P.shape[0] < 2 or P.shape[1] < 1:
        raise ArgumentError(f"points: expected (M + 1, dof) with M ≥ 1, got shape {P.shape}",
                            location=("points",))
    if not np.isfinite(P).all():
        row, col = np.argwhere(~np.isfinite(P))[0].tolist()
        raise ArgumentError(f"points: NaN or infinity at point {row}, joint {col}",
                            location=("points", row, col))
    M, dof = P.shape[0] - 1, P.shape[1]
    steps = np.diff(P, axis=0)
    if (durations is None) == (velocity_limits is None):
        raise ArgumentError("give durations or velocity_limits", location=("durations",))
    if (blend is None) == (acceleration_limits is None):
        raise ArgumentError("give blend or acceleration_limits", location=("blend",))
    if durations is not None:
        T = _rates(durations, M, "durations", positive=True)
        if not np.isfinite(T).all():
            raise ArgumentError("durations: finite values only", location=("durations",))
    else:
        speed = _rates(velocity_limits, dof, "velocity_limits", positive=True)
        T = np.max(np.abs(steps) / speed, axis=1)
        unbounded = (T == 0) & np.any(steps != 0, axis=1)
        if unbounded.any():
            k = int(np.flatnonzero(unbounded)[0])
            raise ArgumentError(f"velocity_limits: segment {k} moves only joints without a "
                                "finite limit: give durations", location=("velocity_limits",))
    amax = None if acceleration_limits is None else _rates(
        acceleration_limits, dof, "acceleration_limits", positive=True)
    b = None if blend is None else _rates(blend, M + 1, "blend", positive=True)
    if b is not None and not np.isfinite(b).all():
        raise ArgumentError("blend: finite values only", location=("blend",))
    for _ in range(MAX_FIT_ROUNDS):
        v = _segment_velocities(steps, T)
        widths = _blend_times(v, amax) if b is None else b
        needed = (widths[:-1] + widths[1:]) / 2
        if np.all(needed * (1 - 1e-12) <= T):
            break
        if durations is not None:
            k = int(np.argmax(needed - T))
            raise ArgumentError(f"durations: segment {k} lasts {T[k]:.6g} s, less than its "
                                f"blends need ({needed[k]:.6g} s)", location=("durations", k))
        T = np.maximum(T, needed)
    else:  # pragma: no cover (each round lowers the velocities; measured: < 10 rounds)
        raise ArgumentError("blends and segments could not be fitted", location=("blend",))
    return _evaluate(P, v, T, widths, samples, rate)


def _segment_velocities(steps: FloatArray, T: FloatArray) -> FloatArray:
    """Velocities (M + 2, dof): at rest before the first point, each segment's, at rest
    after the last."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inner = np.where(T[:, None] > 0, steps / T[:, None], 0.0)
    rest = np.zeros((1, steps.shape[1]))
    return np.vstack([rest, inner, rest])


def _blend_times(v: FloatArray, amax: FloatArray | None) -> FloatArray:
    """The least blend at each point (M + 1,) that keeps ``q̈`` within ``amax``."""
    assert amax is not None  # via_points takes blend or acceleration_limits
    change = np.abs(np.diff(v, axis=0))
    need = BLEND_PEAK_ACCELERATION * change / amax
    widths: FloatArray = np.max(np.where(change > 0, need, 0.0), axis=1)
    return widths


def _evaluate(P: FloatArray, v: FloatArray, T: FloatArray, b: FloatArray,
              samples: int | None, rate: float | None) -> Trajectory:
    """Sample the lines and blends: knot k at ``c_k = b_0/2 + Σ_{i<k} T_i``; the line into
    it is ``P_k + v_k (t − c_k)``; the blend replaces it on ``|t − c_k| < b_k/2`` by the
    quintic whose velocity goes from ``v_k`` to ``v_{k+1}`` as the smoothstep ``3σ² − 2σ³``."""
    knots = b[0] / 2 + np.concatenate([[0.0], np.cumsum(T)])
    duration = float(knots[-1] + b[-1] / 2)
    t = sample_times(duration, samples, rate)
    line = np.clip(np.searchsorted(knots, t), 1, len(knots) - 1)  # the segment t lies on
    q = P[line] + v[line] * (t - knots[line])[:, None]
    qd, qdd = v[line].copy(), np.zeros_like(q)
    nearest = np.where(np.abs(t - knots[line - 1]) < np.abs(t - knots[line]), line - 1, line)
    sigma = (t - knots[nearest] + b[nearest] / 2) / np.where(b[nearest] > 0, b[nearest], 1.0)
    blending = (sigma >= 0) & (sigma <= 1) & (b[nearest] > 0)
    k, sg = nearest[blending], sigma[blending][:, None]
    va, vb, width = v[k], v[k + 1], b[k][:, None]
    begin = P[k] - va * width / 2
    q[blending] = begin + width * (va * sg + (vb - va) * (sg**3 - sg**4 / 2))
    qd[blending] = va + (vb - va) * (3 * sg**2 - 2 * sg**3)
    qdd[blending] = (vb - va) * (6 * sg - 6 * sg**2) / width
    return Trajectory(t=t, q=q, qd=qd, qdd=qdd, duration=duration)
