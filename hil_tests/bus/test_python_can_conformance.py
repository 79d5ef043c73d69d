"""simcan's timestamps, where python-can's back-to-back suite (test_python_can_back2back.py)
does not look: on a realtime kernel they are Unix time by default, as python-can's other
interfaces give, with bus time one subtraction away (``epoch``) or asked for; on a virtual-time
kernel they are bus time by default, exact to the nanosecond."""

from __future__ import annotations

import time
from typing import Any

import can
import pytest

from bench.bus.server.launcher import KernelProcess
from bench.units import NS_PER_S
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import ParticipantThread

TIMEOUT = 0.1  # python-can's
LINE = "b2b"


def simcan(kernel: KernelProcess, **options: object) -> can.BusABC:
    return can.Bus(interface="simcan", channel=LINE, socket=str(kernel.socket_path), **options)


def _whole_nanoseconds(seconds: float) -> bool:
    # t * 1e9 itself need not be integral in floating point: 0.007830602 * 1e9 is
    # 7830601.999999999; a whole number of nanoseconds survives the round trip
    return round(seconds * NS_PER_S) / NS_PER_S == seconds


def test_realtime_timestamps_are_unix_time_and_epoch_gives_bus_time_back(
        start_kernel: KernelFactory) -> None:
    kernel = start_kernel(f"{LINE}:500000", clock="realtime")
    with simcan(kernel) as bus1, simcan(kernel) as bus2:
        started = time.monotonic()
        bus2.send(can.Message())
        message = bus1.recv(TIMEOUT)
        assert message is not None
        assert message.timestamp == pytest.approx(time.time(), abs=TIMEOUT)
        epoch = bus1.epoch  # type: ignore[attr-defined]
        assert epoch is not None and epoch > 1e9
        bus_time = message.timestamp - epoch
        assert 0 < bus_time < time.monotonic() - started + 60


def test_realtime_bus_time_when_asked(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(f"{LINE}:500000", clock="realtime")
    with simcan(kernel, timestamps="bus") as bus1, simcan(kernel) as bus2:
        bus2.send(can.Message())
        message = bus1.recv(TIMEOUT)
        assert message is not None and bus1.epoch == 0.0  # type: ignore[attr-defined]
        assert 0 < message.timestamp < 60 and _whole_nanoseconds(message.timestamp)


def _one_frame_at_zero(kernel: KernelProcess) -> None:
    def setup(node: Any) -> None:
        port = node.port(LINE)
        node.call_at(0, lambda: port.send_frame(0x42, b"\x01"))

    ParticipantThread("sender", kernel.socket_path, setup).join()


def test_virtual_time_timestamps_are_bus_time(start_kernel: KernelFactory) -> None:
    """The frame sent at bus time 0 is stamped with the end of its last bit: a 1-byte frame
    at 500 kbit/s is about 100 us long, a whole number of nanoseconds."""
    kernel = start_kernel(f"{LINE}:500000", participants=1, until_ns=1_000_000)
    with simcan(kernel) as bus:
        _one_frame_at_zero(kernel)
        message = bus.recv(2.0)
        assert message is not None and bus.epoch == 0.0  # type: ignore[attr-defined]
        assert 0 < message.timestamp < 200e-6 and _whole_nanoseconds(message.timestamp)


def test_a_bad_timestamps_option_is_one_clear_error(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(f"{LINE}:500000", clock="realtime")
    with pytest.raises(ValueError, match="timestamps='unix'; give one of bus, absolute"):
        simcan(kernel, timestamps="unix")
    with pytest.raises(ValueError, match="a timed bus lives in bus time"):
        simcan(kernel, timed=True, timestamps="absolute")


def test_absolute_frames_delivered_just_before_the_end_are_kept(
        start_kernel: KernelFactory) -> None:
    """The first frame of an absolute-timestamp bus makes it ask the kernel where bus time 0
    is; if the run's end comes first, the frame is still handed over, stamped from the
    greeting's origin."""
    kernel = start_kernel(f"{LINE}:500000", participants=1, until_ns=1_000_000)
    with simcan(kernel, timestamps="absolute") as bus:
        _one_frame_at_zero(kernel)
        message = bus.recv(2.0)
        assert message is not None and message.arbitration_id == 0x42
        assert message.timestamp == pytest.approx(time.time(), abs=60)
        assert bus.recv(0.2) is None and bus.ended  # type: ignore[attr-defined]


def test_every_frame_of_an_ended_realtime_run_is_read(start_kernel: KernelFactory) -> None:
    """The first frame makes an absolute-timestamp bus ask the kernel where bus time 0 is;
    when the kernel has already gone, the frames it delivered before are all still read."""
    kernel = start_kernel(f"{LINE}:500000", clock="realtime", participants=1,
                          until_ns=200_000_000)

    def setup(node: Any) -> None:
        port = node.port(LINE)
        for k in range(100):
            node.call_at(k * 1_000_000, lambda k=k: port.send_frame(0x100 + k, b"\x01"))

    with simcan(kernel) as bus:
        ParticipantThread("sender", kernel.socket_path, setup).join(60)
        kernel.wait(60)
        frames = []
        while (msg := bus.recv(0.5)) is not None:
            frames.append(msg)
        assert [m.arbitration_id for m in frames] == [0x100 + k for k in range(100)]
        assert bus.ended == "end time reached"  # type: ignore[attr-defined]
        assert frames[0].timestamp == pytest.approx(time.time(), abs=60)
