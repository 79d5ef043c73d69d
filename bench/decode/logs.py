"""Reading a bus log a user names: every frame python-can's readers give, or one clear error.

python-can reads a BLF that was cut short without complaint, up to the last whole container;
its header says how many objects and bytes the file was written with, so a shorter file is
reported as truncated instead of analysed as a shorter run. A text log cut in the middle of a
line is reported the same way (every writer ends its lines), and so is an ASC log that began a
trigger block and does not end it; a candump, CSV or TRC log cut at a line's end cannot be told
from a shorter log.
"""

from __future__ import annotations

import io
import struct
import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import can
from can.io.blf import BLFParseError
from can.io.player import MESSAGE_READERS

from bench.errors import ConfigError
from bench.user_files import input_file, log_format_available

READ_ERRORS = (ValueError, OSError, EOFError, struct.error, zlib.error, IndexError, KeyError,
               BLFParseError)



def channel_key(channel: object) -> str:
    """A frame's channel as the commands compare it ("" for a log without channels; python-can
    gives ints, strings or None)."""
    return "" if channel is None else str(channel)

def read_frames(path: Path, option: str = "") -> list[can.Message]:
    input_file(path, "log file", option)
    log_format_available(path, option)
    check_text_end(path)
    try:
        with can.LogReader(str(path)) as reader:
            frames = list(reader)
    except READ_ERRORS as exc:
        raise ConfigError(f"cannot read {path}: {exc or type(exc).__name__}") from None
    if isinstance(reader, can.BLFReader):
        check_blf(path, reader, frames)
    return frames


def frames_by_line(path: Path, lines: list[str]) -> dict[str, list[can.Message]]:
    """A kernel's log per line: formats that number their channels give a line's index in
    the kernel's configuration (``lines``), the others its name (docs/logs.md)."""
    names = {str(i): line for i, line in enumerate(lines)}
    per_line: dict[str, list[can.Message]] = {line: [] for line in lines}
    for msg in read_frames(path):
        channel = str(msg.channel)
        per_line.setdefault(names.get(channel, channel), []).append(msg)
    return per_line


def check_blf(path: Path, reader: can.BLFReader, frames: list[can.Message]) -> None:
    check_blf_counts(path, reader.file_size, reader.object_count, len(frames))


def check_blf_counts(path: Path, file_size: int, object_count: int, frames: int) -> None:
    """A BLF whose header says it was written longer than it is: one error, with how much of
    it is readable."""
    size = path.stat().st_size
    if file_size == 0:
        raise ConfigError(f"{path}: its writer never finished it (the BLF header is blank); "
                          f"{frames} frames are readable")
    if size < file_size:
        raise ConfigError(f"{path} is truncated: {size} of {file_size} bytes, "
                          f"{frames} of {object_count} objects readable")


TEXT_FORMATS = (".log", ".asc", ".csv", ".trc")  # python-can's text logs: a line per record
TAIL_BYTES = 4096


def check_text_end(path: Path) -> None:
    """A text log cut short: its last line has no line break (every writer ends each line
    with one), or an ASC log that began a trigger block lacks the ``End TriggerBlock`` its
    writer closes it with. One error, with how much of it is readable, as for a truncated BLF
    (before, an ASC log cut mid-record decoded its first part with exit 0, and a candump log
    decoded nothing)."""
    suffix = path.suffix.lower()
    if suffix not in TEXT_FORMATS:
        return
    with path.open("rb") as file:
        head = file.read(TAIL_BYTES).lower()
        file.seek(max(0, path.stat().st_size - TAIL_BYTES))
        tail = file.read()
    cut = not tail.endswith((b"\n", b"\r"))
    unclosed = (suffix == ".asc" and b"begin triggerblock" in head
                and not tail.rstrip().lower().endswith(b"end triggerblock"))
    if not (cut or unclosed):
        return
    text = path.read_text(errors="replace")
    whole = text[:text.rfind("\n") + 1] if cut else text
    lines = whole.count("\n")
    reader: type[Any] = MESSAGE_READERS[suffix]
    try:
        frames = sum(1 for _ in reader(io.StringIO(whole)))
    except READ_ERRORS:
        frames = 0
    why = (f"its last line (line {lines + 1}) is cut short" if cut else
           "it does not end with 'End TriggerBlock' (its writer never finished it, or it was "
           "cut at a line's end)")
    raise ConfigError(f"{path} is truncated: {why}; {lines} whole lines, {frames} frames "
                      "readable")


def copy_log(source: Path, target: Path, lines: Sequence[str] = ()) -> None:
    """A run's BLF to the user's ``target``, in the format its suffix names (BLF: the bytes).
    ``lines``: the run's lines in channel order; a format that does not number its channels
    (candump, CSV) gets each line's name, as the kernel's own log of that format has it."""
    from bench.bus.config import NUMBERED_CHANNEL_FORMATS

    if target.suffix.lower() == ".blf":
        target.write_bytes(source.read_bytes())
        return
    names = ({} if target.suffix.lower() in NUMBERED_CHANNEL_FORMATS else
             dict(enumerate(lines)))
    try:
        writer = can.Logger(str(target))
    except ValueError as exc:
        raise ConfigError(f"{target}: {exc}") from None
    with can.LogReader(str(source)) as reader:
        for msg in reader:
            if isinstance(msg.channel, int) and msg.channel in names:
                msg.channel = names[msg.channel]
            writer.on_message_received(msg)
    writer.stop()
