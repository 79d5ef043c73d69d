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

from bench.errors import ConfigError

ALIVE = "AliveCounter"
CHECKSUM = "Checksum"
_POLY = 0x1D


def _table() -> list[int]:
    table = []
    for byte in range(256):
        crc = byte
        for _ in range(8):
            crc = ((crc << 1) ^ _POLY) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        table.append(crc)
    return table


CRC8_TABLE = _table()


def crc8_sae_j1850(data: bytes) -> int:
    crc = 0xFF
    for byte in data:
        crc = CRC8_TABLE[crc ^ byte]
    return crc ^ 0xFF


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


def frame_checksum(can_id: int, payload: bytes, index: int) -> int:
    covered = bytes([can_id & 0xFF]) + payload[:index] + payload[index + 1 :]
    return crc8_sae_j1850(covered)


def protect(message: Any, signals: dict[str, float], counter: int) -> bytes:
    """Encode ``signals`` with the alive counter set and the checksum computed."""
    values = dict(signals)
    alive, index = _layout(message)
    if alive:
        values[ALIVE] = counter % 16
    if index is None:
        return bytes(message.encode(values, strict=True))
    values[CHECKSUM] = 0
    payload = bytearray(message.encode(values, strict=True))
    payload[index] = frame_checksum(message.frame_id, bytes(payload), index)
    return bytes(payload)


def valid_checksum(message: Any, payload: bytes) -> bool:
    index = _layout(message)[1]
    if index is None:
        return True
    return len(payload) > index and payload[index] == frame_checksum(
        message.frame_id, payload, index)
