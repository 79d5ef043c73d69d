"""Run the PALExo network: the kernel with both 1 Mbit/s lines, the master and its 15 nodes
(16 board processes), the plant and the host, for a scenario's duration of bus time. What
comes back is what the measurements need: the bus log (BLF, every line), the plant's truth,
every board's report and the kernel's statistics.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from collections.abc import Sequence
from contextlib import nullcontext, suppress
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import can
import numpy as np

from bench.bus.config import KernelConfig, LineSpec
from bench.bus.handlers import STARTED_PREFIX
from bench.bus.launcher import START_TIMEOUT_S, KernelProcess
from bench.bus.observers import LineObservers
from bench.errors import BenchError, BenchTimeoutError, RunInterrupted
from bench.procs import Child, ChildGroup, one_cpu
from bench.scenarios.progress import BusProgress
from firmware_emulators.firmware.palexo.network import CYCLE_NS, LINES, nodes, require_dbc
from firmware_emulators.firmware.palexo.nodes import MOTOR_OUTPUT_NS
from firmware_emulators.plant.palexo.plant import STEP_NS

if TYPE_CHECKING:
    from bench.record.session import RecordingSession

MASTER = "Master"
# The plant wakes twice a control cycle (firmware_emulators/plant/stepping.py): at the first
# step that sees the drivers' new currents (their ISR's end, rounded up), to publish the state
# the sensors sample next, and at the sensors' instant, to compute the rest of the cycle beside
# them on the other CPU.
PLANT_CYCLE = CYCLE_NS // STEP_NS
PLANT_WAKES = (0, -(-MOTOR_OUTPUT_NS // STEP_NS) % PLANT_CYCLE)


@dataclass(frozen=True)
class Setup:
    """What one run is: the wearer's motion, the master's mode, law, compensation, load."""

    motion: str
    mode: str
    controller: str = "smc-dob"
    compensation: str = "identified"
    load: float = 0.0
    duration_s: float = 6.0
    seed: int = 1
    clock: str = "virtual"
    master_extra_cycles: int = 0  # a firmware variant: extra cycles per control ISR
    node_params: tuple[tuple[str, str, str], ...] = ()  # (node, key, value): faults, variants
    plant_windowed: bool = True  # the plant woken at PLANT_WAKES of each cycle (False: every step)


@dataclass
class Run:
    setup: Setup
    log_path: Path
    truth: dict[str, np.ndarray]
    boards: dict[str, dict[str, Any]]
    kernel: dict[str, Any]
    wall_s: float  # from bus time's start until every process has ended
    startup_s: float  # starting the 19 processes until bus time starts

    @property
    def running_s(self) -> float:
        """Wall time while bus time ran: the kernel's own clock, from start to end time."""
        return float(self.kernel["wall_time_s"])

    @property
    def ending_s(self) -> float:
        """Wall time from the end of bus time until every process had ended (reports, logs)."""
        return max(0.0, self.wall_s - self.running_s)

    @property
    def realtime_factor(self) -> float:
        """Bus time over wall time while it ran (start-up and ending excluded)."""
        return self.setup.duration_s / self.running_s if self.running_s > 0 else float("inf")


def board_args(name: str, board: str, firmware: str, can: list[str], node_id: int,
               params: dict[str, str], setup: Setup, socket: Path, report: Path) -> list[str]:
    args = ["-m", "firmware_emulators", "--board", board, "--firmware", firmware,
            "--name", name, "--node-id", str(node_id), "--seed", str(setup.seed),
            "--socket", str(socket), "--report", str(report)]
    for item in can:
        args += ["--can", item]
    for key, value in params.items():
        args += ["--param", f"{key}={value}"]
    return args


def wait_for_start(kernel: KernelProcess, children: list[Child]) -> None:
    """Until bus time starts (every participant joined); a process that exits first is named
    with its output at once, instead of a timeout that names nobody."""
    deadline = time.monotonic() + START_TIMEOUT_S
    while True:
        try:
            kernel.wait_for_line(STARTED_PREFIX, 0.25)
            return
        except BenchTimeoutError:
            pass
        for child in children:
            if child.proc.poll() is not None:
                raise BenchError(f"{child.name} exited with code {child.proc.returncode} "
                                 f"before the run started:\n{child.output[-3000:]}")
        if time.monotonic() > deadline:
            raise BenchTimeoutError(f"bus time did not start within {START_TIMEOUT_S:g} s "
                                    "(a participant did not join)")


def interrupted(kernel: KernelProcess, log_path: Path) -> RunInterrupted:
    """Stop the kernel first (it closes the log and writes its report), then say how far the
    run got; the caller's ChildGroup stops the rest."""
    from bench.interrupts import interrupting_signal

    kernel.stop()
    try:
        bus_s = float(kernel.report()["bus_time_s"])
    except (OSError, ValueError, KeyError):
        bus_s = 0.0
    return RunInterrupted(interrupting_signal(), bus_s,
                          log_path if log_path.is_file() else None)


def run_network(setup: Setup, workdir: Path, pin: bool = False, progress: bool = False,
                session: RecordingSession | None = None,
                observers: Sequence[can.Listener] = (), socket: Path | None = None) -> Run:
    """One run in ``workdir`` (which receives ``run.blf``, ``truth.npz`` and the reports);
    the kernel's socket lives in a private (0700) temporary directory of its own.
    ``progress`` shows a bar of bus time (for a terminal); ``session`` records every line
    live (it stays open: the caller adds what the end of the run knows, then closes it);
    ``observers`` are listeners that see every frame of both lines (a monitor); ``socket``
    puts the kernel where other tools can attach (``hil-bench decode``, ``can.logger``).
    ``pin`` puts every process on one CPU once bus time starts; by default they run where the
    scheduler puts them: the eleven sensor boards wake at one instant and share both CPUs
    (1.4x faster than pinned here, docs/performance.md)."""
    for line in LINES.values():
        require_dbc(line)  # before any process starts: the boards would fail one by one
    watchers = LineObservers(list(LINES.values()), observers) if observers else None
    if socket is not None:
        return _run(setup, workdir, socket, pin, progress, session, watchers)
    with tempfile.TemporaryDirectory(prefix="hil-palexo-") as private:
        return _run(setup, workdir, Path(private) / "kernel.sock", pin, progress, session,
                    watchers)


def _run(setup: Setup, workdir: Path, socket: Path, pin: bool, progress: bool,
         session: RecordingSession | None, watchers: LineObservers | None) -> Run:
    log_path = workdir / "run.blf"
    specs = nodes()
    cpus = None  # processes start (import) on every CPU
    config = KernelConfig(
        lines=[LineSpec(LINES["L"]), LineSpec(LINES["R"])], clock=setup.clock,
        socket_path=socket, participants=len(specs) + 3,
        until_ns=round(setup.duration_s * 1e9), log_path=log_path,
        stats_path=workdir / "stats.json")
    reports = {spec.name: workdir / f"{spec.name}.json" for spec in specs}
    reports[MASTER] = workdir / f"{MASTER}.json"
    with ChildGroup() as group:
        kernel = KernelProcess(config, cpus)
        group.add(kernel)
        if session is not None:
            session.attach(socket)
        if watchers is not None:
            watchers.attach(socket)
        started = time.monotonic()
        children = [group.add(Child.python("plant", [
            "-m", "firmware_emulators.plant.palexo.plant", "--motion", setup.motion,
            "--load", str(setup.load), "--truth", str(workdir / "truth.npz"),
            *(["--cycle", str(PLANT_CYCLE), "--wake-at", ",".join(map(str, PLANT_WAKES))]
              if setup.plant_windowed else []),
            "--socket", str(socket)], cpus=cpus))]
        children.append(group.add(Child.python("Host", [
            "-m", "bench.scenarios.host_node", "--mode", setup.mode,
            "--controller", setup.controller,
            "--compensation", setup.compensation, "--load", str(setup.load),
            "--socket", str(socket)], cpus=cpus)))
        master_params = {"controller": setup.controller, "compensation": setup.compensation,
                         "extra_cycles": str(setup.master_extra_cycles)}
        children.append(group.add(Child.python(MASTER, board_args(
            MASTER, "f28335", "palexo-master", [f"A={LINES['L']}", f"B={LINES['R']}"], 1,
            master_params, setup, socket, reports[MASTER]), cpus=cpus)))
        for spec in specs:
            params = {"line": spec.line, **{key: value for node, key, value in
                                            setup.node_params if node == spec.name}}
            children.append(group.add(Child.python(spec.name, board_args(
                spec.name, spec.board, spec.firmware, [f"A={spec.line}"], spec.node_id,
                params, setup, socket, reports[spec.name]), cpus=cpus)))
        try:
            wait_for_start(kernel, children)
            running = time.monotonic()
            if pin:
                cpu = one_cpu()
                for child in [kernel, *children]:
                    with suppress(ProcessLookupError):  # already gone: its exit code says why
                        os.sched_setaffinity(child.pid, cpu)
            with BusProgress(socket, setup.duration_s, setup.motion) if progress else \
                    nullcontext():
                kernel.wait(timeout=max(120.0, setup.duration_s * 60))
        except KeyboardInterrupt:
            raise interrupted(kernel, log_path) from None
        wall = time.monotonic() - running
        if session is not None:
            session.detach()
        if watchers is not None:
            watchers.detach()
        failed = [(c.name, code, c.output) for c in children
                  if (code := c.wait(timeout=30)) != 0]
        if failed:
            name, code, output = failed[0]
            raise BenchError(f"{name} exited with code {code}:\n{output[-3000:]}")
        truth = dict(np.load(workdir / "truth.npz"))
        boards = {name: json.loads(path.read_text()) for name, path in reports.items()}
        return Run(setup, log_path, truth, boards, kernel.report(), wall, running - started)
