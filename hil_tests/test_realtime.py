"""The realtime clock: bus time paced to the wall clock, frame times still from the wire model.

Only statistical bounds on wall-clock behaviour are asserted (p99, never one sample), and those
bounds are loose enough for a loaded 2-core CI machine; the benchmark reports the real figures.
"""

from __future__ import annotations

import itertools
import time

import can
import pytest

from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain, periodic_sender
from hil_tests.reference_wire import reference_frame_bits as frame_bits

LAG_P99_BOUND_US = 50_000  # a loaded CI runner; the idle-machine figure is in performance.md


@pytest.mark.realtime
def test_realtime_run_keeps_pace_and_wire_timing(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(clock="realtime", participants=1, until_ns=1_000_000_000)
    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)) as bus:
        started = time.monotonic()
        sender = ParticipantThread(
            "ticker", kernel.socket_path,
            periodic_sender("test.line", 0x123, 1000 * US, b"\x00\x11\x22\x33"),
        )
        sender.join(60)
        kernel.wait(60)
        wall = time.monotonic() - started
        frames = drain(bus)
    # A timed sender's timers are in bus time, so even paced by the wall clock each frame
    # leaves at its millisecond and ends exactly one frame time later.
    assert len(frames) == 1000
    for k, msg in enumerate(frames):
        assert round(msg.timestamp * 1e6) == k * 1000 + frame_bits(msg)
    report = kernel.report()
    assert report["wall_time_s"] >= 0.99  # never faster than the wall clock
    assert wall < 30
    lag = report["delivery_lag_us"]
    assert lag["frames"] == 1000
    assert lag["p99"] <= LAG_P99_BOUND_US


@pytest.mark.realtime
def test_untimed_frames_are_stamped_with_wall_paced_bus_time(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(clock="realtime")
    path = str(kernel.socket_path)
    with can.Bus(interface="simcan", channel="test.line", socket=path) as tx, can.Bus(
        interface="simcan", channel="test.line", socket=path
    ) as rx:
        stamps = []
        for i in range(20):
            tx.send(can.Message(arbitration_id=0x10, is_extended_id=False, data=bytes([i])))
            msg = rx.recv(10)
            assert msg is not None
            stamps.append(msg.timestamp)
            time.sleep(0.01)  # the stimulus: wall time passing between two sends
    gaps = sorted(b - a for a, b in itertools.pairwise(stamps))
    median_gap = gaps[len(gaps) // 2]
    assert 0.009 <= median_gap <= 0.1  # bus time moved with the wall clock between sends
