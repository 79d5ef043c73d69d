"""Which received frames wake a wake-on-rx participant. Without wake filters every accepted
frame does (python-can's programs, ``simcan``'s default); with FILTER_WAKE_LISTED only those
its wake filters name, and none when it names none: a board model whose message objects have
no receive interrupt takes its frames at its next own wake, with their own timestamps, and
costs the bus no instant of its own for them (a C board's objects, docs/c-firmware.md)."""

from __future__ import annotations

from bench.bus.client.participant import Participant
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread

LINE = "test.line"
TIMER = 10_000 * US


def received(start_kernel: KernelFactory, wake: list[dict[str, int]] | None
             ) -> tuple[list[tuple[int, int, int]], int]:
    """(id, the frame's end, the receiver's bus time when it got it) of each frame a 3 ms
    sender's 0x100 and 0x200 reach a receiver with a 10 ms timer and the given wake filters;
    and the kernel's instants that woke anybody."""
    kernel = start_kernel(participants=2, until_ns=31_000 * US)
    got: list[tuple[int, int, int]] = []

    def receiver(node: Participant) -> None:
        port = node.port(LINE, wake_on_rx=True)
        port.set_filters(None, wake)
        port.on_record = lambda record: got.append((record[2], record[1], node.now))
        node.call_every(TIMER, lambda: None, first_ns=TIMER)

    def sender(node: Participant) -> None:
        port = node.port(LINE)

        def send() -> None:
            port.send_frame(0x100, b"\x01" * 8)
            port.send_frame(0x200, b"\x02" * 2)

        node.call_every(3_000 * US, send, first_ns=1_000 * US)

    threads = [ParticipantThread("receiver", kernel.socket_path, receiver),
               ParticipantThread("sender", kernel.socket_path, sender)]
    for thread in threads:
        thread.join()
    kernel.wait(30)
    return got, kernel.report()["wake_instants"]


def test_a_port_that_lists_no_wake_filter_takes_its_frames_at_its_own_wakes(
        start_kernel: KernelFactory) -> None:
    got, instants = received(start_kernel, wake=[])
    assert len(got) == 20  # 10 bursts of two before 31 ms, none lost
    # the sender's 11 timer wakes (the last at the end, 31 ms) and the receiver's 3, one
    # shared (10 ms): no frame woke anybody
    assert instants == len({1 + 3 * k for k in range(11)} | {10, 20, 30}) == 13
    assert all(now % TIMER == 0 and end <= now for _, end, now in got)  # at its timer only
    assert len({end for _, end, _ in got}) == 20  # each with its own end of frame
    assert {now for _, _, now in got} == {10_000 * US, 20_000 * US, 30_000 * US}


def test_without_wake_filters_every_frame_wakes_and_with_one_only_its_frames(
        start_kernel: KernelFactory) -> None:
    every, instants = received(start_kernel, wake=None)
    assert len(every) == 20 and all(now == end for _, end, now in every)
    assert instants == 13 + 20  # and each frame's end
    only, _ = received(start_kernel, wake=[{"can_id": 0x200, "can_mask": 0x7FF}])
    assert len(only) == 20
    assert all(now == end for can_id, end, now in only if can_id == 0x200)
    # 0x100 wins the arbitration, ends first and is handed over at 0x200's end
    assert all(now > end for can_id, end, now in only if can_id == 0x100)
