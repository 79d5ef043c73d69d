"""Faults the kernel injects on the wire, at exact bus times (1 Mbit/s: 1 us per bit): a
babbling idiot starves the line, error frames come at their rate, a bus-off fault takes a
node through the protocol's bus-off and recovery."""

from __future__ import annotations

import can

from bench.bus.client.participant import Participant
from bench.bus.fault_spec import parse_fault
from bench.bus.faults import ErrorState
from firmware_emulators.boards import Board
from hil_tests.boards.test_can_errors import BITS, RELEASE_US, start_board
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain, periodic_sender
from hil_tests.reference_wire import reference_frame_bits

BABBLE_BITS = reference_frame_bits(can.Message(arbitration_id=0, is_extended_id=False,
                                               data=b"\xff" * 8))
PAYLOAD = b"\x55\xaa"
SENDER_BITS = reference_frame_bits(can.Message(arbitration_id=0x100, is_extended_id=False,
                                               data=PAYLOAD))


def test_a_babbling_idiot_holds_the_line_back_to_back_until_it_ends(
    start_kernel: KernelFactory,
) -> None:
    kernel = start_kernel(participants=1, until_ns=3_000 * US,
                          faults=[parse_fault("babble:test.line@0.001+0.001,id=0x000")])
    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)) as bus:
        sender = ParticipantThread("sender", kernel.socket_path, periodic_sender(
            "test.line", 0x100, 500 * US, PAYLOAD))
        sender.join()
        kernel.wait(30)
        seen = [(m.arbitration_id, round(m.timestamp * 1e6)) for m in drain(bus)]
    babble = [t for can_id, t in seen if can_id == 0]
    # from 1 ms, frame after frame with 3 bits of intermission, while the last EOF was < 2 ms
    expected, start = [], 1000
    while not expected or expected[-1] < 2000:
        expected.append(start + BABBLE_BITS)
        start = expected[-1] + 3
    assert babble == expected
    sent = [t for can_id, t in seen if can_id == 0x100]
    assert sent[:2] == [SENDER_BITS, 500 + SENDER_BITS]
    # the sender's 1.0, 1.5 and 2.0 ms frames waited for the babble, then went back to back
    drained = [babble[-1] + k * (3 + SENDER_BITS) for k in (1, 2, 3)]
    assert sent[2:] == [*drained, 2500 + SENDER_BITS]
    report = kernel.report()
    assert [e["event"] for e in report["faults"]] == ["babbling starts", "babbling ends"]
    assert report["lines"]["test.line"]["frames"] == len(babble) + len(sent)


def test_error_frames_come_at_their_rate(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=20_000 * US,
                          faults=[parse_fault("error-frames:test.line@0.005+0.01,rate=1000")])
    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)) as bus:
        ParticipantThread("sender", kernel.socket_path, periodic_sender(
            "test.line", 0x100, 250 * US, PAYLOAD)).join()
        kernel.wait(30)
        errors = [round(m.timestamp * 1e6) for m in drain(bus) if m.is_error_frame]
    # one error each ms from 5 ms on (the next frame's, sent every 250 us), ten in all
    assert len(errors) == 10
    assert [t // 1000 for t in errors] == list(range(5, 15))
    assert kernel.report()["lines"]["test.line"]["error_frames"] == 10


def test_a_bus_off_fault_takes_a_node_bus_off_and_it_recovers(
    start_kernel: KernelFactory,
) -> None:
    kernel = start_kernel(participants=1, until_ns=5_000 * US,
                          faults=[parse_fault("bus-off:lonely@0")])
    boards: list[Board] = []
    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)):
        start_board(kernel.socket_path, boards).join()
        kernel.wait(30)
    history = boards[0].can["A"].history
    on_wire = BITS // 2 + 1 + 14  # the error is seen halfway through the frame
    assert [h[2] for h in history[:32]] == [8 * (k + 1) for k in range(32)]
    assert history[31][1] is ErrorState.BUS_OFF
    assert round(history[0][0] / 1000) == RELEASE_US + on_wire
    assert history[32][1] is ErrorState.ACTIVE and history[32][2] == 0  # recovered
    (event,) = kernel.report()["faults"]
    assert (event["event"], event["errors"], event["line"]) == (
        "bit errors on its frames", 32, "test.line")


BYTE_NS = 86_806  # 10 bits at 115200 baud


def serial_run(start_kernel: KernelFactory, faults: list[str]) -> tuple[
        list[tuple[int, int]], dict[str, object]]:
    """A writer sends bytes 0, 1, 2, ... one every ms on link gui; what the reader got."""
    kernel = start_kernel(participants=2, until_ns=20_000 * US, serial=["gui:115200"],
                          faults=[parse_fault(text) for text in faults])
    got: list[tuple[int, int]] = []

    def writer(node: Participant) -> None:
        endpoint, count = node.serial("gui"), [0]

        def one() -> None:
            endpoint.write(bytes((count[0],)))
            count[0] += 1

        node.call_every(1_000 * US, one, first_ns=0)

    def reader(node: Participant) -> None:
        node.serial("gui").on_byte = lambda t, byte: got.append((t, byte))

    threads = [ParticipantThread("writer", kernel.socket_path, writer),
               ParticipantThread("reader", kernel.socket_path, reader)]
    for thread in threads:
        thread.join()
    kernel.wait(30)
    return got, kernel.report()


def test_garbage_on_a_serial_link_comes_at_its_baud_among_the_bytes(
    start_kernel: KernelFactory,
) -> None:
    import random

    got, report = serial_run(start_kernel, ["serial-garbage:gui@0.0055,count=8,seed=3"])
    garbage = random.Random("noise:3").randbytes(8)
    written = [(t, b) for t, b in got if (t - BYTE_NS) % (1_000 * US) == 0]
    injected = [pair for pair in got if pair not in written]
    assert injected == [(5_500 * US + (k + 1) * BYTE_NS, garbage[k]) for k in range(8)]
    assert [b for _, b in written] == list(range(20))  # (its own wire: full duplex)
    assert report["serial"]["gui"]["bytes"] == 28  # type: ignore[index]


def test_a_dropping_serial_link_loses_exactly_the_bytes_of_its_window(
    start_kernel: KernelFactory,
) -> None:
    got, report = serial_run(start_kernel, ["serial-drop:gui@0.005+0.006,every=2"])
    # bytes end their stop bit at k ms + 1 byte; those of 5..10 ms are in the window: every
    # second one of them (the 2nd, 4th, 6th) is lost
    assert [b for _, b in got] == [0, 1, 2, 3, 4, 5, 7, 9, *range(11, 20)]
    assert report["serial"]["gui"]["lost"] == 3  # type: ignore[index]


def test_a_crash_of_a_process_that_already_ended_is_noted_and_the_kernel_goes_on() -> None:
    import socket
    import subprocess

    from bench.bus.server.attachments import Attachments
    from bench.bus.server.confinement import Confinement
    from bench.bus.server.injection import Injector
    from bench.bus.server.peer import Connection, Peer
    from bench.bus.server.serial_links import SerialLinks
    from bench.bus.server.wakes import WakeQueue

    ended = subprocess.Popen(["true"])
    ended.wait()  # its pid names no process now
    ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    with ours, theirs:
        peer = Peer(Connection(ours), name="Gone", greeted=True)
        peer.pid = ended.pid
        dropped: list[str] = []
        injector = Injector([parse_fault("crash:Gone@0"), parse_fault("hang:Gone@0+1")], [],
                            lambda: [peer], lambda q, why, level: dropped.append(why),
                            WakeQueue(), Attachments(0), Confinement([], [], print),
                            SerialLinks([]))
        injector.apply_due(10**9)
    assert not dropped
    assert [e["event"] for e in injector.record] == ["not injected", "not injected"]
    assert "No such process" in injector.record[0]["reason"]
