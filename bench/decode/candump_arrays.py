"""A candump log (``candump -L``: ``(1.000000) can0 123#DEADBEEF``) read into arrays.

python-can's ``CanutilsLogReader`` builds a ``Message`` per line (~5 us here). The lines of
a classic data frame, which is nearly every line of a log worth decoding, are read here in C
where every line of a chunk is plain (:func:`bench.decode.speedups.candump`), else with
builtins mapped over a chunk of lines (``str.split``, ``float``, ``int(x, 16)``,
``bytes.fromhex``); any other line (a remote or FD frame, an error frame, something
malformed) goes, with the few lines around it, through python-can's reader itself, so each
frame and each error is python-can's (a property test compares both on random logs).
"""

from __future__ import annotations

import io
from collections.abc import Iterator
from itertools import repeat
from operator import itemgetter
from pathlib import Path

import can
import numpy as np

from bench.decode.blf_arrays import CHUNK_FRAMES, BlfFrames
from bench.decode.speedups import candump
from bench.decode.text_arrays import NOT_HEX, frames_of_messages, read_halving

DIRECTIONS = {"R": True, "r": True, "T": False, "t": False}  # is_rx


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


def _fast(parts: list[list[str]]) -> BlfFrames | None:
    """Every line read at once, a few passes in C over each column, if every line is one
    python-can reads as a classic data frame: ``(T) CH ID#HEX``, perhaps with the direction
    (`` R`` received, `` T`` sent; python-can's writer adds it). Else None."""
    count = len(parts)
    if not count or not set(map(len, parts)) <= {3, 4}:
        return None
    stamps, channels, frames = (list(map(itemgetter(k), parts)) for k in range(3))
    if not (all(map(str.startswith, stamps, repeat("("))) and
            all(map(str.endswith, stamps, repeat(")")))):
        return None
    parted = list(map(str.partition, frames, repeat("#")))
    idents, seps, datas = (list(map(itemgetter(k), parted)) for k in range(3))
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
    inside = map(str.__getitem__, stamps, repeat(slice(1, -1)))  # "(T)" -> "T"
    times = np.fromiter(map(float, inside), np.float64, count)
    raw = list(map(bytes.fromhex, datas))
    dlc = np.fromiter(map(len, raw), np.int64, count)
    payloads = np.frombuffer(b"".join(map(bytes.ljust, raw, repeat(8), repeat(b"\x00"))),
                             np.uint8).reshape(count, 8).copy()
    false = np.zeros(count, dtype=bool)
    return BlfFrames(times, ids & 0x1FFFFFFF, extended, false, false.copy(), rx, dlc,
                     np.full(count, -1), payloads, _channel_names(list(channels)))


def parse(lines: list[str]) -> BlfFrames:
    """The frames of ``lines``: at once in C where every line is plain (and the extension is
    built), else :func:`~bench.decode.text_arrays.read_halving`."""
    frames = _plain(lines)
    if frames is not None:
        return frames
    return read_halving(lines, str.split, lambda block, parts: _fast(parts),
                        _through_python_can)


def _plain(lines: list[str]) -> BlfFrames | None:
    """``lines`` read by :func:`bench.decode.speedups.candump`, if it reads them all."""
    parsed = candump(lines) if lines else None
    if parsed is None:
        return None
    stamps, ids, extended, rx, dlc, payloads, which, channels = parsed
    count = len(lines)
    false = np.zeros(count, dtype=bool)
    names = _channel_names(channels)[np.frombuffer(which, np.int64)]
    return BlfFrames(np.frombuffer(stamps, np.float64).copy(),
                     np.frombuffer(ids, np.int64).copy(), np.frombuffer(extended, bool).copy(),
                     false, false.copy(), np.frombuffer(rx, bool).copy(),
                     np.frombuffer(dlc, np.int64).copy(), np.full(count, -1),
                     np.frombuffer(payloads, np.uint8).reshape(count, 8).copy(), names)


def _channel_names(channels: list[str]) -> np.ndarray:
    """Each channel as python-can gives it, then as text: a number ("01" is 1) or a name."""
    distinct = {c: str(int(c)) if c.isdigit() else c for c in set(channels)}
    return np.array([distinct[c] for c in channels], dtype=object)


def _through_python_can(lines: list[str]) -> BlfFrames:
    return frames_of_messages(can.CanutilsLogReader(io.StringIO("".join(lines))))
