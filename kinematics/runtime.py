"""The compiled code at run time: load it before the first call, and choose how many threads
a large batch uses."""

from __future__ import annotations

from collections.abc import Callable

from . import _kernel
from .robots import assignment_arm

__all__ = ["Progress", "set_threads", "threads", "warm_up"]

Progress = Callable[[int, int, str], None]
"""Told of each step of :func:`warm_up` before it runs: ``(step, steps, what)``, the step
counted from 1."""


def warm_up(parallel: bool = False, progress: Progress | None = None) -> None:
    """Compile, or load from the cache, every compiled variant a call can reach (forward
    kinematics, Jacobians, J-dot, IK, workspace maps), so that no later call pays for it
    (how long it takes from the cache and without it: ``benchmarks/bench_coldstart.py``).
    ``parallel`` also loads the multi-threaded batch variant.

    Parameters
    ----------
    parallel : bool
        Also the multi-threaded batch variant.
    progress : Progress, optional
        Told of each step before it runs (a log of the progress).

    Returns
    -------
    None
    """
    robot = assignment_arm()

    def maps() -> None:
        from .workspace import workspace  # its kernel too (both variants of the condition)

        for condition in (True, False):
            workspace(robot.chain, 8, 0.5, condition=condition)

    steps = [*_kernel.warm_up_steps(robot.chain, robot.q, parallel=parallel),
             ("workspace maps", maps)]
    for number, (what, step) in enumerate(steps, 1):
        if progress is not None:
            progress(number, len(steps), what)
        step()


def set_threads(count: int) -> None:
    """Use ``count`` threads for batches larger than one chunk of 256 configurations (1:
    serial, the default). Results are identical however many threads.

    Parameters
    ----------
    count : int
        At least 1.

    Returns
    -------
    None
    """
    _kernel.set_threads(count)


def threads() -> int:
    """The threads a large batch uses (:func:`set_threads`).

    Returns
    -------
    int
        The count.
    """
    return _kernel.threads()
