""":func:`bench.bus.wire.frame_bits` for many frames at once, over numpy columns: a run's
timing report and the recorder's bus statistics need the exact bits of every frame, and one
Python call per frame would cost more than the rest of their work. The same C function counts
each frame (``bench/bus/_wire.c``); equal to ``frame_bits`` frame for frame
(``hil_tests/unit/test_wire_bulk.py``).
"""

from __future__ import annotations

import can
import numpy as np

from bench.bus import _wire
from bench.bus.wire import validate


def frame_bits_bulk(can_id: int, extended: bool, dlc: int, payloads: np.ndarray) -> np.ndarray:
    """Bits on the wire (SOF to EOF, stuff bits included) of data frames ``can_id``/``dlc``
    whose payloads are the rows of ``payloads`` (uint8, at least ``dlc`` columns)."""
    n = payloads.shape[0]
    padded = np.zeros((n, 8), dtype=np.uint8)
    padded[:, :dlc] = payloads[:, :dlc]
    return frames_bits(np.full(n, can_id, dtype=np.int64), np.full(n, extended),
                       np.zeros(n, dtype=bool), np.full(n, dlc, dtype=np.int64), padded)


def frames_bits(can_ids: np.ndarray, extended: np.ndarray, remote: np.ndarray,
                dlc: np.ndarray, payloads: np.ndarray) -> np.ndarray:
    """Bits on the wire of each frame (validated already), as int64."""
    out = np.zeros(len(can_ids), dtype=np.int64)
    _wire.frames_bits(out, np.ascontiguousarray(can_ids, dtype=np.int64),
                      np.ascontiguousarray(extended, dtype=bool),
                      np.ascontiguousarray(remote, dtype=bool),
                      np.ascontiguousarray(dlc, dtype=np.int64),
                      np.ascontiguousarray(payloads, dtype=np.uint8))
    return out


def columns_bits(can_ids: np.ndarray, extended: np.ndarray, remote: np.ndarray,
                 dlc: np.ndarray, lengths: np.ndarray, payloads: np.ndarray) -> int:
    """The sum of :func:`bench.bus.wire.frame_bits` over frames given as columns (data and
    remote frames; no error frames): a run's timing report counts the bits of every frame of
    its window, and one Python call per frame was a third of its cost. Each kind of frame is
    checked as ``frame_bits`` checks a frame (``validate``)."""
    if not len(can_ids):
        return 0
    # one key per kind of frame (ID, extended, remote, DLC, data bytes), each checked once
    kinds = np.unique(((((can_ids.astype(np.int64) << 1 | extended) << 1 | remote) << 5
                       | np.minimum(dlc, 31)) << 5) | np.minimum(lengths, 31))
    for key in kinds.tolist():
        length, n, rtr = key & 31, key >> 5 & 31, key >> 10 & 1
        validate(can.Message(arbitration_id=key >> 12, is_extended_id=bool(key >> 11 & 1),
                             is_remote_frame=bool(rtr), dlc=n,
                             data=None if rtr else bytes(length), check=False))
    return int(frames_bits(can_ids, extended, remote, dlc, payloads).sum())
