"""Start a kernel as a child process and wait until it listens (scenarios, tests, demos)."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from bench.bus.config import KernelConfig
from bench.bus.server.kernel_main import READY_PREFIX
from bench.errors import ConfigError
from bench.procs import Child
from bench.units import NS_PER_S

START_TIMEOUT_S = 30.0


def kernel_argv(config: KernelConfig) -> list[str]:
    argv = ["-m", "bench", "bus", "--clock", config.clock, "--socket", str(config.socket_path)]
    for line in config.lines:
        argv += ["--line", f"{line.name}:{line.bitrate}"]
    if not config.lines:
        argv.append("--no-lines")
    for link in config.serial:
        argv += ["--serial", f"{link.name}:{link.baud}"]
    if config.participants:
        argv += ["--participants", str(config.participants)]
    if config.until_ns is not None:
        argv += ["--until", repr(config.until_ns / NS_PER_S)]
    argv += ["--watchdog", repr(config.watchdog_s), "--tx-queue", str(config.tx_queue)]
    if config.log_path:
        argv += ["--log", str(config.log_path)]
    if config.stats_path:
        argv += ["--stats", str(config.stats_path)]
    for fault in config.faults:
        argv += ["--fault", fault.text]
    return argv


class KernelProcess(Child):
    """A ``hil-bench bus`` child; ``report()`` reads its ``--stats`` file after it ends."""

    def __init__(self, config: KernelConfig, cpus: set[int] | None = None,
                 env: dict[str, str] | None = None) -> None:
        self.config = config
        super().__init__("kernel", [sys.executable, *kernel_argv(config)], env, cpus)
        self.wait_for_line(READY_PREFIX, START_TIMEOUT_S)

    @property
    def socket_path(self) -> Path:
        return self.config.socket_path

    def report(self) -> dict[str, Any]:
        if self.config.stats_path is None:
            raise ConfigError("start the kernel with stats_path to read its report")
        report: dict[str, Any] = json.loads(self.config.stats_path.read_text())
        return report
