"""The bulk decoder equals cantools for any one integer signal: every length from 1 to 64
bits, either byte order, signed or not, any integral scale and offset (the products that fit
int64, those that need uint64, those beyond both), and every raw value at the edges (0, the
sign boundary, the largest); and a frame with fewer data bytes than its DLC is not decoded,
whatever its DLC."""

from __future__ import annotations

from collections import OrderedDict

import can
import numpy as np
from cantools.database import Database, Message, Signal
from cantools.database.conversion import BaseConversion
from hypothesis import example, given, settings
from hypothesis import strategies as st

from bench.decode.bulk import FrameArrays, decode_log, not_decodable

SCALES = st.one_of(st.integers(-8, 8).filter(bool), st.sampled_from([1 << 40, -(1 << 62)]))
OFFSETS = st.one_of(st.integers(-1000, 1000), st.integers(-(1 << 70), 1 << 70),
                    st.sampled_from([(1 << 63) - 1, 1 << 63, -(1 << 63), 1 << 64]))


def database(bits: int, signed: bool, big_endian: bool, scale: int, offset: int) -> Database:
    start = 7 if big_endian else 0  # the first byte's most (Motorola) or least significant bit
    conversion = BaseConversion.factory(scale=scale, offset=offset, is_float=False,
                                        choices=OrderedDict() or None)
    return Database(messages=[Message(frame_id=0x123, name="M", length=8, signals=[
        Signal("S", start, bits, byte_order="big_endian" if big_endian else "little_endian",
               is_signed=signed, conversion=conversion)])])


def payload(raw: int, bits: int, big_endian: bool) -> bytes:
    """The signal's bit pattern where ``database`` puts it: from bit 0 (Intel), or from the
    first byte's top bit down (Motorola)."""
    if big_endian:
        return (raw << (64 - bits)).to_bytes(8, "big")
    return raw.to_bytes(8, "little")


def edges(bits: int) -> list[int]:
    top = (1 << bits) - 1
    return sorted({0, 1, top, top - 1, top >> 1, (top >> 1) + 1, (1 << (bits - 1)) - 1})


@settings(max_examples=300, deadline=None)
@given(bits=st.integers(1, 64), signed=st.booleans(), big_endian=st.booleans(),
       scale=SCALES, offset=OFFSETS, extra=st.lists(st.integers(0, (1 << 64) - 1), max_size=4))
@example(bits=63, signed=True, big_endian=False, scale=1, offset=0, extra=[])  # 2**63: no int64
@example(bits=63, signed=True, big_endian=True, scale=3, offset=0, extra=[])
@example(bits=64, signed=False, big_endian=False, scale=1, offset=5, extra=[])
@example(bits=64, signed=True, big_endian=False, scale=-1, offset=0, extra=[])
@example(bits=63, signed=False, big_endian=True, scale=2, offset=-(1 << 63), extra=[])
@example(bits=64, signed=False, big_endian=False, scale=1, offset=-(1 << 63), extra=[])
@example(bits=1, signed=True, big_endian=False, scale=3, offset=(1 << 63) - 1, extra=[])
def test_any_integer_signal_decodes_as_cantools_does(bits: int, signed: bool, big_endian: bool,
                                                     scale: int, offset: int,
                                                     extra: list[int]) -> None:
    db = database(bits, signed, big_endian, scale, offset)
    spec = db.get_message_by_name("M")
    raws = edges(bits) + [value % (1 << bits) for value in extra]
    frames = [can.Message(timestamp=k * 1e-3, arbitration_id=0x123, is_extended_id=False,
                          data=payload(raw, bits, big_endian)) for k, raw in enumerate(raws)]
    decoded, rejected = decode_log(db, frames)
    assert not rejected
    got = decoded["M"]
    for k, msg in enumerate(frames):
        expected = spec.decode(msg.data, decode_choices=False)["S"]
        value = got.frame(k)["S"]
        assert int(value) == expected and type(expected) is int, (raws[k], value, expected)


@given(dlc=st.integers(0, 15), length=st.integers(0, 8), error=st.booleans(),
       remote=st.booleans())
def test_a_frame_short_of_its_dlc_or_not_a_data_frame_is_not_decoded(
        dlc: int, length: int, error: bool, remote: bool) -> None:
    import numpy as np

    special = not_decodable(np.array([error]), np.array([remote]), np.array([dlc]),
                            np.array([length]))[0]
    assert bool(special) == (error or remote or length < min(dlc, 8))


def test_frames_become_arrays_of_their_first_eight_bytes_in_order() -> None:
    frames = [can.Message(timestamp=0.5, arbitration_id=0x18FF0010, is_extended_id=True,
                          data=bytes(range(1, 9))),
              can.Message(timestamp=0.25, arbitration_id=0x7FF, is_extended_id=False,
                          data=b"\x09\x0a", dlc=2)]
    arrays = FrameArrays.of(frames)
    assert arrays.keys.tolist() == [(0x18FF0010 << 1) | 1, 0x7FF << 1]
    assert arrays.lengths.tolist() == [8, 2] and arrays.stamps.tolist() == [0.5, 0.25]
    assert arrays.payloads.tolist() == [list(range(1, 9)), [9, 10, 0, 0, 0, 0, 0, 0]]
    assert arrays.special.tolist() == [False, False]
    assert arrays.take(np.array([1])).keys.tolist() == [0x7FF << 1]


def test_a_63_bit_signed_signal_with_a_fractional_scale_decodes_as_cantools_does() -> None:
    """The float path's sign extension: at 63 bits the pattern's weight, 2**63, is no
    int64 (it raised OverflowError)."""
    import pytest

    db = database(63, True, False, 1, 0)
    db.messages[0].signals[0].conversion = BaseConversion.factory(scale=0.5, offset=0.25)
    spec = db.get_message_by_name("M")
    frames = [can.Message(timestamp=k * 1e-3, arbitration_id=0x123, is_extended_id=False,
                          data=payload(raw, 63, False)) for k, raw in enumerate(edges(63))]
    decoded, _ = decode_log(db, frames)
    for k, msg in enumerate(frames):
        expected = spec.decode(msg.data, decode_choices=False)["S"]
        assert decoded["M"].frame(k)["S"] == pytest.approx(expected, rel=1e-15)
