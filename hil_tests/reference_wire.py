"""An independent oracle for the tests: the bit length of a CAN 2.0 frame derived bit by bit
from ISO 11898-1 (every field written out, CRC-15 and stuffing computed per bit), sharing no
code with ``bench.bus.wire``. Timing tests take their expected bus times from it, so a broken
stuffing or CRC in the product fails them instead of moving both sides together."""

from __future__ import annotations

import can

INTERMISSION = 3  # bits of bus idle between frames (ISO 11898-1), written out here too


def _bits(value: int, width: int) -> list[int]:
    return [(value >> i) & 1 for i in range(width - 1, -1, -1)]


def reference_frame_bits(msg: can.Message) -> int:
    """ISO 11898-1 frame layout, written out field by field with per-bit CRC and stuffing."""
    rtr = int(msg.is_remote_frame)
    bits = [0]  # SOF
    if msg.is_extended_id:
        bits += _bits(msg.arbitration_id >> 18, 11) + [1, 1]  # base ID, SRR, IDE
        bits += _bits(msg.arbitration_id & 0x3FFFF, 18) + [rtr, 0, 0]  # ext ID, RTR, r1, r0
    else:
        bits += _bits(msg.arbitration_id, 11) + [rtr, 0, 0]  # ID, RTR, IDE, r0
    bits += _bits(msg.dlc, 4)
    if not msg.is_remote_frame:
        for byte in msg.data:
            bits += _bits(byte, 8)
    crc = 0
    for bit in bits:
        nxt = bit ^ ((crc >> 14) & 1)
        crc = (crc << 1) & 0x7FFF
        if nxt:
            crc ^= 0x4599
    bits += _bits(crc, 15)
    stuffed: list[int] = []
    run_value, run_length = None, 0
    for bit in bits:
        stuffed.append(bit)
        if bit == run_value:
            run_length += 1
        else:
            run_value, run_length = bit, 1
        if run_length == 5:
            stuffed.append(1 - bit)
            run_value, run_length = 1 - bit, 1
    return len(stuffed) + 1 + 1 + 1 + 7  # CRC delimiter, ACK slot, ACK delimiter, EOF
