"""The KNEE main controller's telemetry on its serial GUI link: one frame every 10 ms.

The paper's GUI keeps 2000 points of each variable over 20 s, a 100 Hz stream. Each sample is
one frame, written so that a reader can start anywhere, lose bytes and carry on:

- the **payload** (:data:`LAYOUT`, little-endian, 35 bytes): a version byte, a 16-bit sequence
  number (+1 per frame, wrapping), the controller's time in ms, then the variables in fixed
  point;
- a **CRC-16/CCITT-FALSE** (polynomial 0x1021, initial 0xFFFF; ``binascii.crc_hqx``) over the
  payload, appended big-endian;
- **COBS** framing (the ``cobs`` package) and one 0x00 delimiter: a frame never contains 0x00,
  so the next delimiter is always the next frame's start.

39 bytes a frame at 100 Hz is 3,900 bytes/s; at 115200 baud 8N1 (11,520 bytes/s) the link is
34 % busy (docs/knee.md). :class:`StreamDecoder` counts what went wrong: CRC errors, resyncs
(bytes that were not a whole frame: garbage, a truncated frame, a start mid-frame), and gaps
(frames missing by sequence number).
"""

from __future__ import annotations

import binascii
import struct
from collections.abc import Iterator
from dataclasses import dataclass, fields

from cobs import cobs

VERSION = 1
BAUD = 115200
PERIOD_NS = 10_000_000
DELIMITER = b"\x00"
# name, struct code, scale (physical = raw * scale)
LAYOUT: tuple[tuple[str, str, float], ...] = (
    ("version", "B", 1), ("seq", "H", 1), ("time_ms", "I", 1),
    ("hip_left_deg", "h", 0.01), ("hip_right_deg", "h", 0.01), ("knee_deg", "h", 0.01),
    ("phase", "B", 1), ("plantar_v", "H", 0.001),
    ("profile_mm", "H", 0.01), ("reference_mm", "H", 0.01), ("lvdt_mm", "H", 0.01),
    ("motor_rpm", "h", 1), ("pressure_bar", "H", 0.1),
    ("firing1", "H", 1e-4), ("firing2", "H", 1e-4), ("firing3", "H", 1e-4),
    ("firing4", "H", 1e-4), ("flags", "B", 1),
)
_STRUCT = struct.Struct("<" + "".join(code for _, code, _ in LAYOUT))
PAYLOAD_BYTES = _STRUCT.size
FRAME_BYTES = PAYLOAD_BYTES + 2 + 1 + 1  # CRC, COBS overhead (one code byte here), delimiter
ENCODED_BYTES = FRAME_BYTES - 1  # a frame without its delimiter: always this long
MAX_CHUNK = 2 * FRAME_BYTES  # no delimiter this long: not this protocol, resync
FLAG_EHA_LOST = 1  # the main controller has no EHA status
FLAG_OVERRUN = 2  # the control ISR overran since the last frame
FLAG_TX_DROPPED = 4  # a frame did not fit the transmit buffer (its seq is skipped)


@dataclass(frozen=True)
class Telemetry:
    version: int
    seq: int
    time_ms: int
    hip_left_deg: float
    hip_right_deg: float
    knee_deg: float
    phase: int  # 0 swing, 1 stance
    plantar_v: float
    profile_mm: float
    reference_mm: float
    lvdt_mm: float
    motor_rpm: float
    pressure_bar: float
    firing1: float
    firing2: float
    firing3: float
    firing4: float
    flags: int


FIELDS = tuple(f.name for f in fields(Telemetry))
_RANGES = {"B": (0, 0xFF), "H": (0, 0xFFFF), "h": (-0x8000, 0x7FFF), "I": (0, 0xFFFFFFFF)}


def crc16(data: bytes) -> int:
    return binascii.crc_hqx(data, 0xFFFF)


def encode(sample: Telemetry) -> bytes:
    """One frame on the wire: COBS(payload + CRC) + 0x00. Values beyond a field's range are
    clamped (a firmware saturates, it does not wrap)."""
    raw = []
    for name, code, scale in LAYOUT:
        low, high = _RANGES[code]
        raw.append(max(low, min(high, round(getattr(sample, name) / scale))))
    payload = _STRUCT.pack(*raw)
    return cobs.encode(payload + crc16(payload).to_bytes(2, "big")) + DELIMITER


def decode_payload(payload: bytes) -> Telemetry:
    values = _STRUCT.unpack(payload)
    return Telemetry(*(value * scale if scale != 1 else value
                       for value, (_, _, scale) in zip(values, LAYOUT, strict=True)))


@dataclass
class StreamDecoder:
    """Frames out of a byte stream fed in any pieces; counters of what was not a frame."""

    frames: int = 0
    crc_errors: int = 0
    resyncs: int = 0  # chunks between delimiters that were not a frame (garbage, truncation)
    gaps: int = 0  # frames missing by sequence number
    out_of_order: int = 0  # a sequence number repeated or going back (a replayed stream)
    bytes_discarded: int = 0
    last_seq: int | None = None

    def __post_init__(self) -> None:
        self._buffer = bytearray()

    def feed(self, data: bytes) -> Iterator[Telemetry]:
        self._buffer += data
        while True:
            end = self._buffer.find(0)
            if end < 0:
                if len(self._buffer) > MAX_CHUNK:  # no frame can be this long: drop it
                    self._discard(len(self._buffer))
                    self._buffer.clear()
                return
            chunk = bytes(self._buffer[:end])
            del self._buffer[: end + 1]
            if chunk:
                sample = self._frame(chunk)
                if sample is not None:
                    yield sample

    def _discard(self, count: int) -> None:
        self.resyncs += 1
        self.bytes_discarded += count

    def _frame(self, chunk: bytes) -> Telemetry | None:
        if len(chunk) > ENCODED_BYTES:
            # a frame cut short (its delimiter lost) runs into the next one: the next one is
            # the chunk's tail, whole, if the damage ended before it
            tail = chunk[-ENCODED_BYTES:]
            if self._valid(tail):
                self._discard(len(chunk) - ENCODED_BYTES)
                chunk = tail
        try:
            body = cobs.decode(chunk)
        except cobs.DecodeError:
            body = b""
        if len(body) != PAYLOAD_BYTES + 2 or body[0] != VERSION:
            self._discard(len(chunk) + 1)
            return None
        payload, crc = body[:-2], int.from_bytes(body[-2:], "big")
        if crc16(payload) != crc:
            self.crc_errors += 1
            self.bytes_discarded += len(chunk) + 1
            return None
        sample = decode_payload(payload)
        if self.last_seq is not None:
            step = (sample.seq - self.last_seq) % 0x10000
            if 0 < step < 0x8000:
                self.gaps += step - 1
            else:
                self.out_of_order += 1
        self.last_seq = sample.seq
        self.frames += 1
        return sample

    @staticmethod
    def _valid(chunk: bytes) -> bool:
        try:
            body = cobs.decode(chunk)
        except cobs.DecodeError:
            return False
        return (len(body) == PAYLOAD_BYTES + 2 and body[0] == VERSION
                and crc16(body[:-2]) == int.from_bytes(body[-2:], "big"))

    def counters(self) -> dict[str, int]:
        return {"frames": self.frames, "crc_errors": self.crc_errors, "resyncs": self.resyncs,
                "gaps": self.gaps, "out_of_order": self.out_of_order,
                "bytes_discarded": self.bytes_discarded}
