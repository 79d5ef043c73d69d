"""A candump log (``candump -L``: ``(1.000000) can0 123#DEADBEEF``) read into arrays.

python-can's ``CanutilsLogReader`` builds a ``Message`` per line (~5 us here). The lines of
a classic data frame, which is nearly every line of a log worth decoding, are read here with
builtins mapped over a chunk of lines (``str.split``, ``float``, ``int(x, 16)``,
``bytes.fromhex``); any other line (a remote or FD frame, an error frame, a direction suffix,
something malformed) goes through python-can's reader itself, so each frame and each error is
python-can's (a property test compares both on random logs).
"""

from __future__ import annotations

import io
from collections.abc import Iterator
from pathlib import Path

import can
import numpy as np

from bench.decode.blf_arrays import CHUNK_FRAMES, BlfFrames

HEX = set("0123456789abcdefABCDEF")
DIRECTIONS = {"R": True, "r": True, "T": False, "t": False}  # is_rx
NOT_HEX = str.maketrans("", "", "0123456789abcdefABCDEF")  # translate() leaves what is not hex


def candump_chunks(path: Path) -> Iterator[BlfFrames]:
    """The frames of ``path``, CHUNK_FRAMES lines at a time."""
    with path.open() as file:
        while True:
            lines = file.readlines(CHUNK_FRAMES * 32)
            if not lines:
                return
            frames = parse(lines)
            if len(frames):
                yield frames


def _regular(parts: list[str]) -> bool:
    """A line python-can reads as a classic data frame: ``(T) CH ID#HEX`` and perhaps the
    direction (`` R`` received, `` T`` sent; python-can's writer adds it)."""
    if len(parts) != 3 and not (len(parts) == 4 and parts[3] in DIRECTIONS):
        return False
    stamp, _, frame = parts[:3]
    ident, sep, data = frame.partition("#")
    return (sep == "#" and stamp[:1] == "(" and stamp[-1:] == ")" and 0 < len(ident) <= 8
            and len(data) % 2 == 0 and len(data) <= 16 and HEX.issuperset(ident)
            and HEX.issuperset(data) and (len(ident) <= 3 or int(ident, 16) < 0x20000000))


def _all_regular(parts: list[list[str]]) -> bool:
    """:func:`_regular` for every line at once, with a few passes in C over the chunk."""
    if not parts or not set(map(len, parts)) <= {3, 4}:
        return False
    if not {p[3] for p in parts if len(p) == 4} <= DIRECTIONS.keys():
        return False
    if "".join(p[0][0] + p[0][-1] for p in parts) != "()" * len(parts):
        return False
    frames = [p[2] for p in parts]
    if sum(map(str.count, frames, ["#"] * len(frames))) != len(frames):
        return False
    idents, _, datas = zip(*map(str.partition, frames, ["#"] * len(frames)), strict=True)
    sizes, lengths = set(map(len, idents)), set(map(len, datas))
    if min(sizes) < 1 or max(sizes) > 8 or max(lengths) > 16 or any(n % 2 for n in lengths):
        return False
    if "".join(idents).translate(NOT_HEX) or "".join(datas).translate(NOT_HEX):
        return False
    return all(int(i, 16) < 0x20000000 for i in idents if len(i) > 3)


def parse(lines: list[str]) -> BlfFrames:
    parts = [line.split() for line in lines]
    if _all_regular(parts):  # nearly always: one pass per column, no test per line
        return _columns(parts)
    regular = list(map(_regular, parts))
    out: list[BlfFrames] = []
    start = 0
    for i, ok in enumerate([*regular, False]):
        if ok:
            continue
        if i > start:
            out.append(_columns(parts[start:i]))
        if i < len(lines) and lines[i].strip():
            out.append(_through_python_can(lines[i]))
        start = i + 1
    return BlfFrames.join(out) if out else BlfFrames.join([_columns([])])


def _columns(parts: list[list[str]]) -> BlfFrames:
    count = len(parts)
    stamps = np.fromiter((float(p[0][1:-1]) for p in parts), np.float64, count)
    channels = [p[1] for p in parts]
    idents, datas = zip(*(p[2].split("#", 1) for p in parts), strict=True) if parts else ((), ())
    ids = np.fromiter(map(int, idents, [16] * count), np.int64, count)
    extended = np.fromiter(map(len, idents), np.int64, count) > 3
    raw = list(map(bytes.fromhex, datas))
    dlc = np.fromiter(map(len, raw), np.int64, count)
    payloads = np.frombuffer(b"".join(r.ljust(8, b"\x00") for r in raw),
                             np.uint8).reshape(count, 8).copy()
    false = np.zeros(count, dtype=bool)
    rx = np.fromiter((len(p) == 3 or DIRECTIONS[p[3]] for p in parts), bool, count)
    return BlfFrames(stamps, ids & 0x1FFFFFFF, extended, false, false.copy(), rx, dlc,
                     np.full(count, -1), payloads, _channel_names(channels))


def _channel_names(channels: list[str]) -> np.ndarray:
    """Each channel as python-can gives it, then as text: a number ("01" is 1) or a name."""
    distinct = {c: str(int(c)) if c.isdigit() else c for c in set(channels)}
    return np.array([distinct[c] for c in channels], dtype=object)


def _through_python_can(line: str) -> BlfFrames:
    (msg,) = list(can.CanutilsLogReader(io.StringIO(line)))
    data = bytes(msg.data or b"")[:8]
    channel = "" if msg.channel is None else str(msg.channel)
    return BlfFrames(np.array([msg.timestamp]), np.array([msg.arbitration_id], np.int64),
                     np.array([msg.is_extended_id]), np.array([msg.is_remote_frame]),
                     np.array([msg.is_error_frame]), np.array([msg.is_rx]),
                     np.array([msg.dlc], np.int64), np.full(1, -1),
                     np.frombuffer(data.ljust(8, b"\x00"), np.uint8).reshape(1, 8).copy(),
                     np.array([channel], dtype=object))
