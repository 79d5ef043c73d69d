"""C boards on a line that moved to a python-can bus (``--bus``).

A C board's runtime speaks the kernel's protocol only (its frames, signals and clock are the
kernel's: firmware_emulators/c_board/src/link.c), where a Python board can open any python-can
bus itself. So a C board stays on the kernel, on a line of its own that stands for the moved
one (``LINE`` + :data:`SUFFIX`, at the line's bitrate), and the runner joins that line to the
bus both ways with the bench's bridge (:mod:`bench.bridge`), as ``hil-bench bridge`` joins a
real board to an emulated network. What the C boards send crosses to the bus when it ends on
their line; what the bus carries crosses onto their line when the bridge hears it, and
arbitrates there with their own frames. So a frame between a C board and the bus is on two
wires, one after the other: its latency is the bridge's (docs/real-hardware.md). The run's log
and report of the line are the bus's, as for any moved line; the stand-in line's own is left
out of both.
"""

from __future__ import annotations

from collections.abc import Mapping
from contextlib import suppress
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from bench.errors import BenchError, ConfigError
from bench.systems.model import Board, System
from firmware_emulators.c_firmware import CFirmware

if TYPE_CHECKING:
    import can

    from bench.bridge import Bridge

SUFFIX = "--c-boards"  # (a line name has at most 64 characters: 54 left)


def stand_in(line: str) -> str:
    """The kernel's line that stands for ``line`` (on a python-can bus) for its C boards."""
    return line + SUFFIX


def is_stand_in(line: str) -> bool:
    return line.endswith(SUFFIX)


def bridged_lines(system: System, buses: Mapping[str, str]) -> list[str]:
    """The moved lines that carry a C board, in the system's order."""
    carried = {line for board in system.boards if isinstance(board.firmware, CFirmware)
               for line in board.can.values()}
    lines = [line.name for line in system.lines if line.name in buses and line.name in carried]
    for line in lines:
        if len(stand_in(line)) > 64:
            raise ConfigError(f"--bus {line}: its C boards stay on a line of the kernel called "
                              f"{stand_in(line)!r}, longer than a line name may be (64): "
                              "shorten the line's name")
    return lines


def on_kernel(board: Board, buses: Mapping[str, str]) -> Board:
    """A C board with each of its moved lines replaced by its stand-in."""
    return replace(board, can={module: stand_in(line) if line in buses else line
                               for module, line in board.can.items()})


class Bridges:
    """Each bridged line's stand-in joined to its bus, from :meth:`open` (the kernel is up,
    before bus time starts) to :meth:`close` (the error of either direction raised there)."""

    def __init__(self, system: System, buses: Mapping[str, str], socket: Path) -> None:
        self.system, self.buses, self.socket = system, buses, socket
        self.lines = bridged_lines(system, buses)
        self._open: list[tuple[str, can.BusABC, can.BusABC, Bridge]] = []

    def open(self) -> None:
        from bench.bridge import Bridge, open_external
        from bench.bus.client.simcan import SimcanBus

        for line in self.lines:
            internal = SimcanBus(stand_in(line), socket=str(self.socket),
                                 name=f"bridge-{line}", receive_own_messages=True,
                                 quiet_end=True, timestamps="bus")
            try:
                external = open_external(self.buses[line],
                                         {"bitrate": self.system.line(line).bitrate})
            except BaseException:
                internal.shutdown()
                raise
            bridge = Bridge(internal, external)
            bridge.start()
            self._open.append((line, internal, external, bridge))

    def close(self) -> None:
        errors = []
        for line, internal, external, bridge in self._open:
            try:
                bridge.stop()
            except BenchError as exc:
                errors.append(f"{line}'s C boards: {exc}")
            finally:
                internal.shutdown()
                external.shutdown()
        self._open = []
        if errors:
            raise BenchError("; ".join(errors))

    def __enter__(self) -> Bridges:
        return self

    def __exit__(self, *exc: object) -> None:
        if self._open and exc[0] is not None:  # (an error on the way: it is the one to tell)
            with suppress(BenchError):
                self.close()
        else:
            self.close()
