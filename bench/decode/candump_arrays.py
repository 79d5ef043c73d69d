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
from itertools import repeat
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


def _fast(parts: list[list[str]]) -> BlfFrames | None:
    """Every line read at once, a few passes in C over each column, if every line is
    :func:`_regular` (else None: the caller goes line by line)."""
    count = len(parts)
    if not count or not set(map(len, parts)) <= {3, 4}:
        return None
    stamps, channels, frames = list(zip(*parts, strict=False))[:3]  # the first three fields
    if not (all(map(str.startswith, stamps, repeat("("))) and
            all(map(str.endswith, stamps, repeat(")")))):
        return None
    idents, seps, datas = zip(*map(str.partition, frames, repeat("#")), strict=True)
    sizes, lengths = set(map(len, idents)), set(map(len, datas))
    if (set(seps) != {"#"} or min(sizes) < 1 or max(sizes) > 8 or max(lengths) > 16
            or any(n % 2 for n in lengths)):
        return None
    if "".join(idents).translate(NOT_HEX) or "".join(datas).translate(NOT_HEX):
        return None  # a remote (R) or FD (#) frame, or not hex at all
    ids = np.fromiter(map(int, idents, repeat(16)), np.int64, count)
    extended = np.fromiter(map(len, idents), np.int64, count) > 3
    if (ids[extended] >= 0x20000000).any():
        return None  # python-can's error-frame flag
    if max(map(len, parts)) == 4:
        if not {p[3] for p in parts if len(p) == 4} <= DIRECTIONS.keys():
            return None
        rx = np.fromiter((len(p) == 3 or DIRECTIONS[p[3]] for p in parts), bool, count)
    else:
        rx = np.ones(count, dtype=bool)
    times = np.fromiter(map(float, [s[1:-1] for s in stamps]), np.float64, count)
    raw = list(map(bytes.fromhex, datas))
    dlc = np.fromiter(map(len, raw), np.int64, count)
    payloads = np.frombuffer(b"".join(map(bytes.ljust, raw, repeat(8), repeat(b"\x00"))),
                             np.uint8).reshape(count, 8).copy()
    false = np.zeros(count, dtype=bool)
    return BlfFrames(times, ids & 0x1FFFFFFF, extended, false, false.copy(), rx, dlc,
                     np.full(count, -1), payloads, _channel_names(list(channels)))


def parse(lines: list[str]) -> BlfFrames:
    parts = [line.split() for line in lines]
    frames = _fast(parts)  # nearly always
    if frames is not None:
        return frames
    regular = list(map(_regular, parts))
    out: list[BlfFrames] = []
    start = 0
    for i, ok in enumerate([*regular, False]):
        if ok:
            continue
        if i > start:
            run = _fast(parts[start:i])
            assert run is not None  # regular lines, one by one
            out.append(run)
        if i < len(lines) and lines[i].strip():
            out.append(_through_python_can(lines[i]))
        start = i + 1
    return BlfFrames.join(out) if out else _through_nothing()


def _through_nothing() -> BlfFrames:
    return BlfFrames(np.zeros(0), np.zeros(0, np.int64), np.zeros(0, bool), np.zeros(0, bool),
                     np.zeros(0, bool), np.zeros(0, bool), np.zeros(0, np.int64),
                     np.zeros(0, np.int64), np.zeros((0, 8), np.uint8),
                     np.zeros(0, dtype=object))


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
