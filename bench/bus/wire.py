"""The classic CAN wire format: how many bits a frame occupies, and how frames arbitrate.

This is the hot path of the kernel (every frame passes here once), so the stuffing and CRC
are table-driven over whole bytes instead of looping over bits in Python:

* CRC-15 (polynomial 0x4599, initial value 0) is computed byte-wise over the unstuffed bits
  from SOF to the end of the data field. Zero bits in front of a CRC with initial value 0 leave
  it unchanged, so the stream is padded with leading zeros to a whole number of bytes.
* Stuffing is a finite-state machine whose state is (last bit, length of the current run,
  1..4); a table maps (state, next byte) to (new state, stuff bits inserted). A stuff bit is the
  complement of the run it ends and starts a new run, so runs chain across stuff bits.

Classic CAN only: CAN FD frames, error frames and DLCs above 8 are rejected with
:class:`~bench.errors.FrameFormatError`.
"""

from __future__ import annotations

import can

from bench.errors import FrameFormatError

INTERMISSION_BITS = 3
"""Recessive bits after EOF before the next SOF may start (not counted in :func:`frame_bits`)."""

_TAIL_BITS = 10  # CRC delimiter, ACK slot, ACK delimiter, 7-bit EOF: never stuffed
_CRC_POLY = 0x4599
_CRC_MASK = 0x7FFF
_MAX_STD_ID = 0x7FF
_MAX_EXT_ID = 0x1FFFFFFF


def _crc15_table() -> list[int]:
    table = []
    for byte in range(256):
        crc = byte << 7
        for _ in range(8):
            crc = (crc << 1) ^ _CRC_POLY if crc & 0x4000 else crc << 1
        table.append(crc & _CRC_MASK)
    return table


# Stuffing state: index = last_bit * 4 + (run_length - 1), run_length in 1..4.
_STATES = 8


def _stuff_table(width: int) -> list[int]:
    """Entry [state << width | chunk] = new_state << 4 | stuff bits inserted for the chunk."""
    table = []
    for state in range(_STATES):
        for chunk in range(1 << width):
            last, run, stuffed = state >> 2, (state & 3) + 1, 0
            for i in range(width - 1, -1, -1):
                bit = (chunk >> i) & 1
                if bit == last:
                    run += 1
                else:
                    last, run = bit, 1
                if run == 5:  # insert the complement; it starts a new run of its own value
                    stuffed += 1
                    last, run = 1 - last, 1
            table.append(((last << 2) | (run - 1)) << 4 | stuffed)
    return table


_CRC_TABLE = _crc15_table()
_STUFF_TABLES = [_stuff_table(w) for w in range(9)]
_STUFF8 = _STUFF_TABLES[8]
_INITIAL_STATE = (1 << 2) | 0  # "a run of one 1": the SOF (a 0) then starts a fresh run


def crc15(value: int, nbits: int) -> int:
    """CAN CRC-15 of the ``nbits``-bit big-endian bit string ``value``."""
    crc = 0
    table = _CRC_TABLE
    for byte in value.to_bytes((nbits + 7) // 8, "big"):
        crc = ((crc << 8) & _CRC_MASK) ^ table[((crc >> 7) ^ byte) & 0xFF]
    return crc


def stuff_bit_count(value: int, nbits: int) -> int:
    """Stuff bits the transmitter inserts into the ``nbits``-bit stream ``value`` (MSB first)."""
    rest = nbits & 7
    state = _INITIAL_STATE
    stuffed = 0
    table = _STUFF8
    for byte in (value >> rest).to_bytes(nbits >> 3, "big"):
        entry = table[(state << 8) | byte]
        state = entry >> 4
        stuffed += entry & 15
    if rest:
        stuffed += _STUFF_TABLES[rest][(state << rest) | (value & ((1 << rest) - 1))] & 15
    return stuffed


def unstuffed_bits(
    can_id: int, extended: bool, remote: bool, dlc: int, data: bytes
) -> tuple[int, int]:
    """The bits from SOF to the end of the data field, as (value, length); SOF is the top 0."""
    if extended:
        value = ((((can_id >> 18) << 2) | 3) << 18) | (can_id & 0x3FFFF)  # base, SRR, IDE, ext
        value = (((value << 1) | remote) << 2 << 4) | dlc  # RTR, r1, r0, DLC
        nbits = 39
    else:
        value = (((can_id << 1) | remote) << 2 << 4) | dlc  # ID, RTR, IDE, r0, DLC
        nbits = 19
    if not remote and dlc:
        value = (value << (8 * dlc)) | int.from_bytes(data[:dlc], "big")
        nbits += 8 * dlc
    return value, nbits


def raw_frame_bits(can_id: int, extended: bool, remote: bool, dlc: int, data: bytes) -> int:
    """:func:`frame_bits` for an already validated frame given by its fields."""
    value, nbits = unstuffed_bits(can_id, extended, remote, dlc, data)
    stream = (value << 15) | crc15(value, nbits)
    nbits += 15
    return nbits + stuff_bit_count(stream, nbits) + _TAIL_BITS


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


def arbitration_key(can_id: int, extended: bool, remote: bool) -> int:
    """An integer that orders frames as bitwise arbitration does: the lowest key wins.

    The arbitration field is laid out MSB-first in 32 bits: base ID, then RTR and IDE=0 for a
    standard frame, or SRR=1, IDE=1, the 18 extension bits and RTR for an extended one. So a
    standard frame beats an extended frame with the same base ID, and a data frame beats a
    remote frame with the same ID.
    """
    if extended:
        return ((can_id >> 18) << 21) | (3 << 19) | ((can_id & 0x3FFFF) << 1) | remote
    return (can_id << 21) | (remote << 20)
