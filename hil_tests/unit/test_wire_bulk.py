"""The bulk bit count equals the per-frame one, for random frames of every length."""

from __future__ import annotations

import can
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.bus.wire import frame_bits
from bench.bus.wire_bulk import columns_bits, frame_bits_bulk
from bench.decode.line_frames import LineFrames


@settings(max_examples=60, deadline=None)
@given(st.booleans(), st.integers(0, 8), st.integers(0, 2**29 - 1),
       st.lists(st.binary(min_size=8, max_size=8), min_size=1, max_size=20))
def test_bulk_equals_frame_bits(extended: bool, dlc: int, raw_id: int,
                                payloads: list[bytes]) -> None:
    can_id = raw_id if extended else raw_id & 0x7FF
    rows = np.frombuffer(b"".join(payloads), dtype=np.uint8).reshape(-1, 8)
    expected = [frame_bits(can.Message(arbitration_id=can_id, is_extended_id=extended,
                                       data=p[:dlc])) for p in payloads]
    assert frame_bits_bulk(can_id, extended, dlc, rows).tolist() == expected


def test_stuffing_worst_cases() -> None:
    for fill in (0x00, 0xFF, 0x0F, 0xAA):
        rows = np.full((3, 8), fill, dtype=np.uint8)
        for can_id, extended in ((0x000, False), (0x7FF, False), (0x1FFFFFFF, True)):
            msg = can.Message(arbitration_id=can_id, is_extended_id=extended,
                              data=bytes([fill] * 8))
            assert frame_bits_bulk(can_id, extended, 8, rows).tolist() == [frame_bits(msg)] * 3


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.booleans(), st.booleans(), st.integers(0, 8),
                          st.integers(0, 2**29 - 1), st.binary(min_size=8, max_size=8)),
                max_size=40))
def test_the_bits_of_many_messages_are_the_sum_of_each(frames: list[tuple[bool, bool, int, int,
                                                                          bytes]]) -> None:
    messages = [can.Message(arbitration_id=raw if extended else raw & 0x7FF,
                            is_extended_id=extended, is_remote_frame=remote, dlc=dlc,
                            data=None if remote else data[:dlc])
                for extended, remote, dlc, raw, data in frames]
    f = LineFrames.of_messages(messages)
    assert columns_bits(f.can_ids, f.extended, f.remote, f.dlc, f.lengths, f.payloads) == sum(
        frame_bits(m) for m in messages)
