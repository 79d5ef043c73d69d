""":func:`bench.bus.wire.frame_bits` for many frames of one message at once (same ID and DLC),
with numpy: the recorder's bus statistics need the exact bits of every frame, and one Python
call per frame would cost more than the rest of the recording.

The frames' bits from SOF to the end of the data field form a matrix (one row per frame);
CRC-15 and the stuffing state machine then advance one column at a time for all rows together.
Equal to ``frame_bits`` frame for frame (``hil_tests/unit/test_wire_bulk.py``).
"""

from __future__ import annotations

import can
import numpy as np

from bench.bus.wire import _TAIL_BITS, frame_bits, unstuffed_bits, validate

_CRC_POLY = 0x4599
_CRC_MASK = 0x7FFF


def frame_bits_bulk(can_id: int, extended: bool, dlc: int, payloads: np.ndarray) -> np.ndarray:
    """Bits on the wire (SOF to EOF, stuff bits included) of data frames ``can_id``/``dlc``
    whose payloads are the rows of ``payloads`` (uint8, at least ``dlc`` columns)."""
    value, nbits = unstuffed_bits(can_id, extended, False, dlc, bytes(dlc))
    header, header_bits = value >> (8 * dlc), nbits - 8 * dlc  # SOF .. DLC
    n = payloads.shape[0]
    head = np.array([(header >> (header_bits - 1 - k)) & 1 for k in range(header_bits)],
                    dtype=np.uint8)
    data = np.unpackbits(np.ascontiguousarray(payloads[:, :dlc], dtype=np.uint8), axis=1)
    bits = np.concatenate([np.broadcast_to(head, (n, header_bits)), data], axis=1)
    crc = np.zeros(n, dtype=np.int32)
    for column in bits.T:
        feedback = column.astype(np.int32) ^ ((crc >> 14) & 1)
        crc = ((crc << 1) & _CRC_MASK) ^ (feedback * _CRC_POLY)
    crc_bits = ((crc[:, None] >> np.arange(14, -1, -1)) & 1).astype(np.uint8)
    stream = np.concatenate([bits, crc_bits], axis=1)
    last = np.full(n, 2, dtype=np.int8)  # no bit yet
    run = np.zeros(n, dtype=np.int8)
    stuffed = np.zeros(n, dtype=np.int64)
    for column in stream.T:
        full = run == 5  # five equal bits: a complementary stuff bit comes first
        stuffed += full
        last = np.where(full, 1 - last, last)
        run = np.where(full, 1, run)
        same = column == last
        run = np.where(same, run + 1, 1)
        last = column.astype(np.int8)
    stuffed += run == 5  # a run of five that ends the CRC is stuffed too
    return stream.shape[1] + stuffed + _TAIL_BITS


def columns_bits(can_ids: np.ndarray, extended: np.ndarray, remote: np.ndarray,
                 dlc: np.ndarray, lengths: np.ndarray, payloads: np.ndarray) -> int:
    """The sum of :func:`bench.bus.wire.frame_bits` over frames given as columns (data and
    remote frames; no error frames), computed per message kind at once: a run's timing report
    counts the bits of every frame of its window, and one Python call per frame was a third
    of its cost. Each kind is checked as ``frame_bits`` checks a frame (``validate``)."""
    if not len(can_ids):
        return 0
    kinds = np.stack([can_ids, extended, remote, dlc, lengths], axis=1).astype(np.int64)
    unique, where = np.unique(kinds, axis=0, return_inverse=True)
    where = where.ravel()
    total = 0
    for index, (can_id, ext, rtr, n, length) in enumerate(unique.tolist()):
        rows = where == index
        sample = can.Message(arbitration_id=can_id, is_extended_id=bool(ext),
                             is_remote_frame=bool(rtr), dlc=n,
                             data=None if rtr else bytes(length), check=False)
        if rtr:
            total += frame_bits(sample) * int(rows.sum())
            continue
        validate(sample)
        total += int(frame_bits_bulk(can_id, bool(ext), n, payloads[rows]).sum())
    return total
