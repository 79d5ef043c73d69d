"""Several boards in one process (``--placement packed`` or ``N``); on python-can buses
(``--bus``), :mod:`firmware_emulators.processes.packed_realtime`.

Each board keeps everything it has in a process of its own: its own participant (name, ports,
timers, on a channel of the process's one connection to the kernel), its own random stream,
its own firmware objects. The kernel sees the
same participants either way, and what happens when is decided by bus time and names alone,
so the bus log and the plant's truth are the same byte for byte for every placement. What
packing saves is the operating system's share: one interpreter's start-up and imports instead
of one per board, and one packet each way and one wake-up of one process for all of its boards
that the kernel woke at an instant, instead of a packet and a wake-up for each board.

What it costs is isolation: a firmware that keeps state in module globals would share it with
the other boards of its process (the bench's firmware keeps its state on the board), and a
board's process cannot be killed or stopped alone; runs that need either keep one process
per board.

A firmware that raises is reported as in a process of its own (its traceback and bus time);
its board leaves the network, the others run on, and the process exits with code 3.
"""

from __future__ import annotations

import sys
from pathlib import Path

from bench.bus.client.participant import Participant
from bench.bus.client.shared_link import ChannelLink, SharedConnection
from bench.errors import BenchError, KernelStopped
from firmware_emulators.processes.board_jobs import BoardJob, build_board, read_jobs, set_up
from firmware_emulators.processes.packed_realtime import on_buses, run_boards_on_buses
from firmware_emulators.processes.runner import FIRMWARE_CRASH, report_crash, write_report


class Hosted:
    """One board of the process, with its participant on a channel of the shared connection."""

    def __init__(self, job: BoardJob, shared: SharedConnection) -> None:
        self.job = job
        self.link: ChannelLink | None = None

        def join() -> Participant:
            self.link = shared.channel(job.name)
            return Participant(job.name, link=self.link)

        self.node, self.hardware = build_board(job, join)

    @property
    def ready(self) -> bool:
        assert self.link is not None
        return self.link.ready

    def take_next(self) -> None:
        """Handle the next packet read; once it is the wake, run the due timers and yield
        (queued: what the boards woken together send leaves together, in :func:`serve`)."""
        if self.node.take(self.node.link.backlog.pop(0)):
            self.node.fire_timers()
            self.node.yield_to_kernel()

    def handle(self) -> str | None:
        """Take what has come: None while the board runs on, else how it ended, "ended"
        (the run is over, or the kernel dropped it) or "crashed"."""
        try:
            while self.node.link.backlog:
                self.take_next()
            if self.link is not None and self.link.dropped:
                self.link.recv(None)  # raises: the kernel dropped it
        except KernelStopped:
            write_report(self.hardware, Path(self.job.report) if self.job.report else None)
            return "ended"
        except Exception:  # firmware is user code: report it whole, the rest run on
            report_crash(self.hardware, self.job.firmware)
            return "crashed"
        return None


def run_boards(socket: str, jobs: list[BoardJob]) -> int:
    """Serve every board until the kernel ends the run; 3 if a firmware raised."""
    shared = SharedConnection(socket)
    hosted: list[Hosted] = []
    try:
        for job in jobs:  # in the order given: each joins the kernel as it is set up
            board = set_up(job, lambda job=job: Hosted(job, shared))  # type: ignore[misc]
            if board is None:
                return FIRMWARE_CRASH
            hosted.append(board)
        return serve(shared, hosted)
    finally:
        for board in hosted:
            board.node.close()
        shared.close()


def serve(shared: SharedConnection, hosted: list[Hosted]) -> int:
    """Each packet from the kernel, to the boards it is for, in the order they joined; what
    they send back leaves as one packet in virtual time (the clock waits for all of them
    anyway), and each board's as soon as it yields in real time (where the bus waits for
    nobody, a board's frames must not wait for the next board's step)."""
    code = 0
    for board in hosted:
        board.node.yield_to_kernel()
    realtime = bool(hosted) and hosted[0].node.realtime
    running = list(hosted)
    while running:
        if not any(board.ready for board in running):  # (read ahead in a setup)
            shared.flush()
            shared.read(None)
        for board in [board for board in running if board.ready]:
            ended = board.handle()
            if realtime:
                shared.flush()
            if ended is None:
                continue
            if ended == "crashed":
                code = FIRMWARE_CRASH
            running.remove(board)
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
