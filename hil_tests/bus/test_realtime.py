"""The realtime clock: bus time paced to the wall clock, frame times still from the wire model.

Only statistical bounds on wall-clock behaviour are asserted (p99, never one sample), and those
bounds are loose enough for a loaded 2-core CI machine; the benchmark reports the real figures.
"""

from __future__ import annotations

import itertools
import time

import can
import pytest

from bench.bus.client.participant import Participant
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain, periodic_sender
from hil_tests.reference_wire import INTERMISSION
from hil_tests.reference_wire import reference_frame_bits as frame_bits

LAG_P99_BOUND_US = 50_000  # a loaded CI runner; the idle-machine figure is in performance.md


@pytest.mark.realtime
def test_realtime_run_keeps_pace_and_wire_timing(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(clock="realtime", participants=1, until_ns=1_000_000_000)
    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path),
                 timestamps="bus") as bus:  # exact: Unix time is a float to 0.2 us
        started = time.monotonic()
        sender = ParticipantThread(
            "ticker", kernel.socket_path,
            periodic_sender("test.line", 0x123, 1000 * US, b"\x00\x11\x22\x33"),
        )
        sender.join(60)
        kernel.wait(60)
        wall = time.monotonic() - started
        frames = drain(bus)
    # A timed sender's timers are in bus time, so even paced by the wall clock a frame whose
    # step yielded before its line needed it leaves at its millisecond and ends exactly one
    # frame time later; the bus does not wait for a step that takes longer (a loaded machine):
    # that frame leaves when it reached the kernel, and a step later than a whole period skips
    # the periods it missed, each counted. Its 1001 periods (0 .. 1000 ms) end as frames,
    # skipped periods, or frames still on their way when bus time ends (the line's
    # queued_at_end: the one of the 1 s instant, and a late step's); only the step of the
    # 1 s instant itself may not have run by then.
    ends = [round(msg.timestamp * 1e6) for msg in frames]
    assert all(a < b for a, b in itertools.pairwise(ends))  # in order, one at a time
    skipped = kernel.report()["participant_steps_us"]["ticker"]["skipped_periods"]
    at_end = kernel.report()["lines"]["test.line"]["queued_at_end"]
    assert 1000 <= len(frames) + skipped + at_end <= 1001, (len(frames), skipped, at_end)
    exact = [end % 1000 == frame_bits(msg) for end, msg in zip(ends, frames, strict=True)]
    assert sum(exact) >= 0.9 * len(frames), f"{sum(exact)} of {len(frames)} at wire time"
    report = kernel.report()
    assert report["wall_time_s"] >= 0.99  # never faster than the wall clock
    assert wall < 30
    lag = report["delivery_lag_us"]
    assert lag["frames"] == len(frames)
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


BURST = 30


def burst_gaps(frames: list[can.Message], bit_us: int = 1) -> list[tuple[int, int]]:
    """Each gap between consecutive ends of frame (us), with what the wire needs for the
    second frame to follow the first back to back: its own bits plus the intermission."""
    return [(round((b.timestamp - a.timestamp) * 1e6), (frame_bits(b) + INTERMISSION) * bit_us)
            for a, b in itertools.pairwise(frames)]


@pytest.mark.realtime
def test_a_burst_from_an_untimed_sender_goes_out_back_to_back(
        start_kernel: KernelFactory) -> None:
    """30 frames handed to the kernel in about a millisecond: in real time as in virtual
    time, each starts as the one before ends (no idle bus between queued frames). At 125
    kbit/s a frame lasts 1.1 ms, so the sender stays ahead of the wire even when this machine
    stalls it for a while: a gap would be the kernel's, not the sender's."""
    kernel = start_kernel("test.line:125000", clock="realtime")
    path = str(kernel.socket_path)
    with can.Bus(interface="simcan", channel="test.line", socket=path) as tx, can.Bus(
            interface="simcan", channel="test.line", socket=path, timestamps="bus") as rx:
        for _ in range(3):  # three bursts, a quiet bus between them
            for _frame in range(BURST):
                tx.send(can.Message(arbitration_id=0x100, is_extended_id=False,
                                    data=bytes(8)))
            frames = [rx.recv(5) for _ in range(BURST)]
            assert all(m is not None for m in frames)
            gaps = burst_gaps(frames, bit_us=8)  # type: ignore[arg-type]
            assert all(gap == wire for gap, wire in gaps), gaps
            time.sleep(0.05)


@pytest.mark.realtime
def test_a_burst_from_a_timed_sender_goes_out_back_to_back(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(clock="realtime", participants=1, until_ns=200_000 * US)

    def burst(node) -> None:
        port = node.port("test.line")

        def send_all() -> None:
            for _ in range(BURST):
                port.send(can.Message(arbitration_id=0x100, is_extended_id=False,
                                      data=bytes(8)))

        node.call_every(50_000 * US, send_all, first_ns=10_000 * US)

    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path),
                 timestamps="bus") as rx:
        ParticipantThread("burst", kernel.socket_path, burst).join(60)
        kernel.wait(60)
        frames = drain(rx)
    assert len(frames) == 4 * BURST
    for k in range(4):
        gaps = burst_gaps(frames[k * BURST:(k + 1) * BURST])
        assert all(gap == wire for gap, wire in gaps), gaps


@pytest.mark.realtime
def test_the_report_times_each_participants_steps(start_kernel: KernelFactory) -> None:
    # the report says whose steps are long (wake to yield, wall clock), here a 3 ms
    # computation every 10 ms against a sender that yields at once; neither is late
    kernel = start_kernel(clock="realtime", participants=2, until_ns=300_000 * US)

    def slow(node: Participant) -> None:
        node.call_every(10_000 * US, lambda: time.sleep(0.003))

    threads = [ParticipantThread("slow", kernel.socket_path, slow),
               ParticipantThread("quick", kernel.socket_path,
                                 periodic_sender("test.line", 0x123, 10_000 * US, b"\x01"))]
    for thread in threads:
        thread.join(60)
    kernel.wait(60)
    steps = kernel.report()["participant_steps_us"]
    assert set(steps) == {"slow", "quick"}
    for name in ("slow", "quick"):  # 30 periods, run or (late) skipped
        assert steps[name]["steps"] + steps[name]["skipped_periods"] >= 29, steps[name]
    assert steps["slow"]["p50"] >= 3000  # never shorter than its own sleep
    assert steps["quick"]["p50"] < steps["slow"]["p50"]  # a statistic, not one sample
    assert steps["slow"]["overruns"] <= 3  # 3 ms of its 10 ms: it keeps (nearly) every wake
