"""``hil-bench emulate`` of a board with C firmware: on a kernel line (this process becomes the
board's host), or on python-can buses in real time.

A C board's runtime speaks the kernel's protocol only. So on a python-can bus
(``--can A=socketcan:vcan0``) the command starts a private kernel in real time with one line per
CAN module (``BOARD.A--c-boards``, at ``$CAN_BITRATE`` or 1 Mbit/s), runs the board on it and
joins each line to its bus with the bench's bridge, as ``hil-bench up --bus`` does for a
system's C boards (bench/systems/bridged.py). The board's inputs are held where
``--param signal.NAME=VALUE`` puts them (the runtime's ``--hold``: from bus time 0 on); a kernel
of someone else's (``--socket``) cannot carry its line, so that combination is one clear error.
It runs until ``--duration`` seconds of bus time, SIGINT or SIGTERM.
"""

from __future__ import annotations

import os
import sys
import tempfile
from contextlib import suppress
from pathlib import Path
from typing import TYPE_CHECKING

from bench.errors import BenchError, BenchTimeoutError, ConfigError
from bench.procs import Child
from firmware_emulators.boards.spec import BoardSpec
from firmware_emulators.c_firmware import CFirmware, board_argv, build
from firmware_emulators.c_host import host_argv
from firmware_emulators.processes.runner import held_signals, stop_on_signals

if TYPE_CHECKING:
    import can

    from bench.bridge import Bridge

DEFAULT_BITRATE = 1_000_000


def exec_on_kernel(firmware: CFirmware, argv: list[str], socket: str | None) -> int:
    """The board's host is this process from here on, on the kernel at ``socket``."""
    from bench.bus.paths import resolve_socket_path

    command = host_argv(firmware.variant, str(resolve_socket_path(socket)), [argv])
    os.execv(command[0], command)
    return 0  # (never reached)


def run_on_buses(firmware: CFirmware, spec: BoardSpec, name: str, can: dict[str, str],
                 wiring: list[str], params: dict[str, str], report: str | None, seed: int,
                 socket: str | None, duration_s: float | None) -> int:
    """The board on a private realtime kernel, each CAN module's line bridged to its bus."""
    from bench.bus.config import KernelConfig, LineSpec
    from bench.bus.server.launcher import KernelProcess
    from bench.procs import ChildGroup
    from bench.units import NS_PER_S

    if socket is not None:
        raise ConfigError("--socket with C firmware on a python-can bus: the board's line is a "
                          "kernel's of its own, which another kernel cannot carry; give its "
                          "inputs as --param signal.NAME=VALUE instead")
    unknown = sorted(key for key in params if not key.startswith("signal."))
    if unknown:
        raise ConfigError(f"--param {unknown[0]}: C firmware takes its parameters as --define; "
                          "--param gives it held inputs only (signal.NAME=VALUE)")
    holds = [part for signal, value in held_signals(params).items()
             for part in ("--hold", f"{signal}={value!r}")]
    try:
        bitrate = int(os.environ.get("CAN_BITRATE", DEFAULT_BITRATE))
    except ValueError:
        raise ConfigError(f"CAN_BITRATE={os.environ['CAN_BITRATE']!r}: give bits a second, "
                          "e.g. 500000") from None
    lines = {module: f"{name}.{module}--c-boards" for module in can}
    stopping = stop_on_signals()
    with tempfile.TemporaryDirectory(prefix="hil-emulate-") as private:
        path = Path(private) / "kernel.sock"
        config = KernelConfig(lines=[LineSpec(line, bitrate) for line in lines.values()],
                              clock="realtime", socket_path=path,
                              participants=1,
                              until_ns=None if duration_s is None else round(
                                  duration_s * NS_PER_S))
        argv = board_argv(build(firmware, spec), firmware, spec, name, lines, report, seed)
        with ChildGroup() as group:
            kernel = group.add(KernelProcess(config))
            bridges = [_bridge(line, can[module], bitrate, path)
                       for module, line in lines.items()]
            board = group.add(Child(name, host_argv(firmware.variant, str(path),
                                                    [[*argv, *wiring, *holds]])))
            print(f"board {name} ({spec.part}) runs in real time on "
                  f"{', '.join(sorted(can.values()))} (C firmware, bridged)", flush=True)
            try:
                while kernel.proc.poll() is None and board.proc.poll() is None and not stopping:
                    stopping_or_end(kernel)
            finally:
                errors = []
                for bridge, internal, external in bridges:  # (first: the kernel's end is no
                    try:                                     # error of theirs)
                        bridge.stop()
                    except BenchError as exc:
                        errors.append(str(exc))
                    internal.shutdown()
                    external.shutdown()
                kernel.stop()
                code = board.wait(timeout=30)
        if code != 0:
            print(board.output, file=sys.stderr, end="")
            return code
        if errors:
            raise BenchError("; ".join(errors))
    return 0


def stopping_or_end(kernel: Child) -> None:
    """A tenth of a second of the kernel's run (SIGINT and SIGTERM come between)."""
    with suppress(BenchTimeoutError):
        kernel.wait(timeout=0.1)


Bridged = tuple["Bridge", "can.BusABC", "can.BusABC"]


def _bridge(line: str, where: str, bitrate: int, socket: Path) -> Bridged:
    from bench.bridge import Bridge, open_external, open_line

    internal = open_line(line, str(socket))
    try:
        external = open_external(where, {"bitrate": bitrate})
    except BaseException:
        internal.shutdown()
        raise
    bridge = Bridge(internal, external)
    bridge.start()
    return bridge, internal, external
