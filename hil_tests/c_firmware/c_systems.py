"""Systems with C boards for the tests: a firmware's sources written to a directory, a system
file naming them, and ``hil-bench up`` run on it as a user runs it (a process of its own)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import can

from bench.systems.runner import run_system
from bench.systems.toml_file import load_system
from hil_tests.reference_wire import reference_frame_bits

ROOT = Path(__file__).resolve().parents[2]

HEAD = '#include "driverlib.h"\n#include "device.h"\n'


def firmware_table(sources: list[str], **extra: str) -> str:
    items = [f"c = {json.dumps(sources)}", *(f"{k} = {v}" for k, v in extra.items())]
    return "{ " + ", ".join(items) + " }"


BITRATE = 500_000  # c_system's line


def c_system(directory: Path, boards: dict[str, tuple[str, str]], duration: float = 0.1,
             bitrate: int = BITRATE, extra: str = "", firmware: dict[str, str] | None = None,
             can: str = 'A = "bus"') -> Path:
    """A system of C boards, ``name -> (model, C source)`` (each board's firmware its own
    file), on one line ``bus``; the file's path. ``firmware``: more keys of the first
    board's firmware table (TOML values); ``can``: the first board's CAN wiring."""
    directory.mkdir(parents=True, exist_ok=True)
    text = [f'name = "c-test"\nduration = {duration}\n\n[[line]]\nname = "bus"\n'
            f"bitrate = {bitrate}\n"]
    for index, (name, (model, source)) in enumerate(boards.items()):
        (directory / f"{name}.c").write_text(source)
        table = firmware_table([f"{name}.c"], **(firmware or {} if index == 0 else {}))
        wiring = can if index == 0 else 'A = "bus"'
        text.append(f'[[board]]\nname = "{name}"\nmodel = "{model}"\ncan = {{ {wiring} }}\n'
                    f"firmware = {table}\n")
    path = directory / "system.toml"
    path.write_text("\n".join(text) + extra)
    return path


def up(*args: str | Path, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """``hil-bench up ...``; the C compiler comes from PATH as for a user."""
    env = {**os.environ, "COLUMNS": "200"}
    return subprocess.run([sys.executable, "-m", "bench", "up", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, env=env)


def frames(log: Path) -> list[tuple[int, int, bytes, bool]]:
    """(end time in ns, identifier, data, error frame) of every frame of a log."""
    return [(round(m.timestamp * 1e9), m.arbitration_id, bytes(m.data), m.is_error_frame)
            for m in can.LogReader(str(log))]


def run(directory: Path, boards: dict[str, tuple[str, str]], **kwargs: Any) -> Any:
    """The system of ``c_system`` run in this process (its boards' processes started)."""
    system = load_system(c_system(directory, boards, **kwargs))
    (directory / "run").mkdir()
    return run_system(system, directory / "run")


def isr(done: Any, board: str, name: str) -> dict[str, Any]:
    return done.boards[board]["cpu"]["isrs"][name]


def starts(log: Path, can_id: int) -> list[int]:
    """Each frame's start in us (a log's timestamps hold a microsecond exactly; every time
    here is whole microseconds): its end less its wire time, 2 us a bit."""
    return [round(m.timestamp * 1e6) - reference_frame_bits(m) * 1_000_000 // BITRATE
            for m in can.LogReader(str(log)) if m.arbitration_id == can_id]
