"""Several boards on python-can buses in one process (``hil-bench run --bus`` with packing).

The real-time counterpart of :mod:`firmware_emulators.processes.packed`: each board keeps its own
node (name, random stream, timers, ports, the plant's signals from the realtime kernel), and the
process gives them one wall clock and one python-can bus per channel
(:mod:`firmware_emulators.processes.realtime_bus`). On a real bus that is what a rack of boards on
one PC costs; here it is what keeps a real-time run inside the machine: one process woken for all of
its boards' ISRs, and each received frame read from a socket once instead of once per board
(python-can's ``udp_multicast``, this machine's stand-in for SocketCAN, filters nothing in the
kernel: every board would read every frame).

A firmware that raises is reported with its traceback and bus time; its board leaves the
bus, the others run on, and the process exits with code 3.
"""

from __future__ import annotations

from pathlib import Path

from firmware_emulators.boards.board import Board
from firmware_emulators.processes.board_jobs import BoardJob, set_up
from firmware_emulators.processes.realtime import WallClockNode, run_nodes
from firmware_emulators.processes.realtime_bus import SharedBuses
from firmware_emulators.processes.runner import (
    FIRMWARE_CRASH,
    announce,
    real_time_board,
    report_crash,
    stop_on_signals,
    write_report,
)


def on_buses(jobs: list[BoardJob]) -> bool:
    """The jobs' lines are python-can buses (``INTERFACE:CHANNEL``), not the kernel's."""
    return any(":" in line for job in jobs for line in job.can.values())


def run_boards_on_buses(socket: str, jobs: list[BoardJob]) -> int:
    """Serve every board until the kernel ends the run; 3 if a firmware raised."""
    stopping = stop_on_signals()
    buses = SharedBuses()
    boards: list[tuple[WallClockNode, Board, BoardJob]] = []
    try:
        for job in jobs:
            made = set_up(job, lambda job=job: real_time_board(  # type: ignore[misc]
                job, socket, buses))
            if made is None:
                return FIRMWARE_CRASH
            boards.append((*made, job))
        for _, hardware, job in boards:  # all listening: the runner may start bus time
            announce(hardware, job.can)
        nodes = [node for node, _, _ in boards]
        for node in nodes:
            node.start_with_kernel()
        hardware_of = {id(node): (hardware, job) for node, hardware, job in boards}
        crashed: list[str] = []

        def failed(node: WallClockNode) -> None:
            hardware, job = hardware_of[id(node)]
            report_crash(hardware, job.firmware)
            crashed.append(job.name)

        run_nodes(nodes, None, lambda: bool(stopping), failed)
        for _, hardware, job in boards:
            if job.name not in crashed:
                write_report(hardware, Path(job.report) if job.report else None)
        return FIRMWARE_CRASH if crashed else 0
    finally:
        for node, _, _ in boards:
            node.close()
        buses.close()
