"""A 12-bit absolute rotary encoder read over SPI (an AS5045-style 18-bit frame).

Frame, MSB first, in the top 18 bits of a 3-byte transfer:
``D11..D0`` position, then the status bits ``OCF`` (offset compensation finished, 1 when
ready), ``COF`` (CORDIC overflow: position invalid), ``LIN`` (linearity alarm), ``MagINC``,
``MagDEC`` (magnet too close / too far; both set: field out of range), and an even parity bit
over the 17 bits before it. 0..360 deg maps onto 4096 counts; ``zero_counts`` is the reading
calibrated to 0 deg at standing (the KNEE paper calibrates the hip that way).

Faults to inject: ``stuck`` (the frame freezes at its last value), ``parity`` (the parity bit
is wrong), ``magnet`` (MagINC and MagDEC set, position meaningless), ``cordic`` (COF set).

The device side (the frames an encoder sends, with its faults) is the board model's, which C
boards' SPI masters run too (c_board/src/model_spi.c); :class:`AbsoluteEncoder` is its binding.
Reading a frame (:func:`decode_frame`) is firmware's own work.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from bench.errors import BenchError, ConfigError
from firmware_emulators.hal import _model

COUNTS = 4096
FRAME_BITS = 18
FAULTS = ("none", "stuck", "parity", "magnet", "cordic")
_OCF, _COF, _MAG_INC, _MAG_DEC = 16, 8, 2, 1  # status field, bits 5..1 of the frame (LIN: 4)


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
    """The frame of ``counts`` with ``status`` (the device's encoding: the board model's)."""
    return _model.encode_frame(counts & 0xFFF, status & 0x1F)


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
    _last: int = 0x21  # (encode_frame(0): 0 counts, offset compensation finished)

    def set_fault(self, fault: str) -> None:
        if fault not in FAULTS:
            raise ConfigError(f"encoder fault {fault!r}: choose one of {', '.join(FAULTS)}")
        self.fault = fault

    def frame(self, now_ns: int) -> int:
        fault = FAULTS.index(self.fault)
        angle = 0.0 if self.fault == "stuck" else self.angle(now_ns)
        self._last = _model.encoder_next(angle, self.zero_counts, fault, self._last)
        return self._last

    def transfer(self, now_ns: int) -> bytes:
        """The 3 bytes an SPI master clocks in: the 18-bit frame, left-aligned."""
        return (self.frame(now_ns) << (24 - FRAME_BITS)).to_bytes(3, "big")
