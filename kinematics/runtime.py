"""The compiled code at run time: load it before the first call, and choose how many threads
a large batch uses."""

from __future__ import annotations

from . import _kernel
from .robots import assignment_arm

__all__ = ["set_threads", "threads", "warm_up"]


def warm_up(parallel: bool = False) -> None:
    """Compile, or load from the cache, every compiled variant a call can reach (forward
    kinematics, Jacobians, J-dot, IK, workspace maps), so that no later call pays for it:
    about 0.5 s from the cache, 10-20 s the first time after an install. ``parallel`` also
    loads the multi-threaded batch variant.

    Parameters
    ----------
    parallel : bool
        Also the multi-threaded batch variant.

    Returns
    -------
    None
    """
    robot = assignment_arm()
    _kernel.warm_up(robot.chain, robot.q, parallel=parallel)
    from .workspace import workspace  # its kernel too (both variants of the condition)

    for condition in (True, False):
        workspace(robot.chain, 8, 0.5, condition=condition)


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
