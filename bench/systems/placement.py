"""Which boards share a process: ``per-board``, ``packed`` or a number of processes.

Placement changes how many operating-system processes carry the boards, never what happens on the
bus: every board stays its own participant of the kernel (see
:mod:`firmware_emulators.processes.packed`), so the bus log and the plant's truth are the same for
every placement, and a test proves it per system.

Boards are grouped by the line they sit on (then by name), so that the boards a line's SYNC or
cycle wakes at one instant share a process: one wake-up for all of them. A board alone in its
group runs as it does per board (``hil-bench emulate``), which is cheaper per wake.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

from bench.errors import ConfigError
from bench.systems.model import Board

PER_BOARD, PACKED = "per-board", "packed"
DEFAULT = PACKED  # measured against the others: docs/performance.md, "Boards per process"


def parse_placement(text: str, where: str = "--placement") -> str:
    """``per-board``, ``packed`` or a positive number of board processes, checked."""
    if text in (PER_BOARD, PACKED):
        return text
    if text.isdigit() and int(text) >= 1:
        return str(int(text))
    raise ConfigError(f"{where} {text!r}: give per-board, packed, or a number of processes "
                      "(1 or more)")


def board_groups(boards: Sequence[Board], placement: str, on_buses: bool = False
                 ) -> list[list[Board]]:
    """The boards of each process, in start order: ``packed`` is one process per CPU this
    run may use (the lines' boards then run in parallel, and no more processes than CPUs
    take turns; a run on one CPU, the default in virtual time, is given ``1``: the runner),
    ``N`` is N processes, ``per-board`` one board per process.

    Boards on python-can buses (``on_buses``, real time) are ``packed`` one process per bus:
    the boards of a line wake at the same wall-clock moments, and in two processes the
    machine's scheduling puts one's frames a cycle behind the other's (TRANSP's host counted
    12-73 late cycles of 4,000 with two processes, none with one; docs/performance.md).
    So are C boards on a line that stands for one (bench/systems/bridged.py): on the kernel,
    but their frames cross to the bus in real time."""
    if placement == PER_BOARD:
        return [[board] for board in boards]
    if placement == PACKED and on_buses:
        lines: dict[tuple[str, ...], list[Board]] = {}
        for board in sorted(boards, key=lambda b: b.name):
            lines.setdefault(tuple(sorted(board.can.values())), []).append(board)
        return list(lines.values())
    processes = len(os.sched_getaffinity(0)) if placement == PACKED else int(placement)
    ordered = sorted(boards, key=lambda b: (sorted(b.can.values())[:1], b.name))
    count = max(1, min(processes, len(ordered)))
    size, extra = divmod(len(ordered), count)
    groups, start = [], 0
    for index in range(count):
        end = start + size + (1 if index < extra else 0)
        groups.append(ordered[start:end])
        start = end
    return [group for group in groups if group]
