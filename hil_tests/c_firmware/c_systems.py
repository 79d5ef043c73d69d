"""Systems with C boards for the tests: a firmware's sources written to a directory, a system
file naming them, and ``hil-bench up`` run on it as a user runs it (a process of its own)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import can

ROOT = Path(__file__).resolve().parents[2]

HEAD = '#include "driverlib.h"\n#include "device.h"\n'


def firmware_table(sources: list[str], **extra: str) -> str:
    items = [f"c = {json.dumps(sources)}", *(f"{k} = {v}" for k, v in extra.items())]
    return "{ " + ", ".join(items) + " }"


def c_system(directory: Path, boards: dict[str, tuple[str, str]], duration: float = 0.1,
             bitrate: int = 500_000, extra: str = "", firmware: dict[str, str] | None = None,
             ) -> Path:
    """A system of C boards, ``name -> (model, C source)`` (each board's firmware its own
    file), on one line ``bus``; the file's path. ``firmware``: more keys of the first
    board's firmware table (TOML values)."""
    directory.mkdir(parents=True, exist_ok=True)
    text = [f'name = "c-test"\nduration = {duration}\n\n[[line]]\nname = "bus"\n'
            f"bitrate = {bitrate}\n"]
    for index, (name, (model, source)) in enumerate(boards.items()):
        (directory / f"{name}.c").write_text(source)
        table = firmware_table([f"{name}.c"], **(firmware or {} if index == 0 else {}))
        text.append(f'[[board]]\nname = "{name}"\nmodel = "{model}"\ncan = {{ A = "bus" }}\n'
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
