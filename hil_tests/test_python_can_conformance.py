"""simcan against python-can's own back-to-back test case.

python-can checks every interface with ``test/back2back_test.py`` of its source distribution:
two buses on one channel, each test sending on one and receiving on the other. The same cases
are written here for two simcan buses on one line of a realtime kernel (the bench's own test,
not a copy: the asserted behaviour is python-can's, named after its test methods), so that a
python-can tool that works on ``virtual`` or ``socketcan`` works on a bench line. Where simcan
differs it is by design and tested as such: CAN FD is refused with one clear error (the
bench's controllers are classic CAN), and timestamps are bus time unless
``timestamps="absolute"`` is asked for (python-can's ``test_timestamp_is_absolute``).
"""

from __future__ import annotations

import random
import threading
import time
from collections.abc import Iterator
from multiprocessing.dummy import Pool as ThreadPool
from typing import Any

import can
import pytest

from bench.bus.launcher import KernelProcess
from bench.bus.line import NS_PER_S
from hil_tests.conftest import KernelFactory

TIMEOUT = 0.1  # python-can's
LINE = "b2b"


@pytest.fixture
def kernel(start_kernel: KernelFactory) -> KernelProcess:
    return start_kernel(f"{LINE}:500000", clock="realtime")


def simcan(kernel: KernelProcess, bus_class: type[can.BusABC] = can.Bus,
           **options: object) -> can.BusABC:
    return bus_class(interface="simcan", channel=LINE, socket=str(kernel.socket_path),
                     **options)


@pytest.fixture
def buses(kernel: KernelProcess) -> Iterator[tuple[can.BusABC, can.BusABC]]:
    bus1, bus2 = simcan(kernel), simcan(kernel)
    yield bus1, bus2
    bus1.shutdown()
    bus2.shutdown()


def check_received(received: can.Message | None, sent: can.Message) -> None:
    assert received is not None, "no message was received"
    assert received.arbitration_id == sent.arbitration_id
    assert received.is_extended_id == sent.is_extended_id
    assert received.is_remote_frame == sent.is_remote_frame
    assert received.is_error_frame == sent.is_error_frame
    assert received.is_fd == sent.is_fd
    assert received.bitrate_switch == sent.bitrate_switch
    assert received.dlc == sent.dlc
    if not sent.is_remote_frame:
        assert list(received.data) == list(sent.data)


def send_and_receive(bus1: can.BusABC, bus2: can.BusABC, msg: can.Message) -> None:
    bus1.send(msg)
    check_received(bus2.recv(TIMEOUT), msg)
    assert bus1.recv(0) is None  # a bus does not receive its own frames unless asked
    msg.arbitration_id += 1
    bus2.send(msg)
    check_received(bus1.recv(TIMEOUT), msg)


def test_no_message(buses: tuple[can.BusABC, can.BusABC]) -> None:
    assert buses[0].recv(0.1) is None


def test_multiple_shutdown(buses: tuple[can.BusABC, can.BusABC]) -> None:
    buses[0].shutdown()  # the fixture shuts it down again


def test_timestamp(buses: tuple[can.BusABC, can.BusABC]) -> None:
    bus1, bus2 = buses
    bus2.send(can.Message())
    first = bus1.recv(TIMEOUT)
    time.sleep(1.0)
    bus2.send(can.Message())
    second = bus1.recv(TIMEOUT)
    assert first is not None and second is not None
    assert 0.75 <= second.timestamp - first.timestamp <= 1.25


@pytest.mark.parametrize("msg", [
    can.Message(is_extended_id=False, arbitration_id=0x100, data=[1, 2, 3, 4, 5, 6, 7, 8]),
    can.Message(is_extended_id=True, arbitration_id=0x123456,
                data=[10, 11, 12, 13, 14, 15, 16, 17]),
    can.Message(is_extended_id=False, arbitration_id=0x200, is_remote_frame=True, dlc=4),
    can.Message(is_extended_id=False, arbitration_id=0x300, data=[4, 5, 6]),
], ids=["standard_message", "extended_message", "remote_message", "dlc_less_than_eight"])
def test_send_and_receive(buses: tuple[can.BusABC, can.BusABC], msg: can.Message) -> None:
    send_and_receive(*buses, msg)


def test_message_is_rx(buses: tuple[can.BusABC, can.BusABC], kernel: KernelProcess) -> None:
    """python-can skips these two; simcan answers them: a received frame is ``is_rx``, and so
    is the transmit confirmation of a bus that receives its own frames (``is_rx`` False)."""
    bus1, bus2 = buses
    bus1.send(can.Message(arbitration_id=0x300, is_extended_id=False, data=[2, 1, 3],
                          is_rx=False))
    received = bus2.recv(TIMEOUT)
    assert received is not None and received.is_rx
    with simcan(kernel, receive_own_messages=True) as bus3:
        bus3.send(can.Message(arbitration_id=0x301, is_extended_id=False, data=[2, 1, 3]))
        own = bus3.recv(TIMEOUT)
        assert own is not None and own.arbitration_id == 0x301 and not own.is_rx


def test_unique_message_instances(buses: tuple[can.BusABC, can.BusABC],
                                  kernel: KernelProcess) -> None:
    bus1, bus2 = buses
    with simcan(kernel, receive_own_messages=True) as bus3:
        bus3.send(can.Message(is_extended_id=False, arbitration_id=0x300, data=[2, 1, 3]))
        on_bus1, on_bus2, on_bus3 = bus1.recv(TIMEOUT), bus2.recv(TIMEOUT), bus3.recv(TIMEOUT)
        assert on_bus1 is not None and on_bus2 is not None and on_bus3 is not None
        check_received(on_bus1, on_bus2)
        check_received(on_bus2, on_bus3)
        on_bus1.data[0] = 4
        assert on_bus1.data != on_bus2.data and on_bus2.data == on_bus3.data


@pytest.mark.parametrize("brs", [False, True], ids=["fd_message", "fd_message_with_brs"])
def test_fd_message(buses: tuple[can.BusABC, can.BusABC], brs: bool) -> None:
    """python-can's FD cases expect the frame through; the bench's lines are classic CAN
    (the F28335 and F28379D's eCAN/DCAN controllers have no FD), so simcan refuses it with
    one clear error and nothing reaches the line."""
    bus1, bus2 = buses
    msg = can.Message(is_fd=True, bitrate_switch=brs, is_extended_id=True,
                      arbitration_id=0x56789, data=[0xFF] * 64)
    with pytest.raises(ValueError, match="classic CAN"):
        bus1.send(msg)
    assert bus2.recv(TIMEOUT) is None


def test_fileno(buses: tuple[can.BusABC, can.BusABC]) -> None:
    """python-can allows an interface not to offer ``fileno()``; simcan does not (one socket
    read may carry many frames, bench.bus.simcan), and says so as python-can expects."""
    with pytest.raises(NotImplementedError):
        buses[0].fileno()


def test_timestamp_is_absolute(kernel: KernelProcess) -> None:
    with simcan(kernel, timestamps="absolute") as bus1, simcan(kernel) as bus2:
        bus2.send(can.Message())
        message = bus1.recv(TIMEOUT)
        assert message is not None
        assert message.timestamp == pytest.approx(time.time(), abs=TIMEOUT)
        assert bus1.epoch is not None  # bus time is kept alongside: timestamp - epoch
        bus2.send(can.Message(arbitration_id=1))
        later = bus1.recv(TIMEOUT)
        assert later is not None and later.timestamp > message.timestamp


def test_timestamps_are_bus_time_by_default(buses: tuple[can.BusABC, can.BusABC],
                                            kernel: KernelProcess) -> None:
    """The default is the deterministic bus time: seconds since the kernel's start."""
    bus1, bus2 = buses
    started = time.time()
    bus2.send(can.Message())
    message = bus1.recv(TIMEOUT)
    assert message is not None and bus1.epoch == 0.0
    assert 0 < message.timestamp < time.time() - started + 600
    # a whole number of nanoseconds of bus time, as a float (t * 1e9 itself need not be
    # integral in floating point: 0.007830602 * 1e9 is 7830601.999999999)
    nanoseconds = round(message.timestamp * NS_PER_S)
    assert nanoseconds / NS_PER_S == message.timestamp


def test_a_bad_timestamps_option_is_one_clear_error(kernel: KernelProcess) -> None:
    with pytest.raises(ValueError, match="timestamps='unix'; give one of bus, absolute"):
        simcan(kernel, timestamps="unix")
    with pytest.raises(ValueError, match="a timed bus lives in bus time"):
        simcan(kernel, timed=True, timestamps="absolute")


def test_sub_second_timestamp_resolution(buses: tuple[can.BusABC, can.BusABC]) -> None:
    bus1, bus2 = buses
    bus2.send(can.Message())
    time.sleep(0.01)
    bus2.send(can.Message())
    first, second = bus1.recv(TIMEOUT), bus1.recv(TIMEOUT)
    assert first is not None and second is not None
    assert first.timestamp % 1 + second.timestamp % 1 > 0


def test_send_periodic_duration(buses: tuple[can.BusABC, can.BusABC]) -> None:
    bus1, bus2 = buses
    for duration, period in [(0.01, 0.003), (0.1, 0.011), (1, 0.4)]:
        messages = []
        bus2.send_periodic(can.Message(), period, duration)
        while (msg := bus1.recv(period * 1.25)) is not None:
            messages.append(msg)
        assert messages
        assert round(messages[-1].timestamp - messages[0].timestamp, 2) <= duration


@pytest.fixture
def thread_safe_buses(kernel: KernelProcess) -> Iterator[tuple[can.BusABC, can.BusABC]]:
    bus1, bus2 = simcan(kernel, can.ThreadSafeBus), simcan(kernel, can.ThreadSafeBus)
    yield bus1, bus2
    bus1.shutdown()
    bus2.shutdown()


def _pooled(bus1: can.BusABC, bus2: can.BusABC, workload: list[can.Message],
            expected: int) -> list[can.Message | None]:
    senders, receivers = ThreadPool(100), ThreadPool(100)
    try:
        senders.map_async(lambda msg: bus1.send(msg, timeout=5.0), workload)
        return receivers.map(lambda _: bus2.recv(timeout=5.0), expected * [None])
    finally:
        for pool in (senders, receivers):
            pool.close()
            pool.join()


def test_concurrent_writes(thread_safe_buses: tuple[can.BusABC, can.BusABC]) -> None:
    message = can.Message(arbitration_id=0x123, channel=LINE, is_extended_id=True,
                          timestamp=121334.365, data=[254, 255, 1, 2])
    received = _pooled(*thread_safe_buses, 1000 * [message], 1000)
    assert all(msg is not None and message.equals(msg, timestamp_delta=None,
                                                  check_channel=False)
               for msg in received)
    assert threading.active_count() < 150  # the pools are gone


def test_filtered_bus(thread_safe_buses: tuple[can.BusABC, can.BusABC]) -> None:
    bus1, bus2 = thread_safe_buses
    included = can.Message(arbitration_id=0x123, channel=LINE, is_extended_id=True,
                           timestamp=121334.365, data=[254, 255, 1, 2])
    excluded = can.Message(arbitration_id=0x02, channel=LINE, is_extended_id=True,
                           timestamp=121334.300, data=[1, 2, 3])
    workload = 500 * [included] + 500 * [excluded]
    random.Random(1).shuffle(workload)
    bus2.set_filters([{"can_id": 0x123, "can_mask": 0xFF, "extended": True}])
    bus2._link.query("lines")  # type: ignore[attr-defined]  # a round trip: the kernel has
    # the filter (it filters, on the same socket) before bus1's first frame
    received = _pooled(bus1, bus2, workload, 500)
    assert len(received) == 500
    assert all(msg is not None and included.equals(msg, timestamp_delta=None,
                                                   check_channel=False)
               for msg in received)


def test_absolute_frames_delivered_just_before_the_end_are_kept(
        start_kernel: KernelFactory) -> None:
    """The first frame of an absolute-timestamp bus makes it ask the kernel where bus time 0
    is; if the run's end comes first, the frame is still handed over, stamped from the
    greeting's origin."""
    from hil_tests.helpers import ParticipantThread

    kernel = start_kernel(f"{LINE}:500000", participants=1, until_ns=1_000_000)
    with simcan(kernel, timestamps="absolute") as bus:
        def setup(node: Any) -> None:
            port = node.port(LINE)
            node.call_at(0, lambda: port.send_frame(0x42, b"\x01"))

        sender = ParticipantThread("sender", kernel.socket_path, setup)
        sender.join()
        message = bus.recv(2.0)
        assert message is not None and message.arbitration_id == 0x42
        assert message.timestamp == pytest.approx(time.time(), abs=60)
        assert bus.recv(0.2) is None and bus.ended  # type: ignore[attr-defined]
