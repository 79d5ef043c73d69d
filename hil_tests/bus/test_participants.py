"""The timed-participant clock API: call_at / call_every / sleep_until, future releases and
wake-on-receive, all exact in virtual time."""

from __future__ import annotations

from collections.abc import Callable

import can

from bench.bus.client.participant import Participant
from bench.bus.server.launcher import KernelProcess
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain
from hil_tests.reference_wire import INTERMISSION as INTERMISSION_BITS
from hil_tests.reference_wire import reference_frame_bits as frame_bits

REQUEST, RESPONSE = 0x100, 0x101


def frame(can_id: int, data: bytes) -> can.Message:
    return can.Message(arbitration_id=can_id, is_extended_id=False, data=data)


def heard(kernel: KernelProcess, **setups: Callable[[Participant], None]) -> list[can.Message]:
    """Run a participant per setup, by name, to the kernel's end: the frames the line carried."""
    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)) as bus:
        threads = [ParticipantThread(name, kernel.socket_path, setup)
                   for name, setup in setups.items()]
        for thread in threads:
            thread.join()
        kernel.wait(30)
        return drain(bus)


def test_a_responder_woken_by_a_frame_answers_at_that_instant(
    start_kernel: KernelFactory,
) -> None:
    kernel = start_kernel(participants=2, until_ns=20_000 * US)

    def requester(node: Participant) -> None:
        port = node.port("test.line")
        port.set_filters([])
        node.call_every(5000 * US, lambda: port.send(frame(REQUEST, b"ping")), first_ns=0)

    def responder(node: Participant) -> None:
        port = node.port("test.line", wake_on_rx=True)
        port.set_filters([{"can_id": REQUEST, "can_mask": 0x7FF, "extended": False}])

        def answer(msg: can.Message) -> None:
            assert round(msg.timestamp * 1e9) == node.now  # woken exactly at the EOF
            port.send(frame(RESPONSE, b"pong"))

        port.on_message = answer

    frames = heard(kernel, requester=requester, responder=responder)
    assert [m.arbitration_id for m in frames] == [REQUEST, RESPONSE] * 4
    for request, response in zip(frames[::2], frames[1::2], strict=True):
        gap_us = round((response.timestamp - request.timestamp) * 1e6)
        assert gap_us == INTERMISSION_BITS + frame_bits(response)  # 1 Mbit/s: 1 us per bit


def test_a_port_that_asks_is_woken_at_the_end_of_each_frame_it_sent(
    start_kernel: KernelFactory,
) -> None:
    """A transmit interrupt: the sender is woken when its frame's confirmation is due, at the
    frame's end, and nothing else wakes it (it has no timer after the first)."""
    kernel = start_kernel(participants=2, until_ns=2_000 * US)
    woken: list[int] = []

    def sender(node: Participant) -> None:
        port = node.port("test.line", receive_own=True, wake_on_tx=True)
        port.set_filters([])

        def confirmed(msg: can.Message) -> None:
            woken.append(node.now)
            assert round(msg.timestamp * 1e9) == node.now  # woken at the frame's EOF
            if len(woken) < 3:
                port.send(frame(REQUEST, b"again"))

        port.on_message = confirmed
        node.call_at(100 * US, lambda: port.send(frame(REQUEST, b"first")))

    frames = heard(kernel, sender=sender, listener=lambda node: node.port("test.line"))
    assert [round(m.timestamp * 1e9) for m in frames] == woken
    assert len(woken) == 3
    assert woken[0] == 100 * US + frame_bits(frames[0]) * US


def test_sleep_until_and_future_releases_are_exact(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=10_000 * US)

    def script(node: Participant) -> None:
        port = node.port("test.line")
        port.set_filters([])

        def body() -> None:
            node.sleep_until(1000 * US)
            port.send(frame(0x1, b"a"))
            port.send(frame(0x2, b"b"), at_ns=node.now + 2500 * US)  # e.g. after an ISR's cost
            node.sleep_until(7000 * US)
            port.send(frame(0x3, b"c"))

        node.call_at(0, body)

    frames = heard(kernel, script=script)
    starts = [round(m.timestamp * 1e6) - frame_bits(m) for m in frames]
    assert starts == [1000, 3500, 7000]


def test_a_cancelled_timer_does_not_fire(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=10_000 * US)
    fired: list[int] = []

    def setup(node: Participant) -> None:
        node.port("test.line")
        ticker = node.call_every(1000 * US, lambda: fired.append(node.now), first_ns=0)
        node.call_at(3500 * US, ticker.cancel)

    ParticipantThread("ticker", kernel.socket_path, setup).join()
    assert fired == [0, 1000 * US, 2000 * US, 3000 * US]


def test_a_timer_due_as_the_line_falls_idle_enters_that_arbitration(
    start_kernel: KernelFactory,
) -> None:
    """The kernel takes the instants of lines only in a row (in C), up to the next instant that
    is anybody else's: a participant's timer at the very instant the line falls idle (EOF plus
    intermission) is woken first, and its frame wins that arbitration over one already queued."""
    kernel = start_kernel(participants=2, until_ns=2_000 * US)
    first = frame(0x300, b"\x00" * 8)
    idle_at_us = frame_bits(first) + INTERMISSION_BITS  # sent at 0, 1 us per bit

    def queue(node: Participant) -> None:
        port = node.port("test.line")
        port.set_filters([])

        def both() -> None:
            port.send(first)
            port.send(frame(0x301, b"\x00" * 8))

        node.call_at(0, both)

    def timer(node: Participant) -> None:
        port = node.port("test.line")
        port.set_filters([])
        node.call_at(idle_at_us * US, lambda: port.send(frame(0x100, b"\x01")))

    frames = heard(kernel, queue=queue, timer=timer)
    assert [m.arbitration_id for m in frames] == [0x300, 0x100, 0x301]
    assert round(frames[1].timestamp * 1e6) - frame_bits(frames[1]) == idle_at_us
