"""Start a kernel as a child process and wait until it listens (scenarios, tests, demos)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from bench.bus.config import KernelConfig
from bench.bus.reports import KernelStats
from bench.bus.server.kernel_main import READY_PREFIX
from bench.errors import ConfigError
from bench.procs import Child

START_TIMEOUT_S = 30.0


def kernel_argv(config: KernelConfig) -> list[str]:
    """``hil-bench bus`` with the whole configuration as one JSON text, read back as is."""
    return ["-m", "bench", "bus", "--config", config.to_json()]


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

    def report(self) -> KernelStats:
        if self.config.stats_path is None:
            raise ConfigError("start the kernel with stats_path to read its report")
        report: KernelStats = json.loads(self.config.stats_path.read_text())
        return report
