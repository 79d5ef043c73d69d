"""Run any system (:mod:`bench.systems.model`): the kernel with its lines and links, its other
processes and its boards, each an OS process, for a duration of bus time. What comes back is
what measurements need: the bus log (BLF, every line), every board's report and the kernel's
statistics; a process's own outputs (a plant's truth) are where its arguments put them.

It knows no system by name. A process that exits before bus time starts is named with its
output at once; an interruption stops the kernel first, so the log up to it is whole.
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Mapping, Sequence
from contextlib import nullcontext, suppress
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import can

from bench.bus import protocol as p
from bench.bus.client.link import Link
from bench.bus.client.observers import LineObservers
from bench.bus.client.progress import BusProgress
from bench.bus.config import KernelConfig, LineSpec, SerialSpec
from bench.bus.fault_spec import FaultSpec
from bench.bus.reports import KernelStats
from bench.bus.rt_sched import MLOCK_ENV, locked_kb, set_fifo
from bench.bus.server.launcher import START_TIMEOUT_S, KernelProcess
from bench.bus.server.requests import STARTED_PREFIX
from bench.errors import BenchError, BenchTimeoutError, ConfigError, RunInterrupted
from bench.procs import Child, ChildGroup, one_cpu
from bench.systems import bridged, external
from bench.systems.board_processes import board_processes, board_reports, ends
from bench.systems.fault_plan import FaultPlan, plan_faults
from bench.systems.machine import MachineOptions
from bench.systems.model import System
from bench.systems.placement import DEFAULT, PACKED
from bench.units import NS_PER_S
from firmware_emulators.c_firmware import CFirmware

if TYPE_CHECKING:
    from bench.record.session import RecordingSession


@dataclass
class SystemRun:
    system: System
    log_path: Path
    boards: dict[str, dict[str, Any]]
    kernel: KernelStats
    wall_s: float  # from bus time's start until every process has ended
    startup_s: float  # starting the processes until bus time starts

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
        duration = self.system.duration_s
        return duration / self.running_s if self.running_s > 0 else float("inf")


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
                raise BenchError(failed_start(child))
        if time.monotonic() > deadline:
            raise BenchTimeoutError(f"bus time did not start within {START_TIMEOUT_S:g} s "
                                    "(a participant did not join)")


USAGE_ERROR = 2  # what a bench command exits with on a mistake, after one line of it
DEBUG_WATCHDOG_S = 7 * 24 * 3600.0  # (--debug: a week for a wake)


def failed_start(child: Child) -> str:
    """Why a process ended before bus time: its one line where it ended on a mistake (that
    line names the board: ``board Sensor: ...``, a C board's ``board Sensor (PART): error:
    ...``), else its exit code and its output."""
    lines = [line for line in child.output.splitlines() if line.strip()]
    head, _, said = lines[-1].partition(": error: ") if lines else ("", "", "")
    if child.proc.returncode == USAGE_ERROR and said:
        return f"{head}: {said}" if head.startswith("board ") else said
    return (f"{child.name} exited with code {child.proc.returncode} before the run started:\n"
            f"{ends(child.output)}")


def interrupted(kernel: KernelProcess, log_path: Path,
                lines: tuple[str, ...] = ()) -> RunInterrupted:
    """Stop the kernel first (it closes the log and writes its report), then say how far the
    run got; the caller's ChildGroup stops the rest."""
    from bench.interrupts import interrupting_signal

    kernel.stop()
    try:
        bus_s = float(kernel.report()["bus_time_s"])
    except (OSError, ValueError, KeyError):
        bus_s = 0.0
    return RunInterrupted(interrupting_signal(), bus_s, log_path if log_path.is_file() else None,
                          lines)


def run_system(system: System, workdir: Path, clock: str = "virtual", pin: bool | None = None,
               progress: bool = False, session: RecordingSession | None = None,
               observers: Sequence[can.Listener] = (), socket: Path | None = None,
               extra_participants: int = 0, machine: MachineOptions | None = None,
               faults: Sequence[FaultSpec] = ()) -> SystemRun:
    """One run in ``workdir`` (which receives ``run.blf``, ``stats.json`` and a report per
    board); the kernel's socket lives in a private (0700) temporary directory of its own
    unless ``socket`` puts it where other tools can attach. ``progress`` shows a bar of bus
    time; ``session`` records every line live (it stays open: the caller closes it);
    ``observers`` see every frame of every simulated line; ``pin`` puts every process on one
    CPU once bus time starts, or not (None: as ``machine.cpus`` says, by default on one CPU in
    virtual time, where the scheduler puts them in real time);
    ``extra_participants``: timed participants the caller adds itself (a test's host), which
    bus time waits for as for the system's own. ``machine``: how the run uses the machine
    (lines on python-can buses, real-time scheduling, placement); ``faults``: injected beside
    the system's own (both from the run's :class:`~bench.systems.request.RunRequest`)."""
    # the machine's options are for real time: a virtual reference run inside a realtime
    # scenario (TRANSP's exo-off walk) stays on the simulated line, at the normal priority
    asked = machine or MachineOptions()
    machine = asked if clock == "realtime" else MachineOptions(placement=asked.placement,
                                                               debugging=asked.debugging,
                                                               cpus=asked.cpus)
    pin = machine.pinned(clock) if pin is None else pin
    placement = machine.placement or system.placement or DEFAULT
    # packed: a process per CPU the run is on (on one, a wake per instant, not one a CPU)
    machine = replace(machine, placement="1" if pin and placement == PACKED else placement)
    external.check(system, machine.buses, clock)
    plan = plan_faults(system, (*system.faults, *faults))
    if plan.faults and machine.buses:
        raise ConfigError("--fault with --bus: faults are injected on the simulated lines and "
                          "the boards the kernel runs; run without --bus")
    if machine.buses and session is not None:
        raise ConfigError("--record with --bus: a recording follows the simulated lines; "
                          "record the run's log afterwards (hil-bench record --log)")
    kernel_lines = [line.name for line in system.lines if line.name not in machine.buses]
    watchers = LineObservers(kernel_lines, observers) if observers and kernel_lines else None
    if socket is not None:
        return _run(system, workdir, clock, socket, pin, progress, session, watchers,
                    extra_participants, machine, plan)
    with tempfile.TemporaryDirectory(prefix="hil-system-") as private:
        return _run(system, workdir, clock, Path(private) / "kernel.sock", pin, progress,
                    session, watchers, extra_participants, machine, plan)


def _run(system: System, workdir: Path, clock: str, socket: Path, pin: bool, progress: bool,
         session: RecordingSession | None, watchers: LineObservers | None,
         extra_participants: int, machine: MachineOptions, plan: FaultPlan) -> SystemRun:
    log_path = workdir / "run.blf"
    buses = machine.buses
    # a Python board moves to the python-can bus; a C board stays on the kernel, on a line
    # that stands for the moved one, bridged to the bus (bench/systems/bridged.py)
    moved = [board for board in system.boards if board.can and
             not isinstance(board.firmware, CFirmware) and
             all(line in buses for line in board.can.values())]
    on_kernel = [bridged.on_kernel(board, buses) if isinstance(board.firmware, CFirmware)
                 else board for board in system.boards if board not in moved]
    off_kernel = len(moved) + sum(process.can_line in buses for process in system.processes)
    config = kernel_config(system, workdir, clock, socket, buses,
                           system.participants - off_kernel + extra_participants
                           + (1 if buses else 0), plan.kernel)  # (+1: the start gate below)
    if machine.debugging:  # a board stopped in a debugger is not a hung one
        config = replace(config, watchdog_s=DEBUG_WATCHDOG_S)
    reports = {board.name: workdir / f"{board.name}.json" for board in system.boards}
    env = child_env(system, machine.mlock)
    heard = external.ExternalLines(system, buses) if buses else None
    bridges = bridged.Bridges(system, buses, socket)
    with ChildGroup() as group, (heard or nullcontext()):
        kernel = KernelProcess(config, env={MLOCK_ENV: "1"} if machine.mlock else None)
        group.add(kernel)
        if session is not None:
            session.attach(socket)
        if watchers is not None:
            watchers.attach(socket)
        started = time.monotonic()
        # boards on python-can buses first: each takes the plant's signals from the kernel and
        # must be listening before bus time starts (the kernel does not wait for them)
        on_buses = [group.add(child) for child in board_processes(
            system, moved, machine.placement or DEFAULT, socket, reports, workdir, env,
            buses=buses)]
        for child in on_buses:
            child.wait_for_line("board ", START_TIMEOUT_S)
        bridges.open(group, env)  # (listening, as those boards are, before bus time starts)
        gate = start_gate(socket) if buses else None
        children = [group.add(Child.python(process.name, [
            "-m", process.module, *external.process_args(process, buses), "--socket",
            str(socket)], env)) for process in system.processes]
        children += [group.add(child) for child in board_processes(
            system, on_kernel, machine.placement or DEFAULT, socket, reports, workdir, env,
            plan)]
        try:
            wait_for_start(kernel, children + on_buses)
            running = time.monotonic()
            epoch = float(gate.query("clock")["t0_unix"]) if gate is not None else 0.0
            scheduling, cpus = place(kernel, children + on_buses, pin, machine)
            with BusProgress(socket, system.duration_s, system.name) if progress else \
                    nullcontext():
                kernel.wait(timeout=None if machine.debugging else
                            max(120.0, system.duration_s * 60))
        except KeyboardInterrupt:
            raise interrupted(kernel, log_path, tuple(x.name for x in system.lines)) from None
        wall = time.monotonic() - running
        if gate is not None:
            gate.close()
        if session is not None:
            session.detach()
        if watchers is not None:
            watchers.detach()
        on_external = {process.name for process in system.processes
                       if process.can_line in buses}
        for child in children:  # a python-can program on an external bus does not see the end
            if child.name in on_external:
                child.stop()
        boards = board_reports(children + on_buses, reports, plan, log_path,
                               tuple(line.name for line in system.lines))
        report = runner_keys(kernel.report(), cpus, scheduling, plan)
        bridges.close()
        if heard is not None:
            heard.add_to_run(report, log_path, epoch)
        return SystemRun(system, log_path, boards, report, wall, running - started)


def kernel_config(system: System, workdir: Path, clock: str, socket: Path,
                  buses: Mapping[str, str], participants: int,
                  faults: Sequence[FaultSpec] = ()) -> KernelConfig:
    """The kernel of a run: the system's lines but those on python-can buses, and a stand-in
    for each of those that carries a C board (bench/systems/bridged.py)."""
    stand_ins = bridged.bridged_lines(system, buses)
    return KernelConfig(
        lines=[LineSpec(line.name, line.bitrate) for line in system.lines
               if line.name not in buses] +
              [LineSpec(bridged.stand_in(line), system.line(line).bitrate)
               for line in stand_ins], clock=clock,
        serial=[SerialSpec(link.name, link.baud) for link in system.serial],
        socket_path=socket, participants=participants,
        until_ns=round(system.duration_s * NS_PER_S), log_path=workdir / "run.blf",
        stats_path=workdir / "stats.json", faults=list(faults))


def child_env(system: System, mlock: bool) -> dict[str, str]:
    """What the run's processes add to the environment: where user firmware is imported
    from, and whether to lock their memory."""
    env = ({"PYTHONPATH": os.pathsep.join([*map(str, system.pythonpath),
                                           os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)}
           if system.pythonpath else {})
    if mlock:
        env[MLOCK_ENV] = "1"
    return env


def start_gate(socket: Path) -> Link:
    """Boards on python-can buses are the kernel's observers, which bus time does not wait
    for: the runner holds it for them, as a timed participant that joins once they are
    listening, yields at once and is never woken again (and asks where bus time 0 sits on
    the wall clock, for the python-can buses' timestamps)."""
    gate = Link("runner-start-gate", True, socket)
    gate.send(p.timed_packet(p.YIELD, p.NO_WAKE))
    return gate


def runner_keys(report: KernelStats, cpus: list[int], scheduling: dict[str, str],
                plan: FaultPlan) -> KernelStats:
    """The run's report: the kernel's, with the runner's keys (bench/bus/reports.py): the CPUs
    it ran on, the real-time scheduling it got, its faults."""
    report["cpus"] = cpus
    if scheduling:
        report["scheduling"] = scheduling
    if plan.faults:
        report["fault_plan"] = [fault.text for fault in plan.faults]
    return report


def place(kernel: KernelProcess, children: list[Child], pin: bool,
          machine: MachineOptions) -> tuple[dict[str, str], list[int]]:
    """Once bus time runs: every process on one CPU (``pin``), SCHED_FIFO (the kernel one
    above the rest: it paces them) where granted, and whether each locked its memory (it
    tried as it started, asked by the environment); what was granted, per process, and the
    CPUs the run is on."""
    if pin:
        cpu = one_cpu()
        for child in [kernel, *children]:
            with suppress(ProcessLookupError):  # already gone: its exit code says why
                os.sched_setaffinity(child.pid, cpu)
    granted: dict[str, str] = {}
    if machine.rt_priority is not None:
        granted = set_fifo({"kernel": kernel.pid}, min(99, machine.rt_priority + 1))
        granted.update(set_fifo({c.name: c.pid for c in children}, machine.rt_priority))
    if machine.mlock:
        for name, pid in {"kernel": kernel.pid, **{c.name: c.pid for c in children}}.items():
            memory = "memory locked" if locked_kb(pid) else "memory not locked"
            granted[name] = f"{granted[name]}, {memory}" if name in granted else memory
    try:
        cpus = sorted(os.sched_getaffinity(kernel.pid))
    except ProcessLookupError:  # (a run already over)
        cpus = []
    return granted, cpus
