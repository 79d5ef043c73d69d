"""The array checker against the frame-by-frame rules it replaced: random streams of good and
damaged frames give the same counts and the same examples as a reference that checks one
frame at a time with cantools, however the stream is cut into batches."""

from __future__ import annotations

import itertools
from collections import Counter, defaultdict
from typing import Any

import can
import hypothesis.strategies as st
from cantools.database import Database, Message, Signal
from cantools.database.errors import DecodeError
from hypothesis import given, settings

from bench.contract.e2e import ALIVE, protect, valid_checksum
from bench.decode.line_frames import LineFrames
from bench.host.checker import EXAMPLES, FrameChecker

DB = Database(messages=[
    Message(frame_id=0x120, name="Status", length=4, cycle_time=10, senders=["m"], signals=[
        Signal("Speed", start=0, length=8, minimum=0, maximum=100),
        Signal("AliveCounter", start=8, length=4),
        Signal("Level", start=12, length=4, minimum=2, maximum=12),
        Signal("Checksum", start=24, length=8)]),
    Message(frame_id=0x200, name="Plain", length=2, cycle_time=0, senders=["m"], signals=[
        Signal("Value", start=0, length=16, is_signed=True, minimum=-100, maximum=100)]),
    Message(frame_id=0x250, name="Muxed", length=2, cycle_time=20, senders=["m"], signals=[
        Signal("Mux", start=0, length=8, is_multiplexer=True),
        Signal("A", start=8, length=8, multiplexer_ids=[1], multiplexer_signal="Mux",
               maximum=50),
        Signal("B", start=8, length=8, multiplexer_ids=[2], multiplexer_signal="Mux",
               minimum=10)]),
], strict=False)
STATUS = DB.messages[0]


def reference(frames: list[can.Message]) -> tuple[dict[str, Counter[str]], list[tuple]]:
    """The checks one frame at a time, in bus order (the checker as it was)."""
    counts: dict[str, Counter[str]] = defaultdict(Counter)
    examples: list[tuple] = []
    last_time: dict[int, float] = {}
    last_counter: dict[int, int] = {}
    by_id = {m.frame_id: m for m in DB.messages}

    def violation(kind: str, name: str, msg: can.Message, detail: str) -> None:
        counts[name][kind] += 1
        if counts[name][kind] <= EXAMPLES:
            examples.append((kind, name, msg.timestamp, bytes(msg.data), detail))

    for msg in frames:
        spec = by_id.get(msg.arbitration_id)
        if spec is None:
            violation("unknown", f"0x{msg.arbitration_id:X}", msg, "not in the DBC")
            continue
        last = last_time.get(spec.frame_id)
        last_time[spec.frame_id] = msg.timestamp
        if last is not None and spec.cycle_time:
            period, gap = spec.cycle_time / 1000, msg.timestamp - last
            if abs(gap - period) > 0.2 * period:
                violation("period", spec.name, msg, f"{gap * 1000:.3f} ms since the last, "
                                                    f"cycle time {spec.cycle_time} ms")
        data = bytes(msg.data)
        if len(data) != spec.length:
            violation("dlc", spec.name, msg, f"DLC {len(data)}, DBC says {spec.length}")
            continue
        try:
            values: dict[str, Any] = spec.decode(data, decode_choices=False, scaling=True,
                                                 allow_truncated=False, allow_excess=False)
        except (DecodeError, ValueError) as exc:
            violation("decode", spec.name, msg, str(exc))
            continue
        for signal in spec.signals:
            value, low, high = values.get(signal.name), signal.minimum, signal.maximum
            if value is not None and ((low is not None and value < low)
                                      or (high is not None and value > high)):
                violation("range", spec.name, msg, f"{signal.name} = {value} outside "
                                                   f"{low}..{high}")
        if ALIVE in values:
            counter, previous = int(values[ALIVE]), last_counter.get(spec.frame_id)
            if previous is not None and counter != (previous + 1) % 16:
                violation("counter", spec.name, msg, f"alive counter {previous} -> {counter}")
            last_counter[spec.frame_id] = counter
        if not valid_checksum(spec, data):
            violation("crc", spec.name, msg, "checksum does not match")
    return counts, examples


@st.composite
def streams(draw: st.DrawFn) -> list[can.Message]:
    frames, t, counter = [], 0.0, 0
    for _ in range(draw(st.integers(0, 60))):
        t += draw(st.sampled_from([0.010, 0.010, 0.010, 0.004, 0.015, 0.0]))
        kind = draw(st.sampled_from(["status", "status", "plain", "muxed", "unknown"]))
        if kind == "muxed":  # Mux 3 selects no signal: cantools will not decode it
            data = bytes([draw(st.integers(1, 3)), draw(st.integers(0, 255))])
            frames.append(can.Message(timestamp=t, arbitration_id=0x250, is_extended_id=False,
                                      data=data))
            continue
        if kind == "unknown":
            data = draw(st.binary(max_size=8))
            frames.append(can.Message(timestamp=t, arbitration_id=0x300, is_extended_id=False,
                                      data=data))
            continue
        if kind == "plain":
            data = draw(st.binary(min_size=1, max_size=3))
            frames.append(can.Message(timestamp=t, arbitration_id=0x200, is_extended_id=False,
                                      data=data))
            continue
        counter += draw(st.sampled_from([1, 1, 1, 2, 0]))
        data = bytearray(protect(STATUS, {"Speed": draw(st.integers(0, 100)),
                                          "Level": draw(st.integers(2, 12))}, counter))
        damage = draw(st.sampled_from(["none", "none", "byte", "short", "long"]))
        if damage == "byte":
            data[draw(st.integers(0, 3))] = draw(st.integers(0, 255))
        elif damage == "short":
            data = data[:draw(st.integers(0, 3))]
        elif damage == "long":
            data += b"\x00"
        frames.append(can.Message(timestamp=t, arbitration_id=0x120, is_extended_id=False,
                                  data=bytes(data)))
    return frames


@settings(max_examples=200, deadline=None)
@given(frames=streams(), cuts=st.lists(st.integers(0, 60), max_size=4))
def test_batches_check_as_frame_by_frame(frames: list[can.Message], cuts: list[int]) -> None:
    checker = FrameChecker(DB)
    bounds = [0, *sorted(min(c, len(frames)) for c in cuts), len(frames)]
    for start, end in itertools.pairwise(bounds):
        checker.check(LineFrames.of_messages(frames[start:end]))
    counts, examples = reference(frames)
    report = checker.report
    assert report.frames == len(frames)
    assert {name: dict(c) for name, c in report.counts.items() if c} == {
        name: dict(c) for name, c in counts.items() if c}
    assert [(v.kind, v.message, v.timestamp, v.data, v.detail) for v in report.examples] == \
        examples
