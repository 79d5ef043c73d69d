"""Several boards in one process (``--placement packed`` or ``N``); on python-can buses
(``--bus``), :mod:`firmware_emulators.processes.packed_realtime`.

Each board keeps everything it has in a process of its own: its own participant (connection,
name, ports, timers), its own random stream, its own firmware objects. The kernel sees the
same participants either way, and what happens when is decided by bus time and names alone,
so the bus log and the plant's truth are the same byte for byte for every placement. What
packing saves is the operating system's share: one interpreter's start-up and imports instead
of one per board, and one wake-up of one process for all of its boards that the kernel woke
at an instant, instead of a wake-up of each board's process.

What it costs is isolation: a firmware that keeps state in module globals would share it with
the other boards of its process (the bench's firmware keeps its state on the board), and a
board's process cannot be killed or stopped alone; runs that need either keep one process
per board.

A firmware that raises is reported as in a process of its own (its traceback and bus time);
its board leaves the network, the others run on, and the process exits with code 3.
"""

from __future__ import annotations

import selectors
import sys
from pathlib import Path

from bench.bus.client.participant import Participant
from bench.errors import BenchError, KernelStopped
from firmware_emulators.processes.board_jobs import BoardJob, build_board, read_jobs, set_up
from firmware_emulators.processes.packed_realtime import on_buses, run_boards_on_buses
from firmware_emulators.processes.runner import FIRMWARE_CRASH, report_crash, write_report


class Hosted:
    """One board of the process, with its participant."""

    def __init__(self, job: BoardJob, socket: str) -> None:
        self.job = job
        self.node, self.hardware = build_board(job, lambda: Participant(job.name, socket))

    def take_next(self) -> None:
        """Handle the next packet; once it is the wake, run the due timers and yield."""
        link = self.node.link
        if self.node.take(link.backlog.pop(0) if link.backlog else link.recv(None)):
            self.node.fire_timers()
            self.node.yield_to_kernel()

    def handle(self) -> str | None:
        """Take what has come (the packet the selector saw, and any read ahead): None while
        the board runs on, else how it ended, "ended" (the run is over) or "crashed"."""
        try:
            self.take_next()
            while self.node.link.backlog:
                self.take_next()
        except KernelStopped:
            write_report(self.hardware, Path(self.job.report) if self.job.report else None)
            return "ended"
        except Exception:  # firmware is user code: report it whole, the rest run on
            report_crash(self.hardware, self.job.firmware)
            return "crashed"
        return None


def run_boards(socket: str, jobs: list[BoardJob]) -> int:
    """Serve every board until the kernel ends the run; 3 if a firmware raised."""
    hosted: list[Hosted] = []
    try:
        for job in jobs:  # in the order given: each joins the kernel as it is set up
            board = set_up(job, lambda job=job: Hosted(job, socket))  # type: ignore[misc]
            if board is None:
                return FIRMWARE_CRASH
            hosted.append(board)
        return serve(hosted)
    finally:
        for board in hosted:
            board.node.close()


def serve(hosted: list[Hosted]) -> int:
    code = 0
    with selectors.DefaultSelector() as selector:
        for board in hosted:
            selector.register(board.node.link.sock, selectors.EVENT_READ, board)
            board.node.yield_to_kernel()
        waiting = [board for board in hosted if board.node.link.backlog]  # read in its setup
        while selector.get_map():
            ready = waiting or [key.data for key, _ in selector.select()]
            waiting = []
            for board in ready:
                ended = board.handle()
                if ended is None:
                    continue
                if ended == "crashed":
                    code = FIRMWARE_CRASH
                selector.unregister(board.node.link.sock)
                board.node.close()  # the kernel sees it leave at once
    return code


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m firmware_emulators.processes.packed BOARDS.json", file=sys.stderr)
        return 2
    try:
        socket, jobs = read_jobs(Path(args[0]))
        names = ", ".join(job.name for job in jobs)
        code = (run_boards_on_buses if on_buses(jobs) else run_boards)(socket, jobs)
    except BenchError as exc:  # a wrong board or firmware, a kernel gone: one line, exit 2
        print(f"packed boards: error: {exc}", file=sys.stderr)
        return 2
    print(f"packed boards {names}: done", flush=True)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
