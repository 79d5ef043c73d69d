"""Running a kernel from start to end: listen, announce, serve, close, report."""

from __future__ import annotations

import threading

from bench.bus.config import KernelConfig
from bench.bus.reports import KernelStats
from bench.bus.rt_sched import lock_memory_if_asked
from bench.bus.server.kernel import Kernel

READY_PREFIX = "hil-bench bus: listening on "


def announcement(kernel: Kernel) -> str:
    lines = ", ".join(f"{line.name}@{line.bitrate}" for line in kernel.lines)
    return f"{READY_PREFIX}{kernel.socket_path} (clock {kernel.config.clock}; lines {lines})"


def serve(config: KernelConfig, announce: bool = False) -> KernelStats:
    """Serve one run and return its report. ``announce`` prints the ready line on stdout,
    which :class:`~bench.bus.server.launcher.KernelProcess` waits for."""
    lock_memory_if_asked()  # a run started with --mlock
    kernel = Kernel(config)
    kernel.listen()
    try:
        if threading.current_thread() is threading.main_thread():
            kernel.install_signal_handlers()
        if announce:
            print(announcement(kernel), flush=True)
        kernel.serve_forever()
        return kernel.report()
    finally:
        kernel.close()
