"""A board process's job, as the system's runner writes it down (one file per process, one
board or several) and the process reads it back (:mod:`firmware_emulators.processes.packed`,
:mod:`firmware_emulators.processes.packed_realtime`; ``hil-bench emulate`` builds the same job
from its options), and the one way a board is built from it (:func:`build_board`) and set up:
a mistake is one line, a firmware that raises in its setup is printed whole."""

from __future__ import annotations

import json
import sys
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol, TypeVar

from bench.bus.fault_spec import parse_fault
from bench.errors import BenchError, ConfigError
from firmware_emulators.boards.board import Board
from firmware_emulators.boards.faults import schedule_faults
from firmware_emulators.boards.spec import board_spec
from firmware_emulators.firmware import load_firmware
from firmware_emulators.hal.node import Node

T = TypeVar("T")


@dataclass(frozen=True)
class BoardJob:
    """One board of a process: what ``hil-bench emulate`` takes as options."""

    model: str
    firmware: str
    name: str
    node_id: int = 1
    seed: int = 0
    can: dict[str, str] = field(default_factory=dict)
    sci: dict[str, str] = field(default_factory=dict)
    params: dict[str, str] = field(default_factory=dict)
    report: str | None = None
    faults: list[str] = field(default_factory=list)  # the board's own (silent, delay)


def write_jobs(path: Path, socket: Path, jobs: list[BoardJob]) -> None:
    path.write_text(json.dumps({"socket": str(socket), "boards": [vars(j) for j in jobs]},
                               indent=1))


def read_jobs(path: Path) -> tuple[str, list[BoardJob]]:
    try:
        data = json.loads(path.read_text())
        return str(data["socket"]), [BoardJob(**job) for job in data["boards"]]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ConfigError(f"{path}: not a list of packed boards ({exc})") from None


class ProcessNode(Node, Protocol):
    """A board's node as its process holds it: it can also leave (close)."""

    def close(self) -> None: ...


N = TypeVar("N", bound=ProcessNode)


def build_board(job: BoardJob, make_node: Callable[[], N]) -> tuple[N, Board]:
    """The board of ``job`` on the node ``make_node`` opens (a kernel participant, or a wall
    clock on python-can buses), its firmware set up and its own faults scheduled: the one way
    a board is built. The board model and the firmware are found before the node joins; a
    board that fails to build closes its node."""
    spec, setup = board_spec(job.model), load_firmware(job.firmware)
    faults = [parse_fault(text) for text in job.faults]
    node = make_node()
    try:
        hardware = Board(spec, node, job.can, job.seed,
                         {**job.params, "node_id": str(job.node_id)}, job.sci)
        setup(hardware)
        schedule_faults(hardware, faults)
    except BaseException:
        node.close()
        raise
    return node, hardware


def set_up(job: BoardJob, make: Callable[[], T]) -> T | None:
    """``make()`` the board of ``job``: a wrong board, line or parameter is one line
    (:class:`BenchError`) naming the board; a firmware that raises in its setup is printed
    with its traceback from the firmware's own first frame, and gives None."""
    try:
        return make()
    except BenchError as exc:
        raise BenchError(f"board {job.name}: {exc}") from None
    except Exception as exc:  # firmware is user code: its setup's traceback
        print(f"board {job.name}: firmware {job.firmware!r} raised in its setup\n"
              f"{firmware_traceback(exc)}", file=sys.stderr, flush=True)
        return None


_ROOT = Path(__file__).resolve().parents[2]  # where bench/ and firmware_emulators/ are
_BENCH = (_ROOT / "bench", _ROOT / "firmware_emulators")  # the bench's own code...
_FIRMWARE = _ROOT / "firmware_emulators" / "firmware"  # ...but for the seed firmware


def _the_benchs(frame: traceback.FrameSummary) -> bool:
    where = Path(frame.filename).resolve()
    return any(where.is_relative_to(d) for d in _BENCH) and not where.is_relative_to(_FIRMWARE)


def firmware_traceback(exc: BaseException) -> str:
    """``exc``'s traceback from the firmware's first frame on: the bench's frames that led
    to the firmware (the runner, the board, the timers) are left out; those the firmware
    called into (a HAL function that refused) stay."""
    summary = traceback.TracebackException.from_exception(exc)
    frames = list(summary.stack)
    first = next((k for k, frame in enumerate(frames) if not _the_benchs(frame)), 0)
    summary.stack = traceback.StackSummary.from_list(frames[first:])
    return "".join(summary.format())
