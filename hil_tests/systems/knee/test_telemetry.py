"""The GUI link's frames: round trip, and every kind of corruption resynchronises at the next
frame and is counted, with nothing after it lost."""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from firmware_emulators.firmware.knee import telemetry as T


def sample(seq: int, **changes: float) -> T.Telemetry:
    values = dict(version=T.VERSION, seq=seq % 0x10000, time_ms=10 * seq, hip_left_deg=12.34,
                  hip_right_deg=-5.67, knee_deg=45.5, phase=1, plantar_v=1.234,
                  profile_mm=60.25, reference_mm=61.5, lvdt_mm=59.75, motor_rpm=-1200,
                  pressure_bar=35.5, firing1=0.5, firing2=0.25, firing3=0.0, firing4=1.0,
                  flags=0)
    values.update(changes)
    return T.Telemetry(**values)  # type: ignore[arg-type]


def stream(count: int, first: int = 0) -> list[bytes]:
    return [T.encode(sample(first + k)) for k in range(count)]


def decode_bytewise(data: bytes) -> tuple[list[T.Telemetry], T.StreamDecoder]:
    decoder = T.StreamDecoder()
    out = []
    for byte in data:
        out += decoder.feed(bytes((byte,)))
    return out, decoder


@settings(max_examples=200, deadline=None)
@given(hip=st.floats(-300, 300), knee=st.floats(-300, 300), rpm=st.integers(-32768, 32767),
       stroke=st.floats(0, 655), seq=st.integers(0, 0xFFFF))
def test_round_trip_to_the_field_resolution(hip, knee, rpm, stroke, seq):
    sent = sample(seq, hip_left_deg=hip, knee_deg=knee, motor_rpm=rpm, reference_mm=stroke)
    (got,), decoder = decode_bytewise(T.encode(sent))
    assert decoder.counters()["frames"] == 1
    assert abs(got.hip_left_deg - hip) <= 0.005 + 1e-9
    assert abs(got.knee_deg - knee) <= 0.005 + 1e-9
    assert got.motor_rpm == rpm and got.seq == seq
    assert abs(got.reference_mm - stroke) <= 0.005 + 1e-9


def test_a_frame_is_39_bytes_without_zeros_before_its_delimiter():
    frame = T.encode(sample(7))
    assert len(frame) == T.FRAME_BYTES == 39
    assert frame.index(0) == len(frame) - 1
    assert 100 * T.FRAME_BYTES * 10 / T.BAUD < 0.35  # the link's load at 100 Hz


def test_out_of_range_values_saturate_instead_of_wrapping():
    (got,), _ = decode_bytewise(T.encode(sample(1, hip_left_deg=1e6, motor_rpm=-1e9)))
    assert got.hip_left_deg == 327.67 and got.motor_rpm == -32768


def test_a_reader_that_starts_mid_frame_resyncs_once():
    frames = stream(5)
    got, decoder = decode_bytewise(b"".join(frames)[17:])
    assert [s.seq for s in got] == [1, 2, 3, 4]
    assert decoder.counters()["resyncs"] == 1 and decoder.counters()["gaps"] == 0


def test_every_corruption_kind_is_counted_and_nothing_after_it_is_lost():
    frames = stream(10)
    rng = random.Random(3)
    flipped = bytearray(frames[2])
    flipped[10] ^= 0x10  # one bit on the wire
    cases = {
        "flipped bit": frames[:2] + [bytes(flipped)] + frames[3:],
        "truncated": frames[:2] + [frames[2][:20]] + frames[3:],  # the rest never sent
        "garbage between": frames[:2] + [rng.randbytes(50)] + frames[2:],
        "garbage with delimiters": frames[:2] + [b"\x00\x05\x00" + rng.randbytes(20) + b"\x00"]
                                   + frames[2:],
        "long garbage": frames[:2] + [bytes(rng.randrange(1, 256) for _ in range(300))]
                        + frames[2:],
    }
    for kind, parts in cases.items():
        got, decoder = decode_bytewise(b"".join(parts))
        counters = decoder.counters()
        assert counters["crc_errors"] + counters["resyncs"] >= 1, kind
        seqs = [s.seq for s in got]
        assert seqs[-7:] == list(range(3, 10)), kind  # everything after the damage arrives
        lost = 10 - len(seqs)
        assert counters["gaps"] == lost, kind


def test_a_dropped_frame_is_a_gap_and_wrapping_is_not():
    frames = stream(4, first=0xFFFE)  # seq 65534, 65535, 0, 1
    got, decoder = decode_bytewise(b"".join(frames[:1] + frames[2:]))
    assert [s.seq for s in got] == [0xFFFE, 0, 1]
    assert decoder.counters()["gaps"] == 1


def test_a_repeated_frame_is_out_of_order_not_a_huge_gap():
    frames = stream(3)
    _, decoder = decode_bytewise(frames[0] + frames[1] + frames[1] + frames[2])
    assert decoder.counters()["gaps"] == 0 and decoder.counters()["out_of_order"] == 1
