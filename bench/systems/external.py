"""Lines of a system that run on python-can buses instead of the simulated one (``--bus``).

The kernel keeps what only it can carry (the plant's signals, serial links, the other lines)
and runs in real time; the boards on an external line run on the real-time board runner
(``hil-bench emulate --can A=INTERFACE:CHANNEL``, their signals from the kernel), and a
process that speaks python-can is given the bus instead of ``simcan``. The runner listens on
each external bus itself: what it hears is the line's log, in bus time (the bus's timestamps,
which python-can gives as Unix time, minus the Unix time of bus time 0), merged into the run's
BLF with the kernel's lines, and the line's statistics are counted from it.

That timing is the host's: when a frame reached this process, no wire model, no sender (a
python-can bus does not say who sent a frame), no queueing delay. The report says so per line
(``"timing": "host"``), and limits written for virtual time are not judged on it.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping
from functools import partial
from pathlib import Path

import can

from bench.bus.client.observers import Forwarding
from bench.bus.reports import KernelStats, LineReport
from bench.bus.server.line import WINDOWS_NS
from bench.bus.wire import INTERMISSION_BITS, frame_bits
from bench.errors import BenchError, ConfigError
from bench.systems.bridged import is_stand_in
from bench.systems.model import Board, Process, System
from bench.units import NS_PER_S
from firmware_emulators.c_firmware import CFirmware

HOST_TIMING = "host"


def check(system: System, buses: Mapping[str, str], clock: str) -> None:
    """One clear error for a line, board or process that cannot move to a python-can bus."""
    names = [line.name for line in system.lines]
    for line in buses:
        if line not in names:
            raise ConfigError(f"--bus {line}: {system.name} has no such line; its lines: "
                              f"{', '.join(names)}")
    if buses and clock != "realtime":
        raise ConfigError("--bus: a python-can bus runs in real time (--clock realtime)")
    for process in system.processes:
        pinned = [line for line in process.kernel_lines if line in buses]
        if pinned:
            raise ConfigError(f"--bus: {process.name} ({process.module}) takes part in "
                              f"{', '.join(pinned)} as a kernel participant, not a python-can "
                              "program; that line cannot move to a python-can bus yet")
    for board in system.boards:
        moved = [line for line in board.can.values() if line in buses]
        if moved and len(moved) != len(board.can):
            raise ConfigError(f"--bus: board {board.name} is on {', '.join(board.can.values())}"
                              ": put all its lines on python-can buses, or none")
        if moved and board.sci and not isinstance(board.firmware, CFirmware):
            links = ", ".join(f"SCI {port}={link}" for port, link in board.sci.items())
            raise ConfigError(f"--bus: board {board.name} also has a serial link ({links}), "
                              "which the real-time board runner does not carry yet; keep "
                              f"{', '.join(moved)} on the simulated line")


def board_env(board: Board, system: System, buses: Mapping[str, str]) -> dict[str, str]:
    """python-can reads ``CAN_BITRATE`` from the environment: a board opens an adapter at
    its line's bitrate without knowing the line."""
    rates = {system.line(line).bitrate for line in board.can.values() if line in buses}
    return {"CAN_BITRATE": str(rates.pop())} if len(rates) == 1 else {}


def board_can(board: Board, buses: Mapping[str, str]) -> dict[str, str]:
    """The board's ``--can`` modules: a kernel line, or the python-can bus it moved to."""
    return {module: buses.get(line, line) for module, line in board.can.items()}


def process_args(process: Process, buses: Mapping[str, str]) -> tuple[str, ...]:
    """A python-can process's bus arguments: simcan on its line, or the external bus."""
    if process.can_line is None:
        return process.args
    where = buses.get(process.can_line)
    if where is None:
        return ("--interface", "simcan", "--channel", process.can_line,
                *process.simcan_args, *process.args)
    interface, _, channel = where.partition(":")
    return ("--interface", interface, "--channel", channel, *process.args)


class ExternalLines:
    """Hears every external bus of a run, from before bus time starts to its end."""

    def __init__(self, system: System, buses: Mapping[str, str]) -> None:
        self.system, self.buses = system, buses
        self.lines = {line: system.line(line).bitrate for line in buses}
        self.frames: dict[str, list[can.Message]] = {line: [] for line in buses}
        self.error: BaseException | None = None
        self._lock = threading.Lock()
        self._buses: list[tuple[str, can.BusABC, can.Notifier]] = []
        for line, where in buses.items():
            interface, _, channel = where.partition(":")
            try:  # the line's bitrate for adapters that set it (SocketCAN takes it from ip)
                bus = can.Bus(interface=interface, channel=channel, bitrate=self.lines[line])
            except (can.CanError, ValueError, OSError, ImportError) as exc:
                self.close()
                raise ConfigError(f"--bus {line}={where}: cannot open it: {exc}") from exc
            self._buses.append((line, bus, can.Notifier(bus, [Forwarding(
                partial(self.on_frame, line), self.failed)], 0.05)))

    def failed(self, exc: BaseException) -> None:
        self.error = self.error or exc

    def __enter__(self) -> ExternalLines:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def on_frame(self, line: str, msg: can.Message) -> None:
        if not (msg.is_error_frame or msg.is_fd):
            with self._lock:
                self.frames[line].append(msg)

    def close(self) -> None:
        for _, bus, notifier in self._buses:
            notifier.stop(1.0)
            bus.shutdown()
        self._buses = []

    def in_bus_time(self, epoch: float, end_s: float) -> dict[str, list[can.Message]]:
        """Each line's frames with bus-time stamps, those within [0, end_s]."""
        shifted: dict[str, list[can.Message]] = {}
        for line, frames in self.frames.items():
            kept = []
            for msg in frames:
                t = msg.timestamp - epoch
                if 0 <= t <= end_s:
                    msg.timestamp = t
                    kept.append(msg)
            shifted[line] = kept
        return shifted

    def line_report(self, line: str, frames: list[can.Message], duration_s: float,
                    where: str) -> LineReport:
        """What the kernel reports of a line, as far as the frames heard tell it."""
        bitrate = self.lines[line]
        busy = [frame_bits(msg) + INTERMISSION_BITS for msg in frames]
        peaks = {}
        for name, window_ns in WINDOWS_NS.items():  # tumbling windows of the host's stamps
            per_window: dict[int, int] = {}
            for msg, bits in zip(frames, busy, strict=True):
                key = int(msg.timestamp * NS_PER_S) // window_ns
                per_window[key] = per_window.get(key, 0) + bits
            peaks[name] = max(per_window.values(), default=0) / bitrate / (window_ns / NS_PER_S)
        return {"bitrate": bitrate, "pending": 0, "frames": len(frames), "error_frames": 0,
                "bits": sum(busy) - INTERMISSION_BITS * len(frames),
                "load": sum(busy) / bitrate / duration_s if duration_s > 0 else 0.0,
                "peak_load": peaks, "per_sender": {}, "max_queue_delay_us": {},
                "max_response_us": {}, "timing": HOST_TIMING, "bus": where}


    def add_to_run(self, report: KernelStats, log_path: Path, epoch: float) -> None:
        """The external lines' frames into the run's log, their statistics into the kernel's
        report (``epoch``: the Unix time of bus time 0)."""
        self.close()
        if self.error is not None:
            raise BenchError(f"listening on --bus: {self.error}")
        frames = self.in_bus_time(epoch, self.system.duration_s)
        merge_log(log_path, self.system, list(report["lines"]), frames)
        for line in [name for name in report["lines"] if is_stand_in(name)]:
            del report["lines"][line]  # (its frames are on the bus: heard there)
        for line, msgs in frames.items():
            report["lines"][line] = self.line_report(line, msgs, self.system.duration_s,
                                                     self.buses[line])


def merge_log(log_path: Path, system: System, kernel_lines: list[str],
              external: dict[str, list[can.Message]]) -> None:
    """The run's BLF with every line numbered as in the system (the kernel numbered only its
    own): its frames and the external lines' frames, in time order."""
    from bench.decode.logs import frames_by_line

    index = {line.name: i for i, line in enumerate(system.lines)}
    frames = [] if not kernel_lines else [
        (msg, line) for line, msgs in frames_by_line(log_path, kernel_lines).items()
        if not is_stand_in(line) for msg in msgs]
    frames += [(msg, line) for line, msgs in external.items() for msg in msgs]
    frames.sort(key=lambda pair: pair[0].timestamp)
    writer = can.Logger(str(log_path))
    try:
        for msg, line in frames:
            msg.channel = index[line]
            writer(msg)
    finally:
        writer.stop()
