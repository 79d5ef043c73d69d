"""End-to-end protection of cyclic frames: a 4-bit alive counter and a CRC-8 checksum.

Convention (``docs/dbc-conventions.md``): a protected message has a signal ``AliveCounter``
(4 bits, +1 modulo 16 per frame) and a signal ``Checksum`` that fills one whole byte. The
checksum is CRC-8/SAE-J1850 (polynomial 0x1D, initial value 0xFF, final XOR 0xFF, not
reflected) over the low byte of the arbitration ID followed by every payload byte except the
checksum byte, so a frame replayed on another ID fails the check.
"""

from __future__ import annotations

from functools import cache
from typing import Any

from bench.contract._e2e import crc8_sae_j1850, crc8_table, frame_checksum
from bench.contract.codec import codec
from bench.errors import ConfigError

__all__ = ["ALIVE", "CHECKSUM", "CRC8_TABLE", "checksum_byte", "counter_bits", "crc8_sae_j1850",
           "frame_checksum", "protect", "valid_checksum"]

ALIVE = "AliveCounter"
CHECKSUM = "Checksum"
# the CRC table (its one implementation, shared with the board model: e2e_crc.h); the checker
# runs it over columns of frames with numpy
CRC8_TABLE = list(crc8_table())


def checksum_byte(message: Any) -> int | None:
    """Index of the payload byte holding ``Checksum`` (None if the message has none)."""
    for signal in message.signals:
        if signal.name == CHECKSUM:
            if signal.length != 8 or (signal.byte_order == "little_endian" and signal.start % 8):
                raise ConfigError(f"{message.name}: Checksum must fill one whole byte")
            return int(signal.start // 8)
    return None


@cache  # cantools messages hash by identity; firmware protects and checks frames every cycle
def _layout(message: Any) -> tuple[bool, int | None]:
    """(has an alive counter, checksum byte) of ``message``."""
    return any(s.name == ALIVE for s in message.signals), checksum_byte(message)


def counter_bits(message: Any) -> tuple[int, ...]:
    """The payload bits (byte * 8 + bit) of ``message``'s AliveCounter, least significant
    first (empty: it has none), for either byte order, as cantools lays the signal out."""
    for signal in message.signals:
        if signal.name != ALIVE:
            continue
        if signal.byte_order == "little_endian":
            return tuple(signal.start + i for i in range(signal.length))
        bits, position = [], signal.start  # Motorola: from the MSB, down the byte's bits
        for _ in range(signal.length):
            bits.append(position)
            position = position + 15 if position % 8 == 0 else position - 1
        return tuple(reversed(bits))
    return ()


def protect(message: Any, signals: dict[str, float], counter: int) -> bytes:
    """Encode ``signals`` with the alive counter set and the checksum computed (cantools'
    strict encoding, through the message's codec: bench/contract/codec.py)."""
    values = dict(signals)
    alive, index = _layout(message)
    if alive:
        values[ALIVE] = counter % 16
    if index is None:
        return codec(message).encode(values)
    values[CHECKSUM] = 0
    payload = bytearray(codec(message).encode(values))
    payload[index] = frame_checksum(message.frame_id, bytes(payload), index)
    return bytes(payload)


def valid_checksum(message: Any, payload: bytes) -> bool:
    index = _layout(message)[1]
    if index is None:
        return True
    return len(payload) > index and payload[index] == frame_checksum(
        message.frame_id, payload, index)
