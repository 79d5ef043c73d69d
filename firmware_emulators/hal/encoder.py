"""A 12-bit absolute rotary encoder read over SPI (an AS5045-style 18-bit frame).

Frame, MSB first, in the top 18 bits of a 3-byte transfer:
``D11..D0`` position, then the status bits ``OCF`` (offset compensation finished, 1 when
ready), ``COF`` (CORDIC overflow: position invalid), ``LIN`` (linearity alarm), ``MagINC``,
``MagDEC`` (magnet too close / too far; both set: field out of range), and an even parity bit
over the 17 bits before it. 0..360 deg maps onto 4096 counts; ``zero_counts`` is the reading
calibrated to 0 deg at standing (the KNEE paper calibrates the hip that way).

Faults to inject: ``stuck`` (the frame freezes at its last value), ``parity`` (the parity bit
is wrong), ``magnet`` (MagINC and MagDEC set, position meaningless), ``cordic`` (COF set).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from bench.errors import BenchError, ConfigError

COUNTS = 4096
FRAME_BITS = 18
FAULTS = ("none", "stuck", "parity", "magnet", "cordic")
_OCF, _COF, _LIN, _MAG_INC, _MAG_DEC = 16, 8, 4, 2, 1  # status field, bits 5..1 of the frame


class EncoderFault(BenchError):
    """A frame whose parity or status says the position must not be used."""


def angle_to_counts(angle_deg: float, zero_counts: int = 0) -> int:
    return (round(angle_deg / 360.0 * COUNTS) + zero_counts) % COUNTS


def counts_to_angle(counts: int, zero_counts: int = 0) -> float:
    """Angle in degrees, in -180..180 around the calibrated zero."""
    delta = (counts - zero_counts) % COUNTS
    if delta >= COUNTS // 2:
        delta -= COUNTS
    return delta * 360.0 / COUNTS


def _parity(value: int) -> int:
    return bin(value).count("1") & 1


def encode_frame(counts: int, status: int = _OCF) -> int:
    head = ((counts & 0xFFF) << 5) | (status & 0x1F)
    return (head << 1) | _parity(head)


def decode_frame(frame: int) -> int:
    """The position counts of an 18-bit frame; :class:`EncoderFault` if it is not usable."""
    head, parity = frame >> 1, frame & 1
    if _parity(head) != parity:
        raise EncoderFault(f"encoder frame 0x{frame:05X}: parity error")
    status = head & 0x1F
    if not status & _OCF:
        raise EncoderFault(f"encoder frame 0x{frame:05X}: offset compensation not finished")
    if status & _COF:
        raise EncoderFault(f"encoder frame 0x{frame:05X}: CORDIC overflow")
    if status & _MAG_INC and status & _MAG_DEC:
        raise EncoderFault(f"encoder frame 0x{frame:05X}: magnetic field out of range")
    return head >> 5


@dataclass
class AbsoluteEncoder:
    """The device on the SPI bus; ``angle`` gives the mechanical angle at a bus time."""

    angle: Callable[[int], float]
    zero_counts: int = 0
    fault: str = "none"
    _last: int = encode_frame(0)

    def set_fault(self, fault: str) -> None:
        if fault not in FAULTS:
            raise ConfigError(f"encoder fault {fault!r}: choose one of {', '.join(FAULTS)}")
        self.fault = fault

    def frame(self, now_ns: int) -> int:
        if self.fault == "stuck":
            return self._last
        frame = encode_frame(angle_to_counts(self.angle(now_ns), self.zero_counts))
        if self.fault == "parity":
            frame ^= 1
        elif self.fault == "magnet":
            frame = encode_frame(frame >> 6, _OCF | _MAG_INC | _MAG_DEC)
        elif self.fault == "cordic":
            frame = encode_frame(frame >> 6, _OCF | _COF)
        self._last = frame
        return frame

    def transfer(self, now_ns: int) -> bytes:
        """The 3 bytes an SPI master clocks in: the 18-bit frame, left-aligned."""
        return (self.frame(now_ns) << (24 - FRAME_BITS)).to_bytes(3, "big")
