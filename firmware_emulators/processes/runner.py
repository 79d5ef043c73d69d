"""Run one board as a process: its participant, its peripherals, its firmware, until the run
ends. A firmware that raises is reported with its traceback and the bus time, and the process
exits with code 3; the kernel reports it gone and the rest of the network runs on."""

from __future__ import annotations

import json
import signal
import sys
from collections.abc import Callable
from pathlib import Path

from bench.bus.client.participant import Participant
from bench.errors import ConfigError
from bench.units import NS_PER_S
from firmware_emulators.boards.board import Board
from firmware_emulators.processes.board_jobs import (
    BoardJob,
    build_board,
    firmware_traceback,
    set_up,
)
from firmware_emulators.processes.kernel_signals import KernelSignals
from firmware_emulators.processes.realtime import WallClockNode
from firmware_emulators.processes.realtime_bus import SharedBuses

FIRMWARE_CRASH = 3


def run_board(job: BoardJob, socket: str | None = None, duration_s: float | None = None) -> int:
    """The board of ``job`` until the run ends: a participant of the kernel at ``socket``, or,
    its CAN modules on python-can buses (``A=socketcan:vcan0``), on the wall clock."""
    if any(":" in line for line in job.can.values()):
        return run_on_real_bus(job, socket, duration_s)
    made = set_up(job, lambda: build_board(job, lambda: Participant(job.name, socket)))
    if made is None:
        return FIRMWARE_CRASH
    node, hardware = made
    with node:
        return serve(hardware, job.firmware, node.run, Path(job.report) if job.report else None)


def serve(hardware: Board, firmware: str, run: Callable[[], object],
          report: Path | None) -> int:
    """Run the board's loop; a firmware exception is reported whole, with the bus time."""
    try:
        run()
    except Exception:  # firmware is user code: report it whole, the network goes on
        report_crash(hardware, firmware)
        return FIRMWARE_CRASH
    write_report(hardware, report)
    return 0


def report_crash(hardware: Board, firmware: str) -> None:
    """The exception being handled, whole, with the board and the bus time it happened at."""
    handled = sys.exc_info()[1]
    print(f"board {hardware.name} ({hardware.spec.part}): firmware {firmware!r} raised at "
          f"bus time {hardware.node.now / NS_PER_S:.6f} s\n"
          f"{firmware_traceback(handled) if handled is not None else ''}",
          file=sys.stderr, flush=True)


def write_report(hardware: Board, report: Path | None) -> None:
    if report is not None:
        report.write_text(json.dumps(hardware.report(), indent=2))


def held_signals(params: dict[str, str]) -> dict[str, float]:
    """``signal.NAME=VALUE`` parameters: the inputs a board off the kernel holds fixed."""
    held = {}
    for key, value in params.items():
        if key.startswith("signal."):
            try:
                held[key.removeprefix("signal.")] = float(value)
            except ValueError:
                raise ConfigError(f"--param {key}={value}: give a number") from None
    return held


def run_on_real_bus(job: BoardJob, socket: str | None, duration_s: float | None) -> int:
    """Real time on python-can buses (``A=socketcan:vcan0``): until SIGINT/SIGTERM,
    ``duration_s``, or (given a realtime kernel's ``socket`` for the plant's signals) the end
    of the kernel's run."""
    if not all(":" in line for line in job.can.values()):
        raise ConfigError("--can: give every module a real bus (INTERFACE:CHANNEL) or none; "
                          "mixing the kernel's lines with real buses is not supported")
    stopping = stop_on_signals()
    made = set_up(job, lambda: real_time_board(job, socket))
    if made is None:
        return FIRMWARE_CRASH
    node, hardware = made
    try:
        announce(hardware, job.can)
        node.start_with_kernel()
        return serve(hardware, job.firmware, lambda: node.run(duration_s, lambda: bool(stopping)),
                     Path(job.report) if job.report else None)
    finally:
        node.close()


def stop_on_signals() -> list[int]:
    """SIGINT and SIGTERM end a real-time run between two wakes (the list says if one came)."""
    stopping: list[int] = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda sig, _frame: stopping.append(sig))
    return stopping


def real_time_board(job: BoardJob, socket: str | None,
                    buses: SharedBuses | None = None) -> tuple[WallClockNode, Board]:
    """A board on python-can buses, set up (its firmware too), not yet running: its node
    takes the plant's signals from the realtime kernel at ``socket`` if there is one."""
    def node() -> WallClockNode:
        signals = KernelSignals(job.name, socket) if socket is not None else None
        return WallClockNode(job.name, held_signals(job.params), signals, buses)

    return build_board(job, node)


def announce(hardware: Board, can_lines: dict[str, str]) -> None:
    """The line a system's runner waits for: the board listens on its buses."""
    print(f"board {hardware.name} ({hardware.spec.part}) runs in real time on "
          f"{', '.join(sorted(can_lines.values()))}", flush=True)
