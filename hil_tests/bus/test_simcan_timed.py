"""``simcan`` with ``timed=True``: a plain python-can program as a timed participant. Bus time
waits for it, what it sends enters arbitration at the bus time it was sent, ``recv`` timeouts
and ``send_periodic`` run in bus time: exact and deterministic."""

from __future__ import annotations

import threading
from pathlib import Path

import can
import pytest

from bench.errors import ConfigError
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain, periodic_sender
from hil_tests.reference_wire import INTERMISSION
from hil_tests.reference_wire import reference_frame_bits as frame_bits

LINE = "test.line"


def timed_bus(socket: Path, **kwargs: object) -> can.BusABC:
    return can.Bus(interface="simcan", channel=LINE, socket=str(socket), timed=True, **kwargs)


class Program:
    """A python-can program in its own thread; what it raised is re-raised by ``join``."""

    def __init__(self, socket: Path, body, **kwargs: object) -> None:
        self.bus = timed_bus(socket, **kwargs)  # joined before bus time starts
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._run, args=(body,), daemon=True)
        self.thread.start()

    def _run(self, body) -> None:
        try:
            body(self.bus)
        except BaseException as exc:
            self.error = exc
        finally:
            self.bus.shutdown()

    def join(self) -> None:
        self.thread.join(30)
        assert not self.thread.is_alive()
        if self.error is not None:
            raise self.error


def until_the_end(bus: can.BusABC, on_message=None) -> str:
    """The usual program loop; returns why the run ended."""
    while True:
        try:
            msg = bus.recv(1.0)
        except can.CanOperationError as end:
            return str(end)
        if msg is not None and on_message is not None:
            on_message(msg)


def test_a_reply_enters_arbitration_at_the_bus_time_of_the_request(
        start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=2, until_ns=50_000 * US)
    ended: list[str] = []

    def echo(bus: can.BusABC) -> None:
        ended.append(until_the_end(bus, lambda msg: bus.send(can.Message(
            arbitration_id=0x200, is_extended_id=False, data=msg.data))))

    with can.Bus(interface="simcan", channel=LINE, socket=str(kernel.socket_path)) as observer:
        program = Program(kernel.socket_path, echo)
        every_10_ms = periodic_sender(LINE, 0x100, 10_000 * US, b"\x11" * 8, 1000 * US)
        sender = ParticipantThread("sender", kernel.socket_path, every_10_ms)
        sender.join()
        program.join()
        seen = drain(observer)
    requests = [m for m in seen if m.arbitration_id == 0x100]
    replies = [m for m in seen if m.arbitration_id == 0x200]
    assert len(requests) == len(replies) == 5 and ended == [f"simcan line {LINE}: end time reached"]
    for request, reply in zip(requests, replies, strict=True):
        gap_us = round((reply.timestamp - request.timestamp) * 1e6)
        assert gap_us == INTERMISSION + frame_bits(reply)  # back to back: no wall time in it


def test_recv_timeout_is_bus_time(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=2_000_000 * US)
    waited: list[float] = []

    def body(bus) -> None:
        for timeout in (0.25, 0.001, 0.5):
            before = bus.bus_time_s
            assert bus.recv(timeout) is None
            waited.append(round(bus.bus_time_s - before, 9))

    Program(kernel.socket_path, body).join()
    assert waited == [0.25, 0.001, 0.5]


def test_send_periodic_runs_in_bus_time(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=100_500 * US)
    msg = can.Message(arbitration_id=0x80, is_extended_id=False, data=b"")

    def body(bus) -> None:
        bus.send_periodic(msg, 0.010)
        until_the_end(bus)

    with can.Bus(interface="simcan", channel=LINE, socket=str(kernel.socket_path)) as observer:
        Program(kernel.socket_path, body).join()
        ends = [round(m.timestamp * 1e6) for m in drain(observer)]
    assert ends == [10_000 * k + frame_bits(msg) for k in range(11)]  # from bus time 0


def test_a_bad_timed_flag_is_one_error(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=1000 * US)
    with pytest.raises(ConfigError, match="timed='maybe'; give true or false"):
        can.Bus(interface="simcan", channel=LINE, socket=str(kernel.socket_path), timed="maybe")


def test_both_simcan_buses_are_always_active(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=1000 * US)
    timed = timed_bus(kernel.socket_path)
    observer = can.Bus(interface="simcan", channel=LINE, socket=str(kernel.socket_path))
    try:
        for bus in (timed, observer):
            assert bus.state is can.BusState.ACTIVE
            with pytest.raises(can.CanOperationError, match="only the ACTIVE state"):
                bus.state = can.BusState.PASSIVE
    finally:
        observer.shutdown()
        timed.shutdown()


def test_wake_on_hands_the_frames_before_over_with_the_waking_one(
        start_kernel: KernelFactory) -> None:
    """Woken only by 0x102, the program still gets 0x100 and 0x101 first, with their own
    timestamps, and its reply enters arbitration when 0x102 has ended: the bus time it sees is
    the waking frame's, as if it had been woken by each and done nothing until then."""
    kernel = start_kernel(participants=2, until_ns=30_000 * US)
    got: list[tuple[int, float, float]] = []  # id, its timestamp, bus time when received

    def body(bus: can.BusABC) -> None:
        def seen(msg: can.Message) -> None:
            got.append((msg.arbitration_id, msg.timestamp, bus.bus_time_s))
            if msg.arbitration_id == 0x102:
                bus.send(can.Message(arbitration_id=0x300, is_extended_id=False, data=b""))

        until_the_end(bus, seen)

    def burst(node) -> None:  # three frames queued together every 10 ms
        port = node.port(LINE)

        def send_all() -> None:
            for can_id in (0x100, 0x101, 0x102):
                port.send(can.Message(arbitration_id=can_id, is_extended_id=False,
                                      data=b"\x55" * 8))

        node.call_every(10_000 * US, send_all, first_ns=1000 * US)

    with can.Bus(interface="simcan", channel=LINE, socket=str(kernel.socket_path)) as observer:
        program = Program(kernel.socket_path, body, wake_on="0x102",
                          can_filters=[{"can_id": 0x100, "can_mask": 0x7FC}])
        sender = ParticipantThread("sender", kernel.socket_path, burst)
        sender.join()
        program.join()
        seen_on_bus = drain(observer)
    assert [g[0] for g in got] == [0x100, 0x101, 0x102] * 3
    for k in range(3):
        first, second, waking = got[3 * k: 3 * k + 3]
        assert first[1] < second[1] < waking[1]  # their own end-of-frame times
        assert first[2] == second[2] == waking[2] == waking[1]  # all handed over at 0x102's
    replies = [m.timestamp for m in seen_on_bus if m.arbitration_id == 0x300]
    frames_102 = [m for m in seen_on_bus if m.arbitration_id == 0x102]
    assert [round((r - m.timestamp) * 1e6) for r, m in zip(replies, frames_102, strict=True)] \
        == [INTERMISSION + frame_bits(can.Message(arbitration_id=0x300, is_extended_id=False,
                                                  data=b""))] * 3


def test_a_wake_on_that_names_no_frame_is_one_error(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=1000 * US)
    for bad, says in (("0x1x", "'0x1x' is not a CAN ID"), ("", "names no frame")):
        with pytest.raises(ConfigError, match=says):
            timed_bus(kernel.socket_path, wake_on=bad)
