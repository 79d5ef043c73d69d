"""A run's log per line as columns: what the measurements read, without a python-can
``Message`` per frame.

A scenario measures its timing, its frames' content and its signals from its own bus log after
the run. Read back with python-can's reader and handed on as ``Message`` objects, that cost more
than the measurements themselves (a third of a PALExo run's measuring); read with the bench's
array readers (:func:`bench.decode.chunks.read_chunks`, the same frames field for field), each
line is a few numpy columns, and every measurement is array work.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path

import can
import numpy as np

from bench.decode.bulk import FrameArrays, not_decodable
from bench.decode.chunks import read_chunks


@dataclass
class LineFrames:
    """One line's frames in bus order."""

    stamps: np.ndarray  # float64 s
    can_ids: np.ndarray  # int64, without the extended flag
    extended: np.ndarray  # bool
    remote: np.ndarray  # bool
    error: np.ndarray  # bool
    dlc: np.ndarray  # int64
    lengths: np.ndarray  # int64: the bytes of data (python-can's len(msg.data))
    payloads: np.ndarray  # (n, 8) uint8, zero beyond the data

    def __len__(self) -> int:
        return len(self.stamps)

    @property
    def keys(self) -> np.ndarray:
        """ID and extended flag in one integer (``id << 1 | extended``), as the DBCs key them."""
        return (self.can_ids << 1) | self.extended

    def take(self, rows: np.ndarray) -> LineFrames:
        """The frames at ``rows`` (a mask, or positions in order)."""
        return LineFrames(**{f.name: getattr(self, f.name)[rows] for f in fields(self)})

    def within(self, start_s: float, end_s: float = np.inf) -> LineFrames:
        """The frames from ``start_s`` up to, not including, ``end_s``."""
        return self.take((self.stamps >= start_s) & (self.stamps < end_s))

    def data(self, row: int) -> bytes:
        return bytes(self.payloads[row, :self.lengths[row]])

    def arrays(self) -> FrameArrays:
        """What bulk decoding reads (:func:`bench.decode.bulk.decode_arrays`)."""
        return FrameArrays(self.keys, self.dlc,
                           not_decodable(self.error, self.remote, self.dlc, self.lengths),
                           self.stamps, self.payloads)

    @classmethod
    def empty(cls) -> LineFrames:
        return cls.of_messages([])

    @classmethod
    def join(cls, parts: Sequence[LineFrames]) -> LineFrames:
        if not parts:
            return cls.empty()
        return LineFrames(**{f.name: np.concatenate([getattr(p, f.name) for p in parts])
                             for f in fields(cls)})

    @classmethod
    def of_messages(cls, messages: Sequence[can.Message]) -> LineFrames:
        blob = b"".join(bytes(m.data).ljust(8, b"\x00")[:8] for m in messages)
        return cls(np.array([m.timestamp for m in messages], dtype=np.float64),
                   np.array([m.arbitration_id for m in messages], dtype=np.int64),
                   np.array([m.is_extended_id for m in messages], dtype=bool),
                   np.array([m.is_remote_frame for m in messages], dtype=bool),
                   np.array([m.is_error_frame for m in messages], dtype=bool),
                   np.array([m.dlc for m in messages], dtype=np.int64),
                   np.array([len(m.data) for m in messages], dtype=np.int64),
                   np.frombuffer(blob, dtype=np.uint8).reshape(-1, 8))


def read_lines(path: Path, lines: list[str]) -> dict[str, LineFrames]:
    """A kernel's log per line: formats that number their channels give a line's index in
    the kernel's configuration (``lines``), the others its name (docs/logs.md); a channel
    that is neither is a line of its own name."""
    names = {str(i): line for i, line in enumerate(lines)}
    parts: dict[str, list[LineFrames]] = {line: [] for line in lines}
    for chunk in read_chunks(path):
        channels = np.array([names.get(c, c) for c in chunk.channels.tolist()], dtype=object)
        frames = LineFrames(chunk.arrays.stamps, chunk.can_ids, (chunk.arrays.keys & 1) == 1,
                            chunk.remote, chunk.error, chunk.arrays.lengths, chunk.datalen,
                            chunk.arrays.payloads)
        for line in dict.fromkeys(channels.tolist()):
            parts.setdefault(line, []).append(frames.take(channels == line))
    return {line: LineFrames.join(chunks) for line, chunks in parts.items()}
