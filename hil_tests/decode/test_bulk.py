"""The numpy bulk decoder equals cantools on a large random log of every signal kind."""

from __future__ import annotations

import random
from collections import OrderedDict

import can
import pytest
from cantools.database import Database, Message, Signal
from cantools.database.conversion import BaseConversion

from bench.decode.bulk import decode_log


def every_kind() -> Database:
    def conv(scale: float = 1, offset: float = 0, choices: dict[int, str] | None = None,
             is_float: bool = False) -> BaseConversion:
        return BaseConversion.factory(scale=scale, offset=offset, is_float=is_float,
                                      choices=OrderedDict(choices) if choices else None)

    return Database(messages=[
        Message(frame_id=0x100, name="Intel", length=8, signals=[
            Signal("U3", 0, 3), Signal("S13", 3, 13, is_signed=True),
            Signal("Scaled", 16, 16, conversion=conv(0.01, -100)),
            Signal("Mode", 32, 4, conversion=conv(choices={0: "off", 1: "on", 7: "fault"})),
            Signal("Wide", 36, 28, is_signed=True, conversion=conv(0.5, 3)),
        ]),
        Message(frame_id=0x200, name="Motorola", length=8, signals=[
            Signal("A", 7, 12, byte_order="big_endian"),
            Signal("B", 11, 9, byte_order="big_endian", is_signed=True),
            Signal("C", 18, 16, byte_order="big_endian", conversion=conv(0.1, 5)),
            Signal("D", 34, 27, byte_order="big_endian", is_signed=True),
        ]),
        Message(frame_id=0x18FF0010, name="Extended", length=8, is_extended_frame=True, signals=[
            Signal("F32", 0, 32, conversion=conv(is_float=True)),
            Signal("Tail", 32, 32, is_signed=True),
        ]),
        Message(frame_id=0x300, name="Muxed", length=6, signals=[
            Signal("Mux", 0, 4, is_multiplexer=True),
            Signal("Common", 4, 4),
            Signal("OnlyZero", 8, 16, multiplexer_ids=[0], multiplexer_signal="Mux",
                   conversion=conv(0.25)),
            Signal("OnlyOneTwo", 8, 24, is_signed=True, multiplexer_ids=[1, 2],
                   multiplexer_signal="Mux"),
            Signal("Flag", 40, 1, multiplexer_ids=[2], multiplexer_signal="Mux",
                   conversion=conv(choices={0: "no", 1: "yes"})),
        ]),
        Message(frame_id=0x400, name="Short", length=3, signals=[
            Signal("X", 0, 20, is_signed=True), Signal("Y", 20, 4)]),
        # integral scales with offsets: signed and unsigned, and a 64-bit counter whose offset
        # takes it past uint64 (cantools gives Python integers; a wrap gave 4 for 2**64 + 4)
        Message(frame_id=0x500, name="Offsets", length=8, signals=[
            Signal("SInt", 0, 12, is_signed=True, conversion=conv(3, -7)),
            Signal("UInt", 12, 20, conversion=conv(2, 11)),
            Signal("Neg", 32, 32, is_signed=True, conversion=conv(-5, 1000))]),
        Message(frame_id=0x501, name="Counter64", length=8, signals=[
            Signal("Count", 0, 64, conversion=conv(1, 5))]),
    ])


def random_frames(db: Database, count: int, seed: int) -> list[can.Message]:
    rng = random.Random(seed)
    frames = []
    for i in range(count):
        spec = rng.choice(db.messages)
        data = bytearray(rng.randbytes(spec.length))
        if spec.name == "Muxed":
            data[0] = (data[0] & 0xF0) | rng.choice([0, 1, 2, 3])
        if spec.name == "Extended":  # a finite float, as a sensor would send
            data[0:4] = bytearray(__import__("struct").pack("<f", rng.uniform(-1e6, 1e6)))
        frames.append(can.Message(timestamp=i * 1e-4, arbitration_id=spec.frame_id,
                                  is_extended_id=spec.is_extended_frame, data=bytes(data)))
    return frames


def test_bulk_decode_equals_cantools_frame_by_frame() -> None:
    db = every_kind()
    frames = random_frames(db, 20_000, seed=3)
    frames.append(can.Message(arbitration_id=0x7FF, is_extended_id=False, data=b"\x00"))
    decoded, rejected = decode_log(db, frames)
    bad_mux = [m for m in frames if m.arbitration_id == 0x300 and m.data[0] & 0x0F == 3]
    assert bad_mux and sorted(m.timestamp for m in rejected) == sorted(
        m.timestamp for m in [*bad_mux, frames[-1]])
    position = {name: 0 for name in decoded}
    for msg in frames[:-1]:
        if msg in bad_mux:
            continue
        spec = db.get_message_by_frame_id(msg.arbitration_id)
        expected = spec.decode(msg.data)
        bulk = decoded[spec.name]
        i = position[spec.name]
        position[spec.name] += 1
        got = bulk.frame(i)
        assert bulk.timestamps[i] == msg.timestamp
        assert got.keys() == expected.keys(), spec.name
        for key, value in expected.items():
            if isinstance(value, float):
                assert got[key] == pytest.approx(value, rel=1e-12, abs=1e-12), (spec.name, key)
            else:
                assert str(got[key]) == str(value) if not isinstance(value, int) else (
                    got[key] == value), (spec.name, key, got[key], value)
    assert sum(position.values()) == 20_000 - len(bad_mux)
