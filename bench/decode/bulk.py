"""Bulk decoding of logged frames with numpy: group by ID, cut bit fields out of 64-bit views.

For each message, the payloads of all its frames become one ``(n, 8)`` byte array, read as a
little-endian and a big-endian ``uint64`` per frame. A little-endian (Intel) signal starting at
bit ``s`` is ``(le >> s) & mask``; a big-endian (Motorola) signal whose most significant bit is
DBC bit ``s`` starts at stream position ``p = 8 * (s // 8) + 7 - s % 8`` and is
``(be >> (64 - p - length)) & mask``. Then two's complement for signed signals, IEEE views for
float signals, ``raw * scale + offset``, and choices mapped at the very end. A multiplexed
signal is decoded only in the frames whose multiplexer selects it (elsewhere it is absent, as
in cantools). The result equals cantools' ``decode_message`` frame by frame (tested).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import can
import numpy as np


@dataclass
class DecodedFrames:
    """All frames of one message: bus times, raw payloads, and each signal's values."""

    name: str
    frame_id: int
    timestamps: np.ndarray
    signals: dict[str, np.ndarray]  # exact integers or floats; see ``present`` for mux signals
    choices: dict[str, dict[int, str]]
    present: dict[str, np.ndarray]  # bool: the multiplexer selects the signal in that frame
    index: np.ndarray | None = None  # position of each frame in the decoded sequence

    def frame(self, i: int) -> dict[str, Any]:
        """Frame ``i`` as cantools returns it (choices as their names)."""
        out: dict[str, Any] = {}
        for name, values in self.signals.items():
            if not self.present[name][i]:
                continue
            value = values[i]
            value = value.item() if isinstance(value, np.generic) else value  # int or float
            table = self.choices.get(name)
            out[name] = table.get(int(value), value) if table is not None else value
        return out


def _raw(signal: Any, le: np.ndarray, be: np.ndarray) -> np.ndarray:
    mask = np.uint64((1 << signal.length) - 1) if signal.length < 64 else np.uint64(2**64 - 1)
    if signal.byte_order == "little_endian":
        return (le >> np.uint64(signal.start)) & mask
    position = 8 * (signal.start // 8) + 7 - signal.start % 8
    return (be >> np.uint64(64 - position - signal.length)) & mask


def _integral(signal: Any) -> bool:
    return not signal.is_float and float(signal.scale).is_integer() and float(
        signal.offset).is_integer()


INT64 = (-(1 << 63), (1 << 63) - 1)
UINT64 = (0, (1 << 64) - 1)


def _wrapped(value: int, bits: int = 64) -> int:
    """``value`` modulo 2**64, as a signed (``int64``) residue."""
    residue = value % (1 << bits)
    return residue - (1 << bits) if residue >= 1 << (bits - 1) else residue


def _signed(raw: np.ndarray, bits: int) -> np.ndarray:
    """``bits``-bit two's complement patterns as int64. The pattern's weight 2**bits is taken
    off in two halves: at 63 bits, 2**63 itself is no int64."""
    values = raw.astype(np.int64)
    if bits == 64:
        return values  # (the cast reads the pattern as two's complement already)
    half = np.int64(1 << (bits - 1))
    return np.where(values >= half, values - half - half, values)


def integer_range(signal: Any) -> tuple[int, int]:
    """The least and greatest value an integrally scaled signal can take."""
    scale, offset, bits = int(signal.scale), int(signal.offset), signal.length
    low, high = (-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if signal.is_signed else (
        0, (1 << bits) - 1)
    ends = (low * scale + offset, high * scale + offset)
    return min(ends), max(ends)


def _exact(signal: Any, raw: np.ndarray) -> np.ndarray:
    """``raw * scale + offset`` for integral scaling, exactly, as cantools' Python integers
    are: in int64 or uint64 where every value the signal can take fits one (modular
    arithmetic is exact whenever the true result fits, whatever the intermediate product
    does), else as Python integers (a 64-bit counter with an offset, a scale of 1e308)."""
    scale, offset, bits = int(signal.scale), int(signal.offset), signal.length
    values = _signed(raw, bits) if signal.is_signed else raw
    if scale == 1 and offset == 0:
        return values
    ends = integer_range(signal)
    if INT64[0] <= min(ends) and max(ends) <= INT64[1]:
        return (values.astype(np.int64) * np.int64(_wrapped(scale))
                + np.int64(_wrapped(offset)))
    if UINT64[0] <= min(ends) and max(ends) <= UINT64[1]:
        return (values.astype(np.uint64) * np.uint64(scale % (1 << 64))
                + np.uint64(offset % (1 << 64)))
    return values.astype(object) * scale + offset


def _physical(signal: Any, raw: np.ndarray) -> np.ndarray:
    """Values as cantools gives them: exact integers (int64/uint64, or Python integers
    beyond them) for integral scaling, float64 otherwise (a 56-bit counter would not survive
    a float)."""
    if _integral(signal):
        return _exact(signal, raw)
    if signal.is_float:
        kind = np.float32 if signal.length == 32 else np.float64
        narrow = np.uint32 if signal.length == 32 else np.uint64
        values = raw.astype(narrow).view(kind).astype(np.float64)
    elif signal.is_signed:
        values = _signed(raw, signal.length).astype(np.float64)
    else:
        values = raw.astype(np.float64)
    return values * signal.scale + signal.offset


def decode_message(spec: Any, timestamps: np.ndarray, payloads: np.ndarray) -> DecodedFrames:
    """Decode ``payloads`` (``(n, 8)`` uint8) of message ``spec``."""
    le = payloads.view("<u8").ravel()
    be = payloads.view(">u8").ravel().astype(np.uint64)
    signals: dict[str, np.ndarray] = {}
    present: dict[str, np.ndarray] = {}
    choices: dict[str, dict[int, str]] = {}
    raws = {s.name: _raw(s, le, be) for s in spec.signals}
    for signal in spec.signals:
        values = _physical(signal, raws[signal.name])
        mask = np.ones(len(timestamps), dtype=bool)
        if signal.multiplexer_ids:
            selector = raws[signal.multiplexer_signal]
            mask = np.isin(selector, np.array(signal.multiplexer_ids, dtype=np.uint64))
        signals[signal.name] = values
        present[signal.name] = mask
        if signal.choices:
            choices[signal.name] = {int(k): str(v) for k, v in signal.choices.items()}
    return DecodedFrames(spec.name, spec.frame_id, timestamps, signals, choices, present)


def not_decodable(error: np.ndarray, remote: np.ndarray, dlc: np.ndarray,
                  data_bytes: np.ndarray) -> np.ndarray:
    """Frames no DBC decodes: error and remote frames, and those with fewer data bytes than
    their DLC (a text log's line may have them; cantools refuses such data)."""
    return error | remote | (data_bytes < np.minimum(dlc, 8))


@dataclass
class FrameArrays:
    """Frames as flat arrays (ID key, DLC, error/remote, bus time, payload padded to 8
    bytes): one Python pass over the messages; grouping by message is then array work."""

    keys: np.ndarray
    lengths: np.ndarray  # the DLC
    special: np.ndarray  # not decoded (:func:`not_decodable`)
    stamps: np.ndarray
    payloads: np.ndarray

    @classmethod
    def of(cls, frames: list[can.Message]) -> FrameArrays:
        blob = b"".join(bytes(m.data).ljust(8, b"\x00")[:8] for m in frames)
        dlc = np.array([m.dlc for m in frames], dtype=np.int64)
        return cls(
            np.array([(m.arbitration_id << 1) | m.is_extended_id for m in frames],
                     dtype=np.int64),
            dlc,
            not_decodable(np.array([m.is_error_frame for m in frames], dtype=bool),
                          np.array([m.is_remote_frame for m in frames], dtype=bool), dlc,
                          np.array([len(m.data) for m in frames], dtype=np.int64)),
            np.array([m.timestamp for m in frames], dtype=np.float64),
            np.frombuffer(blob, dtype=np.uint8).reshape(-1, 8))

    def take(self, rows: np.ndarray) -> FrameArrays:
        """The frames at ``rows`` (positions into these arrays), in that order."""
        return FrameArrays(self.keys[rows], self.lengths[rows], self.special[rows],
                           self.stamps[rows], self.payloads[rows])


def decode_arrays(db: Any, arrays: FrameArrays) -> tuple[dict[str, DecodedFrames], np.ndarray]:
    """Every known message of ``arrays`` decoded in bulk (each block's ``index`` says which
    rows it holds), and a mask of the rows that could not be (unknown ID, wrong DLC, error or
    remote frames, a multiplexer value without signals)."""
    decoded: dict[str, DecodedFrames] = {}
    rejected = np.ones(len(arrays.keys), dtype=bool)
    for spec in {(m.frame_id, m.is_extended_frame): m for m in db.messages}.values():
        rows = np.flatnonzero((arrays.keys == ((spec.frame_id << 1) | spec.is_extended_frame))
                              & ~arrays.special & (arrays.lengths == spec.length))
        if not len(rows):
            continue
        valid = valid_multiplexing(spec, arrays.payloads[rows])
        rows = rows[valid]  # a multiplexer value with no signals: cantools refuses it too
        rejected[rows] = False
        decoded[spec.name] = decode_message(spec, arrays.stamps[rows], np.ascontiguousarray(
            arrays.payloads[rows]))
        decoded[spec.name].index = rows
    return decoded, rejected


def decode_log(db: Any, messages: Iterable[can.Message]) -> tuple[dict[str, DecodedFrames],
                                                                  list[can.Message]]:
    """Every known message of ``messages`` decoded in bulk, and the frames that could not be
    (see :func:`decode_arrays`)."""
    frames = list(messages)
    decoded, rejected = decode_arrays(db, FrameArrays.of(frames))
    return decoded, [frames[i] for i in np.flatnonzero(rejected)]


def valid_multiplexing(spec: Any, payloads: np.ndarray) -> np.ndarray:
    """Which frames' multiplexer values select signals (cantools refuses the others)."""
    valid = np.ones(len(payloads), dtype=bool)
    muxes = [s for s in spec.signals if s.is_multiplexer]
    if not muxes:
        return valid
    le = payloads.view("<u8").ravel()
    be = payloads.view(">u8").ravel().astype(np.uint64)
    for mux in muxes:
        ids = {i for s in spec.signals if s.multiplexer_signal == mux.name
               for i in s.multiplexer_ids or []}
        valid &= np.isin(_raw(mux, le, be), np.array(sorted(ids), dtype=np.uint64))
    return valid
