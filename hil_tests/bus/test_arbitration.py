"""Arbitration and wire timing, checked against a contention timeline computed by hand."""

from __future__ import annotations

import can

from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain, periodic_sender
from hil_tests.reference_wire import reference_frame_bits as frame_bits

BIT_US = 8  # 125 kbit/s

# Three periodic messages, all released at t = 0, each from its own node:
#   A = 0x100 every 2.5 ms, B = 0x200 every 3.5 ms, C = 0x300 every 3.5 ms, 8 data bytes.
# Their payloads give A 111, B 112, C 111 bits on the wire (stuff bits included), i.e.
# 888, 896 and 888 us, and each frame is followed by a 3-bit (24 us) intermission.
PAYLOADS = {0x100: bytes([0x11] * 8), 0x200: bytes([0x22] * 8), 0x300: bytes([0x33] * 8)}
PERIODS_US = {0x100: 2500, 0x200: 3500, 0x300: 3500}

# By hand: the lowest ID pending when the line goes idle wins.
#   t=0     A, B, C pending: A 0-888, idle at 912; B beats C: 912-1808; C 1832-2720
#   A#2 released at 2500 while C is on the wire: starts at 2744, ends 3632
#   B#2, C#2 released at 3500 during A#2: B 3656-4552, then C 4576-5464
#   A#3 released at 5000 during C#2: 5488-6376; the line is then idle until 7000
#   B#3, C#3 released at 7000: B wins, 7000-7896; A#4 (7500) beats C#3: 7920-8808
#   C#3 finally 8832-9720, after waiting 1832 us.
EXPECTED_US = [
    (0x100, 0, 888), (0x200, 912, 1808), (0x300, 1832, 2720),
    (0x100, 2744, 3632), (0x200, 3656, 4552), (0x300, 4576, 5464),
    (0x100, 5488, 6376), (0x200, 7000, 7896), (0x100, 7920, 8808),
    (0x300, 8832, 9720),
]


def test_bit_counts_used_by_the_hand_computation() -> None:
    bits = {
        i: frame_bits(can.Message(arbitration_id=i, is_extended_id=False, data=d))
        for i, d in PAYLOADS.items()
    }
    assert bits == {0x100: 111, 0x200: 112, 0x300: 111}


def test_contention_timeline_matches_hand_computation(start_kernel: KernelFactory) -> None:
    kernel = start_kernel("arb:125000", participants=3, until_ns=10_000 * US)
    with can.Bus(interface="simcan", channel="arb", socket=str(kernel.socket_path)) as bus:
        senders = [
            ParticipantThread(
                f"node-{can_id:x}", kernel.socket_path,
                periodic_sender("arb", can_id, PERIODS_US[can_id] * US, data),
            )
            for can_id, data in PAYLOADS.items()
        ]
        for sender in senders:
            assert sender.join() == "end time reached"
        kernel.wait(30)
        frames = drain(bus)
    observed = [
        (
            m.arbitration_id,
            round(m.timestamp * 1e6) - frame_bits(m) * BIT_US,  # start = end - duration
            round(m.timestamp * 1e6),
        )
        for m in frames
    ]
    assert observed == EXPECTED_US
    report = kernel.report()["lines"]["arb"]
    assert report["max_queue_delay_us"] == {"0x100": 488.0, "0x200": 912.0, "0x300": 1832.0}
