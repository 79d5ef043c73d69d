"""C boards on a line that moved to a python-can bus (``--bus``).

A C board's runtime speaks the kernel's protocol only (its frames, signals and clock are the
kernel's: firmware_emulators/c_board/src/link.c), where a Python board can open any python-can
bus itself. So a C board stays on the kernel, on a line of its own that stands for the moved
one (``LINE`` + :data:`SUFFIX`, at the line's bitrate), and the runner joins that line to the
bus both ways with the bench's bridge (:mod:`bench.bridge`: a ``hil-bench bridge`` process), as
it joins a real board to an emulated network. What the C boards send crosses to the bus when it
ends on their line; what the bus carries crosses onto their line when the bridge hears it, and
arbitrates there with their own frames. So a frame between a C board and the bus is on two
wires, one after the other: its latency is the bridge's (docs/real-hardware.md). The run's log
and report of the line are the bus's, as for any moved line; the stand-in line's own is left
out of both.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

from bench.bridge import READY_PREFIX
from bench.bus.server.launcher import START_TIMEOUT_S
from bench.errors import BenchError, ConfigError
from bench.procs import Child, ChildGroup
from bench.systems.model import Board, System
from firmware_emulators.c_firmware import CFirmware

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
    """Each bridged line's stand-in joined to its bus by a ``hil-bench bridge`` process of its
    own (its two directions are threads: away from the runner's own listening, they keep the
    crossing prompt), from :meth:`open` (the kernel is up, bus time not started) to the end of
    the kernel's run, which ends them; :meth:`close` says if one failed."""

    def __init__(self, system: System, buses: Mapping[str, str], socket: Path) -> None:
        self.system, self.buses, self.socket = system, buses, socket
        self.lines = bridged_lines(system, buses)
        self.children: list[tuple[str, Child]] = []

    def open(self, group: ChildGroup, env: dict[str, str]) -> None:
        for line in self.lines:
            child = group.add(Child.python(f"bridge of {line}", [
                "-m", "bench", "bridge", "--line", stand_in(line), "--to", self.buses[line],
                "--bus-kwarg", f"bitrate={self.system.line(line).bitrate}",
                "--socket", str(self.socket)], env))
            child.wait_for_line(READY_PREFIX, START_TIMEOUT_S)
            self.children.append((line, child))

    def close(self) -> None:
        failed = [(line, code, child.output) for line, child in self.children
                  if (code := child.wait(timeout=30)) != 0]
        self.children = []
        if failed:
            raise BenchError("; ".join(f"the bridge of {line}'s C boards stopped (exit {code}):"
                                       f" {(output.strip().splitlines() or [''])[-1]}"
                                       for line, code, output in failed))
