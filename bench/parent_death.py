"""A child that dies with its parent (Linux ``PR_SET_PDEATHSIG``): whatever ends the parent,
SIGKILL ends the child, so a ``hil-bench run`` killed with SIGKILL or SIGHUP leaves no board
running. Below :mod:`bench.procs` (the children it starts), :mod:`bench.forkserver` (the
children it forks) and the campaign's process pool.
"""

from __future__ import annotations

import ctypes
import os
import signal
from collections.abc import Callable

PR_SET_PDEATHSIG = 1


def _prctl() -> Callable[..., int] | None:
    try:
        prctl: Callable[..., int] = ctypes.CDLL(None, use_errno=True).prctl
        return prctl
    except (OSError, AttributeError):  # not Linux: children end when their kernel link closes
        return None


_PRCTL = _prctl()  # looked up before any fork: the child only calls it


def tied_to_parent(death_signal: int = signal.SIGKILL) -> Callable[[], None]:
    """A ``preexec_fn``: the child gets ``death_signal`` when the parent dies, and SIGINT at
    its default. It runs between fork and exec, so it calls nothing that takes a lock."""
    parent = os.getpid()

    def preexec() -> None:
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        if _PRCTL is not None:
            _PRCTL(PR_SET_PDEATHSIG, death_signal)
            if os.getppid() != parent:  # the parent died before the call: end as it would
                os.kill(os.getpid(), death_signal)

    return preexec


def die_with(parent: int) -> None:
    """For a worker the bench does not start itself (a process pool's ``initializer``, with
    ``os.getpid()`` of the pool's owner): SIGKILL when that parent dies, as a :class:`Child`
    gets; a campaign killed with SIGKILL leaves no worker running its cells."""
    if _PRCTL is not None:
        _PRCTL(PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent:  # the parent died before the call
        os.kill(os.getpid(), signal.SIGKILL)
