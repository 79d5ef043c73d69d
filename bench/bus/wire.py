"""The classic CAN wire format: how many bits a frame occupies, and how frames arbitrate.

The bit count is the hot path of the kernel (every frame it starts passes here once) and of a
run's timing report (every frame of its log): it is C (``bench/bus/wire_bits.h``, built by the
package build into ``bench/bus/_wire.c`` and into the kernel's lines: SOF to the end of the data
field, CRC-15, stuffing from SOF to the end of the CRC, the unstuffed tail), one implementation
for one frame here, for many at once in :mod:`bench.bus.wire_bulk`, and for every frame the
kernel starts; ``hil_tests/reference_wire.py`` derives the same counts bit by
bit, independently, for the tests.

Classic CAN only: CAN FD frames, error frames and DLCs above 8 are rejected with
:class:`~bench.errors.FrameFormatError`.
"""

from __future__ import annotations

import can

from bench.bus import _wire
from bench.errors import FrameFormatError

INTERMISSION_BITS = _wire.INTERMISSION_BITS
"""Recessive bits after EOF before the next SOF may start (not counted in :func:`frame_bits`)."""

_MAX_STD_ID = 0x7FF
_MAX_EXT_ID = 0x1FFFFFFF


raw_frame_bits = _wire.frame_bits
"""``raw_frame_bits(can_id, extended, remote, dlc, data)``: :func:`frame_bits` for an already
validated frame given by its fields (the C function itself: the kernel calls it per frame)."""


def validate(msg: can.Message) -> None:
    """Raise :class:`FrameFormatError` unless classic CAN can carry ``msg`` as it is."""
    if msg.is_fd:
        raise FrameFormatError(
            f"CAN FD frame (ID 0x{msg.arbitration_id:X}) on a classic CAN line: "
            "the wire model carries classic CAN 2.0 frames only"
        )
    if msg.is_error_frame:
        raise FrameFormatError("error frames are not sent as frames; inject them as faults")
    if not 0 <= msg.dlc <= 8:
        raise FrameFormatError(
            f"DLC {msg.dlc} (ID 0x{msg.arbitration_id:X}): classic CAN allows 0..8"
        )
    if not msg.is_remote_frame and len(msg.data) != msg.dlc:
        raise FrameFormatError(
            f"DLC {msg.dlc} but {len(msg.data)} data bytes (ID 0x{msg.arbitration_id:X})"
        )
    limit = _MAX_EXT_ID if msg.is_extended_id else _MAX_STD_ID
    if not 0 <= msg.arbitration_id <= limit:
        kind = "29-bit" if msg.is_extended_id else "11-bit"
        raise FrameFormatError(f"ID 0x{msg.arbitration_id:X} does not fit a {kind} identifier")


def frame_bits(msg: can.Message) -> int:
    """Bits ``msg`` occupies on the wire from SOF to the end of EOF, stuff bits included.

    The 3-bit intermission that follows is not counted (see :data:`INTERMISSION_BITS`).
    """
    validate(msg)
    return raw_frame_bits(
        msg.arbitration_id, msg.is_extended_id, msg.is_remote_frame, msg.dlc, bytes(msg.data)
    )


def _wire_data_bytes(msg: can.Message) -> int:
    validate(msg)
    return 0 if msg.is_remote_frame else msg.dlc


def frame_bits_unstuffed(msg: can.Message) -> int:
    """Lower bound of :func:`frame_bits`: the frame with no stuff bits (44+8n or 64+8n)."""
    n = _wire_data_bytes(msg)
    return (64 if msg.is_extended_id else 44) + 8 * n


def frame_bits_worst_case(msg: can.Message) -> int:
    """Upper bound of :func:`frame_bits` (Davis et al. 2007): 52+10n or 77+10n bits.

    With g stuffable control bits (34 or 54) and n data bytes, at most
    floor((g + 8n - 1) / 4) stuff bits fit: the first after five bits, then one every four.
    """
    n = _wire_data_bytes(msg)
    g = 54 if msg.is_extended_id else 34
    return frame_bits_unstuffed(msg) + (g + 8 * n - 1) // 4


arbitration_key = _wire.arbitration_key
"""``arbitration_key(can_id, extended, remote)``: an integer that orders frames as bitwise
arbitration does, the lowest key winning. The arbitration field is laid out MSB-first in 32
bits: base ID, then RTR and IDE=0 for a standard frame, or SRR=1, IDE=1, the 18 extension bits
and RTR for an extended one. So a standard frame beats an extended frame with the same base ID,
and a data frame beats a remote frame with the same ID. (C, as the kernel's lines use it.)"""
