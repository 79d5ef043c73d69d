"""Frame bit counts against an independent, bit-by-bit derivation of the CAN 2.0 frame."""

from __future__ import annotations

import can
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bench.bus.wire import (
    arbitration_key,
    frame_bits,
    frame_bits_unstuffed,
    frame_bits_worst_case,
)
from bench.errors import FrameFormatError
from hil_tests.reference_wire import reference_frame_bits


def test_crc_of_known_frame() -> None:
    # ID 0x000, DLC 0, standard data frame: 19 zero bits -> CRC 0, so the whole stuffed
    # region is 34 zero bits. Each stuff bit is a 1 that the next 0 ends, so every five zeros
    # cost one stuff bit: 34 // 5 = 6.
    msg = can.Message(arbitration_id=0, is_extended_id=False, data=b"")
    assert frame_bits(msg) == 34 + 6 + 10 == reference_frame_bits(msg)


def test_bounds_are_the_textbook_formulas() -> None:
    for n in range(9):
        std = can.Message(arbitration_id=1, is_extended_id=False, data=bytes(n))
        ext = can.Message(arbitration_id=1, is_extended_id=True, data=bytes(n))
        assert frame_bits_unstuffed(std) == 44 + 8 * n  # + 3 intermission = 47 + 8n
        assert frame_bits_unstuffed(ext) == 64 + 8 * n  # + 3 = 67 + 8n
        assert frame_bits_worst_case(std) == 52 + 10 * n  # + 3 = 55 + 10n
        assert frame_bits_worst_case(ext) == 77 + 10 * n  # + 3 = 80 + 10n


def test_remote_frame_has_no_data_field() -> None:
    msg = can.Message(arbitration_id=0x123, is_remote_frame=True, dlc=8, is_extended_id=False)
    assert frame_bits(msg) == reference_frame_bits(msg)
    assert frame_bits_unstuffed(msg) == 44


frames = st.builds(
    lambda extended, ident, data, remote: can.Message(
        arbitration_id=ident & (0x1FFFFFFF if extended else 0x7FF),
        is_extended_id=extended,
        is_remote_frame=remote,
        dlc=len(data),
        data=b"" if remote else data,
    ),
    st.booleans(),
    st.integers(0, 0x1FFFFFFF),
    st.binary(min_size=0, max_size=8),
    st.booleans(),
)


@given(frames)
def test_random_frames_match_reference_and_lie_within_bounds(msg: can.Message) -> None:
    bits = frame_bits(msg)
    assert bits == reference_frame_bits(msg)
    assert frame_bits_unstuffed(msg) <= bits <= frame_bits_worst_case(msg)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"is_fd": True, "data": bytes(12)}, "CAN FD"),
        ({"dlc": 9, "data": bytes(8), "check": False}, "DLC 9"),
        ({"is_error_frame": True}, "error frames"),
        ({"arbitration_id": 0x800, "is_extended_id": False}, "11-bit"),
    ],
)
def test_frames_classic_can_cannot_carry_are_rejected(kwargs: dict, needle: str) -> None:
    with pytest.raises(FrameFormatError, match=needle):
        frame_bits(can.Message(**kwargs))


def test_arbitration_order_matches_the_bit_fields() -> None:
    std = arbitration_key(0x100, False, False)
    std_remote = arbitration_key(0x100, False, True)
    ext_same_base = arbitration_key(0x100 << 18, True, False)
    ext_lower_base = arbitration_key(0x0FF << 18 | 0x3FFFF, True, True)
    assert std < std_remote < ext_same_base
    assert ext_lower_base < std  # a lower base ID wins whatever follows
    assert arbitration_key(0x0FF, False, True) < std
