"""Run one board as a process: its participant, its peripherals, its firmware, until the run
ends. A firmware that raises is reported with its traceback and the bus time, and the process
exits with code 3; the kernel reports it gone and the rest of the network runs on."""

from __future__ import annotations

import json
import sys
import traceback
from pathlib import Path

from bench.bus.participant import Participant
from firmware_emulators.boards.board import Board
from firmware_emulators.boards.spec import board_spec
from firmware_emulators.firmware import load_firmware

FIRMWARE_CRASH = 3


def run_board(board: str, firmware: str, can_lines: dict[str, str], name: str, node_id: int,
              params: dict[str, str], seed: int, socket: str | None = None,
              report: Path | None = None, sci_links: dict[str, str] | None = None) -> int:
    spec = board_spec(board)
    setup = load_firmware(firmware)
    with Participant(name, socket) as node:
        hardware = Board(spec, node, can_lines, seed, {**params, "node_id": str(node_id)},
                         sci_links)
        setup(hardware)
        try:
            node.run()
        except Exception:  # firmware is user code: report it whole, the network goes on
            print(f"board {name} ({spec.part}): firmware {firmware!r} raised at bus time "
                  f"{node.now / 1e9:.6f} s\n{traceback.format_exc()}", file=sys.stderr,
                  flush=True)
            return FIRMWARE_CRASH
        if report is not None:
            report.write_text(json.dumps(hardware.report(), indent=2))
    return 0
