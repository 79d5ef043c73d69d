"""Boards that run C firmware: their shared objects (built when the system was loaded; the cache
has them) in a host process (``firmware_emulators.c_host``), one board or several, each with its
own globals; and what each is told besides its firmware: the protected messages of its lines,
from their DBCs, and the faults its board model injects (firmware_emulators/c_board/src/
model_e2e.c)."""

from __future__ import annotations

import sys
from collections.abc import Mapping
from pathlib import Path

from bench.contract.dbc import load_dbc
from bench.contract.e2e import checksum_byte, counter_bits
from bench.errors import ConfigError
from bench.procs import Child
from bench.systems.fault_plan import FaultPlan
from bench.systems.model import Board, System
from firmware_emulators.c_firmware import CFirmware


def alone(board: Board) -> bool:
    """A C board that needs a process of its own: one a person debugs (gdb stops the whole
    process), a sanitized or coverage build (a finding, or its counts, are its own)."""
    assert isinstance(board.firmware, CFirmware)
    return board.firmware.debug or board.firmware.variant != ""


def c_boards_process(group: list[Board], system: System, socket: Path,
                     reports: Mapping[str, Path], plan: FaultPlan) -> Child:
    """The host process of ``group``'s C boards (one, or several of one variant: they share
    its fate, docs/c-firmware.md), on the kernel's lines (a line moved to a python-can bus:
    its stand-in, bench/systems/bridged.py)."""
    from firmware_emulators.boards.spec import board_spec
    from firmware_emulators.c_firmware import board_argv, build
    from firmware_emulators.c_host import host_argv

    env: dict[str, str] = {}
    boards = []
    for board in group:
        assert isinstance(board.firmware, CFirmware)
        spec = board_spec(board.model)
        if board.firmware.coverage_dir is not None:
            from firmware_emulators.c_coverage import coverage_env

            env = coverage_env(board.firmware, spec, board.name)  # (such a board is alone)
        argv = board_argv(build(board.firmware, spec), board.firmware, spec, board.name,
                          dict(board.can), str(reports[board.name]), system.seed)
        if board.adc_noise_v:
            argv += ["--adc-noise", repr(board.adc_noise_v)]
        wiring = [part for key, items in (("--encoder", board.spi), ("--adc", board.adc),
                                          ("--sci", board.sci))
                  for pin, signal in sorted(items.items()) for part in (key, f"{pin}={signal}")]
        boards.append([*argv, *wiring, *protect_args(board, system), *fault_args(board, plan)])
    assert isinstance(group[0].firmware, CFirmware)
    name = group[0].name if len(group) == 1 else f"boards {', '.join(b.name for b in group)}"
    child = Child(name, host_argv(group[0].firmware.variant, str(socket), boards), env)
    if group[0].firmware.debug:
        print(f"board {group[0].name} waits once set up, for a debugger: "
              f"{gdb_command(child.pid)} then 'continue' (bus time waits for it)",
              file=sys.stderr, flush=True)
    return child


def gdb_command(pid: int) -> str:
    """How to attach to a C board: the runtime probes an idle background loop with SIGUSR1
    (a timer signal during its turns), which gdb would stop at."""
    return f"gdb -p {pid} -ex 'handle SIGUSR1 nostop noprint pass'"


def protect_args(board: Board, system: System) -> list[str]:
    """``--protect`` for each message with an AliveCounter or a checksum on the board's lines
    (the board model rewrites the frames it sends of them under an E2E fault)."""
    dbcs = {line.name: line.dbc for line in system.lines}
    argv = []
    for module, line in sorted(board.can.items()):
        dbc = dbcs.get(line)
        if dbc is None:
            continue
        for message in load_dbc(dbc).messages:
            index, bits = checksum_byte(message), counter_bits(message)
            if index is None and not bits:
                continue
            argv += ["--protect", f"{module}:{message.frame_id}:{-1 if index is None else index}:"
                                  f"{','.join(map(str, bits)) or '-'}"]
    return argv


def fault_args(board: Board, plan: FaultPlan) -> list[str]:
    """``--fault`` for each of the plan's faults inside the board: the model's kinds only."""
    from firmware_emulators.boards.faults import MODEL_KINDS, model_param
    from firmware_emulators.boards.spec import board_spec

    kinds = (*MODEL_KINDS, "encoder", "adc")  # (its encoders and ADCs are the model's too)
    argv = []
    for fault in plan.board(board.name):
        if fault.kind not in kinds:
            raise ConfigError(f"board {board.name}: {fault.text}: {fault.kind} faults are not "
                              "emulated for C firmware yet (its board model injects "
                              f"{', '.join(kinds)})")
        if fault.kind == "encoder" and not board.spi:
            raise ConfigError(f"board {board.name}: {fault.text}: it has no SPI encoder "
                              "(spi = { A = \"SIGNAL\" } wires one)")
        adcs = board_spec(board.model).adc_modules
        if fault.kind == "adc" and not 0 <= int(fault.params["channel"]) < 16 * len(adcs):
            raise ConfigError(f"board {board.name}: {fault.text}: a C board's ADC input is "
                              "channel = 16 x module + input (A0 = 0, B3 = 19; the "
                              f"{board.model} has ADC-{'/'.join(adcs)})")
        end = -1 if fault.end_ns is None else fault.end_ns
        argv += ["--fault", f"{fault.kind}:{fault.start_ns}:{end}:{model_param(fault)}"]
    return argv
