"""Real-time scheduling where the machine grants it: SCHED_FIFO priorities and locked memory,
as real-time Linux HIL rigs run their loops.

Asked for with ``--rt-priority N`` (and ``--mlock``) on a realtime run. What was granted is
reported, never assumed: without the privilege (CAP_SYS_NICE, an RLIMIT_RTPRIO, or a
container that forbids it) each process keeps the normal scheduler and the report says why.
Linux's real-time throttling (``/proc/sys/kernel/sched_rt_runtime_us``, 95 % by default)
keeps a runaway loop from taking the whole machine.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
from collections import Counter

MLOCK_ENV = "HIL_BENCH_MLOCK"
MCL_CURRENT, MCL_FUTURE = 1, 2
_locked: list[str] = []


def set_fifo(pids: dict[str, int], priority: int) -> dict[str, str]:
    """SCHED_FIFO at ``priority`` for each process; per name what was granted or why not."""
    granted: dict[str, str] = {}
    for name, pid in pids.items():
        try:
            os.sched_setscheduler(pid, os.SCHED_FIFO, os.sched_param(priority))
        except ProcessLookupError:
            granted[name] = "gone"
        except OSError as exc:
            granted[name] = f"refused ({exc.strerror or exc})"
        else:
            granted[name] = f"SCHED_FIFO {priority}"
    return granted


def locked_kb(pid: int) -> int | None:
    """How much of a process's memory is locked (``VmLck``), None if it is gone."""
    try:
        with open(f"/proc/{pid}/status") as status:
            for line in status:
                if line.startswith("VmLck:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return 0


def lock_memory() -> str:
    """mlockall(MCL_CURRENT | MCL_FUTURE) for this process: page faults cannot stall it."""
    libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
    if libc.mlockall(MCL_CURRENT | MCL_FUTURE) != 0:
        return f"refused ({os.strerror(ctypes.get_errno())})"
    return "locked"


def lock_memory_if_asked() -> None:
    """Called as each process of a run starts: locks its memory when the run asked for it
    (``HIL_BENCH_MLOCK=1`` in its environment), once."""
    if os.environ.get(MLOCK_ENV) == "1" and not _locked:
        _locked.append(lock_memory())


def summary(granted: dict[str, str]) -> str:
    """``3 of 3 processes: SCHED_FIFO 11 x1; SCHED_FIFO 10 x2`` (or what was refused)."""
    ok = sum(what.startswith("SCHED_FIFO") for what in granted.values())
    kinds = Counter(granted.values())
    return f"{ok} of {len(granted)} processes: " + "; ".join(
        f"{what} x{count}" for what, count in sorted(kinds.items(), reverse=True))
