"""One connection for several participants (packed boards): what the kernel has for them at
one instant is one BUNDLE packet, their answers one packet back, and each participant is the
same to the kernel as on a connection of its own (it joins, leaves and is dropped alone)."""

from __future__ import annotations

import socket
from collections.abc import Iterator
from contextlib import contextmanager

import can

from bench.bus import protocol as p
from bench.bus.client.participant import Participant
from bench.bus.client.shared_link import SharedConnection
from bench.errors import KernelStopped
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, drain

REQUEST, RESPONSE = 0x100, 0x101


def hello(name: str) -> bytes:
    return bytes((p.HELLO,)) + p.HELLO_BODY.pack(p.VERSION, 1) + name.encode()


def bundle(*entries: tuple[int, bytes]) -> bytes:
    return bytes((p.BUNDLE,)) + b"".join(
        p.BUNDLE_ENTRY.pack(channel, len(packet)) + packet for channel, packet in entries)


def entries(packet: bytes) -> list[tuple[int, bytes]]:
    assert packet[0] == p.BUNDLE
    return [(channel, bytes(body)) for channel, body in p.iter_bundle(memoryview(packet)[1:])]


@contextmanager
def raw(path: object) -> Iterator[socket.socket]:
    with socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET) as sock:
        sock.connect(str(path))
        sock.settimeout(10)
        yield sock


def test_participants_woken_at_one_instant_share_one_packet_each_way(
        start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=2, until_ns=2_000 * US)
    with raw(kernel.socket_path) as sock:
        sock.send(bundle((0, hello("a")), (5, hello("b"))))
        greeted = entries(sock.recv(p.MAX_PACKET))
        assert [(channel, body[0]) for channel, body in greeted] == [(0, p.WELCOME),
                                                                      (5, p.WELCOME)]
        sock.send(bundle((0, p.timed_packet(p.YIELD, 1_000 * US)),
                         (5, p.timed_packet(p.YIELD, 1_000 * US))))
        woken = entries(sock.recv(p.MAX_PACKET))  # both at 1 ms, in one packet
        assert woken == [(0, p.timed_packet(p.ADVANCE, 1_000 * US)),
                         (5, p.timed_packet(p.ADVANCE, 1_000 * US))]
        sock.send(bundle((0, p.timed_packet(p.YIELD, p.NO_WAKE)), (5, b"")))  # b leaves
        ended = entries(sock.recv(p.MAX_PACKET))
        assert [(channel, body[0]) for channel, body in ended] == [(0, p.ENDED)]
    assert kernel.wait(30) == 0
    departures = kernel.report()["departures"]
    assert (departures[0]["name"], departures[0]["reason"]) == ("b", "left")


def test_a_channel_that_breaks_the_protocol_is_dropped_alone(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=1_000 * US)
    with raw(kernel.socket_path) as sock:
        sock.send(bundle((0, hello("good")), (1, bytes((p.QUERY,)) + b'{"what": "lines"}')))
        answer = entries(sock.recv(p.MAX_PACKET))
        assert answer == [(0, answer[0][1]), (1, b"")]  # channel 1 closed: not greeted
        assert answer[0][1][0] == p.WELCOME
        # what it still sends on the channel it has not yet heard was closed is ignored
        sock.send(bundle((0, p.timed_packet(p.YIELD, p.NO_WAKE)),
                         (1, bytes((p.QUERY,)) + b'{"what": "lines"}')))
        assert entries(sock.recv(p.MAX_PACKET)) == [  # and not dropped again
            (0, p.timed_packet(p.ENDED, 1_000 * US, b"end time reached"))]
    assert kernel.wait(30) == 0
    assert kernel.report()["ended"] == "end time reached"


def test_a_bundle_that_does_not_parse_drops_the_connection_not_the_kernel(
        start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=1_000 * US)  # it waits for one to join
    with raw(kernel.socket_path) as sock:
        sock.send(bundle((0, hello("x")))[:-3] + b"\x00\x00\x00\xff\xff\xff\xff")
        assert sock.recv(p.MAX_PACKET) == b""  # closed
    with raw(kernel.socket_path) as sock:  # a plain packet on a shared connection
        sock.send(bundle((0, hello("y"))))
        sock.recv(p.MAX_PACKET)
        sock.send(bytes((p.QUERY,)) + b'{"what": "lines"}')
        assert sock.recv(p.MAX_PACKET) == b""
    with raw(kernel.socket_path) as sock:  # still serving: a plain participant runs the clock
        sock.send(hello("z"))
        assert sock.recv(p.MAX_PACKET)[0] == p.WELCOME
        sock.send(p.timed_packet(p.YIELD, p.NO_WAKE))
        assert sock.recv(p.MAX_PACKET)[0] == p.ENDED
    assert kernel.wait(30) == 0
    names = [d["name"] for d in kernel.report()["departures"]]
    assert names[0] == "y" and "x" not in names  # x's bundle never greeted it


def test_participants_on_one_connection_talk_as_on_their_own(
        start_kernel: KernelFactory) -> None:
    """A requester and a responder on one shared connection: the frames and their bus times
    are the ones the same two give on connections of their own."""

    def run(shared: bool) -> list[tuple[int, float]]:
        kernel = start_kernel(participants=2, until_ns=12_000 * US)
        connection = SharedConnection(kernel.socket_path) if shared else None

        def join(name: str) -> Participant:
            if connection is None:
                return Participant(name, kernel.socket_path)
            return Participant(name, link=connection.channel(name))

        with can.Bus(interface="simcan", channel="test.line",
                     socket=str(kernel.socket_path)) as bus:
            requester, responder = join("requester"), join("responder")
            ask = requester.port("test.line")
            ask.set_filters([])
            requester.call_every(4_000 * US, lambda: ask.send(can.Message(
                arbitration_id=REQUEST, is_extended_id=False, data=b"ping")), first_ns=0)
            answer = responder.port("test.line", wake_on_rx=True)
            answer.set_filters([{"can_id": REQUEST, "can_mask": 0x7FF, "extended": False}])
            answer.on_message = lambda msg: answer.send(can.Message(
                arbitration_id=RESPONSE, is_extended_id=False, data=b"pong"))
            nodes = [requester, responder]
            for node in nodes:
                node.yield_to_kernel()
            running = list(nodes)
            while running:  # the packed process's loop, in small
                for node in list(running):
                    try:
                        if node.take(node.link.recv(None)):
                            node.fire_timers()
                            node.yield_to_kernel()
                    except KernelStopped:  # the run's end; anything else fails the test
                        running.remove(node)
            assert kernel.wait(30) == 0
            frames = [(m.arbitration_id, m.timestamp) for m in drain(bus)]
        for node in nodes:
            node.close()
        return frames

    alone = run(shared=False)
    assert [can_id for can_id, _ in alone] == [REQUEST, RESPONSE] * 3
    assert run(shared=True) == alone
