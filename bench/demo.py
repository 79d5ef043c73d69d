"""The demo network: one 1 Mbit/s line, N periodic nodes at 250 Hz, each its own process.

It is the README's first command until the PALExo scenarios land, and the network that the
determinism test and the kernel benchmark run: every node sends two 8-byte frames per 4 ms
period, with phases and payloads drawn from a seed derived from the run's seed.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from bench.bus.config import KernelConfig, LineSpec
from bench.bus.reports import KernelStats
from bench.bus.server.launcher import KernelProcess
from bench.procs import Child, ChildGroup, one_cpu
from bench.units import NS_PER_S

DEMO_LINE = "demo"


@dataclass
class DemoRun:
    report: KernelStats
    wall_s: float
    node_exit_codes: list[int]


def node_ids(index: int) -> tuple[int, int]:
    """Two IDs per node, interleaved so node priorities differ: 0x100+i and 0x200+i."""
    return 0x100 + index, 0x200 + index


def run_demo(
    nodes: int = 16,
    duration_s: float = 2.0,
    seed: int = 1,
    clock: str = "virtual",
    log_path: Path | None = None,
    aligned: bool = False,
    workdir: Path | None = None,
    pin: bool = True,
    phase_us: int | None = None,
) -> DemoRun:
    """Start a kernel and ``nodes`` node processes, run ``duration_s`` of bus time, report.

    ``pin`` places the kernel and the nodes on one CPU (faster in lockstep; see
    :func:`bench.procs.one_cpu`); ``phase_us`` gives every node the same phase (SYNC-driven).
    """
    cpus = one_cpu() if pin else None
    with tempfile.TemporaryDirectory(prefix="hil-demo-", dir=workdir) as tmp:
        socket_path = Path(tmp) / "kernel.sock"
        config = KernelConfig(
            lines=[LineSpec(DEMO_LINE, 1_000_000)], clock=clock, socket_path=socket_path,
            participants=nodes, until_ns=round(duration_s * NS_PER_S), log_path=log_path,
            stats_path=Path(tmp) / "stats.json",
        )
        with ChildGroup() as group:
            kernel = KernelProcess(config, cpus)
            group.add(kernel)
            started = time.monotonic()
            children = [
                group.add(Child.python(
                    f"node-{i:02d}", _node_args(i, seed, socket_path, aligned, phase_us), cpus=cpus
                ))
                for i in range(nodes)
            ]
            kernel.wait(timeout=600)
            wall = time.monotonic() - started
            codes = [child.wait(timeout=30) for child in children]
            return DemoRun(kernel.report(), wall, codes)


def _node_args(
    index: int, seed: int, socket_path: Path, aligned: bool, phase_us: int | None
) -> list[str]:
    args = [
        "-m", "firmware_emulators.periodic_node", "--name", f"node-{index:02d}",
        "--line", DEMO_LINE, "--ids", ",".join(hex(i) for i in node_ids(index)),
        "--seed", str(seed * 1000 + index), "--socket", str(socket_path),
    ]
    if phase_us is not None:
        args += ["--phase-us", str(phase_us)]
    return [*args, "--aligned"] if aligned else args
