"""Each operation's cost, from its validated request and its chain's size, before the chain
is built or anything computed (:class:`service.api.budget.Cost`).

The factors were measured: see :mod:`service.api.budget` for the units and
``tests/service/test_work_memory.py`` for the peaks these estimates hold.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from kinematics import IK_ITERATIONS, IK_RESTARTS
from service.api.budget import Cost
from service.api.chains import ChainSize
from service.api.schemas import (
    AnalysisRequest,
    GeometryRequest,
    IKRequest,
    JacobianRequest,
    SimulateRequest,
    TrajectoryRequest,
    TransformRequest,
    VelocityRequest,
    WorkspaceRequest,
)

IK_STEP_SHARE = 4
"""An IK iteration costs about ``n_links + dof²/2`` link steps (its pose, Jacobian and
damped solve: 0.76 µs for the Panda); an IK request counts a quarter of its worst case
(every attempt running all its iterations) against the event loop's share, since its attempts
stop at the first success or after 8 iterations without progress. So one goal with the
default 100 restarts stays on the loop (measured worst: an unreachable goal, 2 ms), and
anything larger goes to a compute process."""
PAIR_STEPS = 75
"""What the analysis of one pair of joints (coincident or parallel axes, a Python step of
about 1.5 µs) costs in link steps (about 20 ns each): 256 joints × 9 configurations, 294,000
pairs, took 455 ms on the event loop before they were counted."""
WORKSPACE_STEP_SHARE = 15
"""A workspace sample costs its frame's pose and J (about 1 link step a link) and two Gram
matrices with their Cholesky and extreme eigenvalues: at most 15 link steps a link
(measured 1.1 µs a sample for the 7-joint arm; 2.9 µs when the eigenvalues were by Jacobi
rotations)."""
GRID_FLOATS = 18
"""Floats a voxel holds while a map is made: the grid (8: its record of count, sums, maxima
and bins) and the result's arrays (10)."""


def configurations(q: Sequence[Any] | None) -> int:
    """Configurations in a validated q: a batch's length, else one (a default q too)."""
    return len(q) if q and isinstance(q[0], list) else 1


def small(request: Any, size: ChainSize) -> Cost:
    """A chain's description, a report, a check: one configuration, a few of its poses."""
    return Cost(17 * size.n_links + 6 * size.dof, size.n_links)


def geometry(request: GeometryRequest, size: ChainSize) -> Cost:
    N = configurations(request.q)
    frames = size.n_links + 1 if request.frames is None else len(request.frames)
    links, poses = "link_transforms" in request.include, "base_transforms" in request.include
    numbers = N * (16 * size.n_links * links + 16 * frames * poses
                   + (6 * size.dof if request.jacobian is not None else 0))
    return Cost(numbers, N * size.n_links, inputs=N * size.dof,
                floats=numbers)  # each output computed, then copied out


def transform(request: TransformRequest, size: ChainSize) -> Cost:
    N = configurations(request.q)
    return Cost(16 * N, N * size.n_links, inputs=N * size.dof,
                floats=64 * N)  # two poses, an inverse, the product


def jacobian(request: JacobianRequest, size: ChainSize) -> Cost:
    N, dof, rates = configurations(request.q), size.dof, request.qdot is not None
    relaid = (request.point is not None or request.representation != "geometric"
              or request.reference != "base" or request.rows != "angular_first")
    return Cost(N * (7 * dof + 16 * request.include_pose + (6 * dof + 6 if rates else 0)),
                N * size.n_links * (1 + 3 * rates), inputs=N * dof * (1 + rates),
                floats=N * (6 * dof + 16) * (relaid + 4 * rates))  # J moved, J-dot


def velocity(request: VelocityRequest, size: ChainSize) -> Cost:
    N = configurations(request.q)
    return Cost(6 * N, N * size.n_links, inputs=2 * N * size.dof,
                floats=N * (6 * size.dof + 16) * 3)  # J, moved


def analysis(request: AnalysisRequest, size: ChainSize) -> Cost:
    N, dof = configurations(request.q), size.dof
    return Cost(N * (6 + 36 + 2 * dof + 8),
                20 * N * size.n_links + PAIR_STEPS * N * dof * (dof - 1) // 2,
                inputs=N * dof, floats=N * (6 * dof + 16) * 4 + N * dof * dof)  # J, SVD


def ik(request: IKRequest, size: ChainSize) -> Cost:
    N = 1 if request.goals is None else len(request.goals)
    n_links, dof = size.n_links + (request.tool is not None), size.dof
    iterations = N * request.max_iterations * (1 + request.restarts)  # at the most
    return Cost(N * (dof + 5) + request.solutions * dof,  # q, 4 figures, the goal's change
                iterations * (n_links + dof * dof // 2) // IK_STEP_SHARE,
                inputs=N * 16 + (0 if request.q0 is None else configurations(request.q0) * dof),
                floats=N * (2 * dof + 32))  # q0, random starts, goals, errors


def simulate(request: SimulateRequest, size: ChainSize) -> Cost:
    N = 1 if request.goals is None else len(request.goals)
    n_links, dof = size.n_links + (request.tool is not None), size.dof
    steps = simulation_steps(request)
    return Cost(steps * N * (2 * dof + 5) + N, steps * N * n_links * 3,
                inputs=N * 16 + configurations(request.q0) * dof,
                # each step: the pose, J, the solve; kept, then stacked: q, q-dot, the pose,
                # two errors
                floats=N * (6 * dof + 16) * 2 + 2 * steps * N * (2 * dof + 18))


def simulation_steps(request: SimulateRequest) -> int:
    """Euler steps of a simulation, the first state included."""
    return math.ceil(request.duration / request.dt) + 1


DEFAULT_SAMPLES = 100
"""A trajectory's samples when it asks for neither a number nor a rate (the library's)."""
TRAJECTORY_FLOATS = 12
"""Working floats per joint and sample of a joint trajectory: q, q̇, q̈, the path
parameter's three and the limit checks' masks and temporaries."""
LINE_FLOATS = 96
"""…and per sample of a Cartesian line, beyond the joint ones: its pose, the goal handed to
the solver, the normal equations of q̇ and q̈ and their temporaries (with 12 per joint
more: its Jacobian and J-dot). Measured: 174 MiB at the peak for 100,000 samples of the
Panda, estimated 210 MiB."""


def samples_at(duration: float, rate: float) -> int:
    """Samples of ``duration`` s at ``rate`` Hz, both ends included (at most)."""
    return math.floor(duration * rate + 1e-9) + 2


def trajectory(request: TrajectoryRequest, size: ChainSize) -> Cost:
    """From the samples asked for; a rate over a duration the limits decide is counted (and
    checked again) once that duration is known, by :func:`trajectory_of`."""
    if request.samples is not None:
        samples = request.samples
    elif request.rate is not None:
        samples = 2 if request.duration is None else samples_at(request.duration, request.rate)
    else:
        samples = DEFAULT_SAMPLES
    return trajectory_of(samples, size, request.space == "cartesian",
                         via=0 if request.via is None else len(request.via))


def trajectory_of(samples: int, size: ChainSize, cartesian: bool, via: int = 0) -> Cost:
    """A trajectory of ``samples``: t, q, q̇, q̈ answered (and the path parameter of a line);
    a line's work is an IK of at most :data:`IK_ITERATIONS` per sample, three with
    :data:`IK_RESTARTS` (the first sample, and twice where it fails)."""
    dof, n_links = size.dof, size.n_links + cartesian
    numbers = samples * (1 + 3 * dof + cartesian)
    if not cartesian:
        return Cost(numbers, samples * dof, inputs=via * dof,
                    floats=TRAJECTORY_FLOATS * samples * dof)
    iterations = samples * IK_ITERATIONS + 3 * IK_ITERATIONS * (IK_RESTARTS + 1)
    return Cost(numbers, iterations * (n_links + dof * dof // 2) // IK_STEP_SHARE,
                floats=samples * (LINE_FLOATS + 12 * dof))


def workspace(request: WorkspaceRequest, size: ChainSize) -> Cost:
    """The samples' work; the grid's memory needs the chain's reach: :func:`workspace_grid`."""
    return Cost(0, request.samples * size.n_links * WORKSPACE_STEP_SHARE)


def workspace_grid(samples: int, voxels: int) -> Cost:
    """A map's grid and answer, once the chain (its reach) gives the number of voxels."""
    return Cost(min(samples, voxels) * 8, 0, floats=voxels * GRID_FLOATS)
