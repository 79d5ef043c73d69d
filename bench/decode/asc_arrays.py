"""A Vector ASC log (``1.000000 1  102  Rx   d 8 01 02 ...``) read into arrays.

python-can's ``ASCReader`` matches two regular expressions and builds a ``Message`` per line
(~10 us here). The lines of a classic data frame in hexadecimal, which is nearly every line of
a log worth decoding, are read here a block at a time with builtins mapped over the columns;
every other line (the trigger block's markers, comments, remote, error and FD frames, a decimal
log, something malformed) goes, with the few lines around it, through python-can's reader
itself (:mod:`bench.decode.text_arrays`), so each frame and each error is python-can's (a
property test compares both on random logs).

The header is read as python-can reads it: ``date``, ``base`` and ``//`` lines, up to the
``internal events logged`` line or the first line that is none of these, which python-can
consumes as well. Timestamps are the file's own numbers (python-can's default, relative
timestamps: the trigger block's date is not added).
"""

from __future__ import annotations

import io
import re
from collections.abc import Iterator
from functools import partial
from itertools import repeat
from operator import itemgetter
from pathlib import Path
from typing import TextIO

import can
import numpy as np

from bench.decode.blf_arrays import CHUNK_FRAMES, BlfFrames
from bench.decode.text_arrays import NOT_DIGIT, NOT_HEX, frames_of_messages, read_halving

# python-can's header lines (can/io/asc.py, ASCReader._extract_header), matched on the
# stripped line, in its order; its "internal events logged" line ends the header as any other
# line does
HEADER_DATE = re.compile(r"date\s+\w+\s+(?P<datetime_string>.+)", re.IGNORECASE)
HEADER_BASE = re.compile(r"base\s+(?P<base>hex|dec)(?:\s+timestamps\s+"
                         r"(?P<timestamp_format>absolute|relative))?", re.IGNORECASE)
HEADER_COMMENT = re.compile(r"//.*")
DLCS = frozenset("012345678")
NOT_SPLIT = str.maketrans("", "", "\x1c\x1d\x1e\x1f")  # what str.split() cuts at, \s does not


def asc_chunks(path: Path) -> Iterator[BlfFrames]:
    """The frames of ``path``, CHUNK_FRAMES lines at a time."""
    with path.open() as file:
        base = read_header(file)
        fast = _fast if base == "hex" else _never  # python-can reads decimal logs
        split = partial(str.split, maxsplit=6)  # a line's bytes stay one field
        prefix = f"base {base}\nno internal events logged\n"

        def slow(lines: list[str]) -> BlfFrames:
            return frames_of_messages(can.ASCReader(io.StringIO(prefix + "".join(lines))))

        while True:
            lines = file.readlines(CHUNK_FRAMES * 48)
            if not lines:
                return
            frames = read_halving(lines, split, fast, slow)
            if len(frames):
                yield frames


def read_header(file: TextIO) -> str:
    """Consume the header as python-can does; the base it sets (``hex`` unless it says)."""
    base = "hex"
    for raw in file:
        line = raw.strip()
        if HEADER_DATE.match(line) or HEADER_COMMENT.match(line):
            continue
        if found := HEADER_BASE.match(line):
            base = found.group("base")
            if base not in ("hex", "dec"):
                raise ValueError('base should be either "hex" or "dec"')  # python-can's words
            continue
        break  # the events line, or the first line that is not a header's: consumed
    return base


def _never(lines: list[str], parts: list[list[str]]) -> None:
    return None


def _fast(lines: list[str], parts: list[list[str]]) -> BlfFrames | None:
    """Every line at once, if each is ``T CH ID[x] Rx|Tx d DLC BYTES...`` with DLC <= 8 and
    that many two-digit hex bytes (what python-can's writer and CANoe write); else None."""
    text = "".join(lines)
    if not text.isascii() or text.translate(NOT_SPLIT) != text:
        return None  # str.split() would cut where python-can's ASCII \s does not
    count = len(parts)
    if not count or not set(map(len, parts)) <= {6, 7}:
        return None
    stamps, channels, idents, directions, kinds, dlcs = _columns(parts)
    if set(kinds) != {"d"} or not set(directions) <= {"Rx", "Tx"} or not set(dlcs) <= DLCS:
        return None
    if "".join(channels).translate(NOT_DIGIT):
        return None
    # python-can's timestamp is r"\d+\.\d+": digits, one dot, digits
    if "".join(stamps).translate(NOT_DIGIT) != "." * count or any(
            map(str.startswith, stamps, repeat("."))) or any(
            map(str.endswith, stamps, repeat("."))):
        return None
    extended = np.fromiter(map(str.endswith, idents, repeat("x")), bool, count)
    bare = list(map(str.removesuffix, idents, repeat("x")))
    if not all(bare) or max(map(len, bare)) > 8 or "".join(bare).translate(NOT_HEX):
        return None
    dlc = np.fromiter(map(int, dlcs), np.int64, count)
    raw = _payloads(parts, dlc)
    if raw is None:
        return None
    ids = np.fromiter(map(int, bare, repeat(16)), np.int64, count)
    if (ids > 0x1FFFFFFF).any():
        return None
    payloads = np.frombuffer(b"".join(map(bytes.ljust, raw, repeat(8), repeat(b"\x00"))),
                             np.uint8).reshape(count, 8).copy()
    false = np.zeros(count, dtype=bool)
    rx = np.fromiter(map(str.__eq__, directions, repeat("Rx")), bool, count)
    numbers = {c: int(c) - 1 for c in set(channels)}  # python-can counts channels from 0
    names = {c: str(n) for c, n in numbers.items()}
    return BlfFrames(np.fromiter(map(float, stamps), np.float64, count), ids, extended, false,
                     false.copy(), rx, dlc, np.fromiter(map(numbers.__getitem__, channels),
                                                        np.int64, count), payloads,
                     np.array(list(map(names.__getitem__, channels)), dtype=object))


def _payloads(parts: list[list[str]], dlc: np.ndarray) -> list[bytes] | None:
    """Each line's DLC bytes, or None if a line has fewer, or one not in two hex digits.

    Where the rest of a line is exactly its bytes (python-can's writer), it is read as it is;
    where more follows them (CANoe's ``Length = ... BitCount = ...``), the first DLC words."""
    rests = [p[6].rstrip() if len(p) == 7 else "" for p in parts]
    exact = np.fromiter(map(len, rests), np.int64, len(rests)) == np.maximum(3 * dlc - 1, 0)
    for i in np.flatnonzero(~exact).tolist():
        words = rests[i].split()
        if len(words) < dlc[i]:
            return None  # fewer bytes than the DLC says: python-can's frame has less data
        rests[i] = " ".join(words[:dlc[i]])
    try:
        raw = list(map(bytes.fromhex, rests))
    except ValueError:
        return None
    if (np.fromiter(map(len, raw), np.int64, len(raw)) != dlc).any():
        return None  # a byte written with other than two digits
    return raw


def _columns(parts: list[list[str]]) -> tuple[list[str], ...]:
    """The first six fields of every line, as columns (a pass in C each)."""
    return tuple(list(map(itemgetter(k), parts)) for k in range(6))
