"""The boards of a packed process, as the system's runner writes them down and the process
reads them back (:mod:`firmware_emulators.packed`, :mod:`firmware_emulators.packed_realtime`),
and the one way a board is set up there: a mistake is one line, a firmware that raises in its
setup is printed whole."""

from __future__ import annotations

import json
import sys
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeVar

from bench.errors import BenchError, ConfigError

T = TypeVar("T")


@dataclass(frozen=True)
class BoardJob:
    """One board of a packed process: what ``hil-bench emulate`` takes as options."""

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


def set_up(job: BoardJob, make: Callable[[], T]) -> T | None:
    """``make()`` the board of ``job``: a wrong board, line or parameter is one line
    (:class:`BenchError`); a firmware that raises in its setup is printed whole, and gives
    None."""
    try:
        return make()
    except BenchError as exc:
        raise BenchError(f"board {job.name}: {exc}") from None
    except Exception:  # firmware is user code: its setup's traceback, whole
        print(f"board {job.name}: firmware {job.firmware!r} raised in its setup\n"
              f"{traceback.format_exc()}", file=sys.stderr, flush=True)
        return None
