"""Payload checks against answers worked out by hand, not by the code under test: a full-frame
CRC-8, a checksum byte in the middle of a frame, and the encoder's SPI frames."""

from __future__ import annotations

import pytest
from cantools.database import Message, Signal

from bench.contract.e2e import frame_checksum, protect, valid_checksum
from firmware_emulators.hal.encoder import AbsoluteEncoder, EncoderFault, decode_frame, encode_frame


def test_a_full_frame_checksum() -> None:
    # CRC-8/SAE-J1850 over 0x20 (the ID's low byte) 11 22 33 44 55 66 77, worked bitwise
    payload = bytes([0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x00])
    assert frame_checksum(0x120, payload, 7) == 0x1C


def test_a_checksum_in_the_middle_of_a_frame() -> None:
    message = Message(frame_id=0x305, name="Mid", length=4, signals=[
        Signal("Value", start=0, length=8), Signal("Checksum", start=8, length=8),
        Signal("Other", start=16, length=8), Signal("AliveCounter", start=24, length=4)])
    payload = protect(message, {"Value": 0xA5, "Other": 0x3C}, counter=15)
    # byte 1 = CRC-8 over 05 A5 3C 0F (ID low byte, then every byte but byte 1) = 0xFE
    assert payload == bytes([0xA5, 0xFE, 0x3C, 0x0F])
    assert valid_checksum(message, payload)
    assert not valid_checksum(message, bytes([0xA5, 0xFE, 0x3D, 0x0F]))  # byte 2 is covered


@pytest.mark.parametrize(("counts", "frame"), [
    (0, 0x00021),  # position 0, OCF; 1 one -> parity 1
    (2048, 0x20020),  # 180 deg: D11 and OCF -> parity 0
    (4095, 0x3FFE1),  # all 12 position bits and OCF: 13 ones -> parity 1
])
def test_encoder_frames_worked_by_hand(counts: int, frame: int) -> None:
    assert encode_frame(counts) == frame
    assert decode_frame(frame) == counts


def test_the_encoders_spi_transfer_puts_the_frame_in_the_top_18_bits() -> None:
    # 90 deg = 1024 counts = frame 0x10020, shifted left by 6 into three bytes: 40 08 00
    assert AbsoluteEncoder(lambda t: 90.0).transfer(0) == bytes([0x40, 0x08, 0x00])
    with pytest.raises(EncoderFault, match="parity"):
        decode_frame(0x10021)  # the same frame with its parity bit flipped
