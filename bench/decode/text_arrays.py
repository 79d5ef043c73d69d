"""What the text-log array readers (candump, ASC) share: reading a block of lines at once where
every line is regular, python-can's reader for the few blocks that are not, and frames as
columns from python-can's ``Message`` objects.

A reader's fast path reads a whole block of lines with builtins mapped over columns, and gives
up (None) on the first line it is not sure python-can reads as a classic data frame; the block
is then halved, and each half tried again, down to blocks of SMALL_BLOCK lines, which
python-can's reader reads whole. So every unusual line, and every error, is python-can's, and a
block of a few odd lines costs a few of its own.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

import can
import numpy as np

from bench.decode.blf_arrays import BlfFrames

SMALL_BLOCK = 64  # lines python-can reads whole once a block with an unusual line is this small
DIGITS = "0123456789"
HEX = "0123456789abcdefABCDEF"
NOT_HEX = str.maketrans("", "", HEX)  # translate() leaves what is not hex
NOT_DIGIT = str.maketrans("", "", DIGITS)


def read_halving(lines: list[str], split: Callable[[str], list[str]],
                 fast: Callable[[list[str], list[list[str]]], BlfFrames | None],
                 slow: Callable[[list[str]], BlfFrames]) -> BlfFrames:
    """The frames of ``lines``: each line ``split`` once, then ``fast`` on the whole block
    where it can, else on the two halves each the same way, and ``slow`` (python-can) on
    blocks of SMALL_BLOCK lines or fewer."""
    return _halving(lines, list(map(split, lines)), fast, slow)


def _halving(lines: list[str], parts: list[list[str]],
             fast: Callable[[list[str], list[list[str]]], BlfFrames | None],
             slow: Callable[[list[str]], BlfFrames]) -> BlfFrames:
    frames = fast(lines, parts)
    if frames is not None:
        return frames
    if len(lines) <= SMALL_BLOCK:
        return slow(lines)
    half = len(lines) // 2
    return BlfFrames.join([_halving(lines[:half], parts[:half], fast, slow),
                           _halving(lines[half:], parts[half:], fast, slow)])


def frames_of_messages(messages: Iterable[can.Message]) -> BlfFrames:
    """python-can's frames as columns, each channel as text (``""`` where it has none)."""
    messages = list(messages)
    if not messages:
        return BlfFrames.empty()
    count = len(messages)
    data = [bytes(m.data or b"")[:8] for m in messages]
    channels = ["" if m.channel is None else str(m.channel) for m in messages]
    return BlfFrames(np.array([m.timestamp for m in messages]),
                     np.array([m.arbitration_id for m in messages], np.int64),
                     np.array([m.is_extended_id for m in messages], bool),
                     np.array([m.is_remote_frame for m in messages], bool),
                     np.array([m.is_error_frame for m in messages], bool),
                     np.array([m.is_rx for m in messages], bool),
                     np.array([m.dlc for m in messages], np.int64), np.full(count, -1),
                     np.frombuffer(b"".join(d.ljust(8, b"\x00") for d in data),
                                   np.uint8).reshape(count, 8).copy(),
                     np.array(channels, dtype=object),
                     np.array([len(d) for d in data], np.int64))
