"""A board that runs C firmware: its executable (built when the system was loaded; the cache
has it) in a process of its own, so that its crash and its globals are its own; and what it is
told besides its firmware: the protected messages of its lines, from their DBCs, and the faults
its board model injects (firmware_emulators/c_board/src/model_e2e.c)."""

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


def c_board_process(board: Board, system: System, socket: Path, report: Path, plan: FaultPlan,
                    buses: Mapping[str, str]) -> Child:
    """A board running C firmware: its executable (built when the system was loaded; the
    cache has it), a process of its own, so that its crash and its globals are its own."""
    from firmware_emulators.boards.spec import board_spec
    from firmware_emulators.c_firmware import board_argv, build

    assert isinstance(board.firmware, CFirmware)
    if any(line in buses for line in board.can.values()):
        raise ConfigError(f"board {board.name}: C firmware runs on the simulated lines only "
                          "(--bus moves a line to a python-can bus)")
    spec = board_spec(board.model)
    executable = build(board.firmware, spec)
    env = {}
    if board.firmware.coverage_dir is not None:
        from firmware_emulators.c_coverage import coverage_env

        env = coverage_env(board.firmware, spec, board.name)
    argv = board_argv(executable, board.firmware, spec, board.name, str(socket),
                      dict(board.can), str(report))
    wiring = [part for key, items in (("--encoder", board.spi), ("--adc", board.adc),
                                      ("--sci", board.sci))
              for pin, signal in sorted(items.items()) for part in (key, f"{pin}={signal}")]
    child = Child(board.name, [*argv, *wiring, *protect_args(board, system),
                               *fault_args(board, plan)], env)
    if board.firmware.debug:
        print(f"board {board.name} waits once set up, for a debugger: {gdb_command(child.pid)} "
              "then 'continue' (bus time waits for it)", file=sys.stderr, flush=True)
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

    kinds = (*MODEL_KINDS, "encoder")  # (its encoders are the model's too)
    argv = []
    for fault in plan.board(board.name):
        if fault.kind not in kinds:
            raise ConfigError(f"board {board.name}: {fault.text}: {fault.kind} faults are not "
                              "emulated for C firmware yet (its board model injects "
                              f"{', '.join(kinds)})")
        if fault.kind == "encoder" and not board.spi:
            raise ConfigError(f"board {board.name}: {fault.text}: it has no SPI encoder "
                              "(spi = { A = \"SIGNAL\" } wires one)")
        end = -1 if fault.end_ns is None else fault.end_ns
        argv += ["--fault", f"{fault.kind}:{fault.start_ns}:{end}:{model_param(fault)}"]
    return argv
