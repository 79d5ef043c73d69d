"""The kernel's native path for yields (``bench/bus/server/_yields.c``): in virtual time it
takes the plain case of each YIELD, and leaves every other packet, from that one on, to the
Python, having done nothing of it."""

from __future__ import annotations

import socket
from collections.abc import Iterator
from pathlib import Path

import pytest

from bench.bus import protocol as p
from bench.bus.config import KernelConfig, LineSpec
from bench.bus.server.kernel import Kernel
from bench.bus.server.peer import Connection, Peer, Port


@pytest.fixture
def kernel(tmp_path: Path) -> Iterator[Kernel]:
    own = Kernel(KernelConfig([LineSpec("l")], socket_path=tmp_path / "unused.sock"))
    yield own
    own.mux.selector.close()


def woken_pair(kernel: Kernel) -> tuple[Connection, Peer, Peer, socket.socket]:
    """A shared connection with two timed participants on line 0, both woken."""
    mine, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    conn = Connection(mine, backlog=kernel.mux.backlog, corks=kernel.mux.corks)
    conn.channels = {}
    peers = []
    for channel, name in ((1, "a"), (2, "b")):
        peer = Peer(conn, channel, name=name, timed=True, greeted=True)
        conn.channels[channel] = peer
        kernel.attachments.attach(peer, Port(0, False, 64))
        kernel.mux.peers[id(peer)] = peer
        kernel.roster.greet(peer)
        peers.append(peer)
    return conn, peers[0], peers[1], theirs


def entry(channel: int, packet: bytes) -> bytes:
    return p.BUNDLE_ENTRY.pack(channel, len(packet)) + packet


def frame(can_id: int) -> bytes:
    return p.pack_record(0, p.NOW, can_id, 0, 8, bytes(8))


def test_a_plain_yield_is_taken_and_the_rest_is_left_from_the_first_other(
        kernel: Kernel) -> None:
    conn, a, b, other_end = woken_pair(kernel)
    try:
        first = entry(1, p.timed_packet(p.YIELD, 4_000_000, frame(0x10) + frame(0x11)))
        send = entry(2, bytes((p.SEND,)) + frame(0x20))  # not a yield: the Python's
        data = bytes((p.BUNDLE,)) + first + send
        assert kernel.mux.native is not None
        assert kernel.mux.native(conn, data) == 1 + len(first)
        assert not a.awaiting and a.joined and a.next_wake == 4_000_000
        assert kernel.lines[0].accepted == 2  # a's two frames, queued on the line
        assert b.awaiting and b.next_wake is None and kernel.roster.awaiting == 1
    finally:
        other_end.close()
        conn.sock.close()


@pytest.mark.parametrize("packet", [
    p.timed_packet(p.YIELD, -5, frame(0x10)),  # a next wake in the past
    p.timed_packet(p.YIELD, 4_000_000, frame(0x10))[:-1],  # a record cut short
    bytes((p.YIELD,)) + b"\x00" * 4,  # no time field
])
def test_a_yield_that_is_not_the_plain_case_is_left_whole(kernel: Kernel,
                                                          packet: bytes) -> None:
    conn, a, _, other_end = woken_pair(kernel)
    try:
        data = bytes((p.BUNDLE,)) + entry(1, packet)
        assert kernel.mux.native is not None
        assert kernel.mux.native(conn, data) == 1  # from its first entry on: nothing done
        assert a.awaiting and a.next_wake is None and kernel.lines[0].accepted == 0
        truncated = bytes((p.BUNDLE,)) + entry(1, p.timed_packet(p.YIELD, 4_000_000))[:-2]
        assert kernel.mux.native(conn, truncated) == 0  # malformed: the Python says so
    finally:
        other_end.close()
        conn.sock.close()


def test_real_time_takes_no_native_path(tmp_path: Path) -> None:
    own = Kernel(KernelConfig([LineSpec("l")], clock="realtime",
                              socket_path=tmp_path / "unused.sock"))
    try:
        assert own.mux.native is None  # its lateness is measured per packet, in Python
    finally:
        own.mux.selector.close()


def test_a_wake_is_the_packet_peer_wake_makes(kernel: Kernel) -> None:
    """The C's ADVANCE, corked for the BUNDLE, is byte for byte Peer.wake's; a backlog longer
    than one packet is Peer.wake's own (DELIVER packets ahead of the ADVANCE)."""
    conn, a, b, other_end = woken_pair(kernel)
    try:
        records = [frame(0x10), frame(0x11)]
        a.pending, b.pending = list(records), list(records)
        kernel.delivery.wake([a], 7_000, 1.5, p.ADVANCE, p.MAX_RECORDS_PER_PACKET)
        b.wake(7_000)  # the Python's, for the same records
        native, python = conn.corked
        assert native[p.BUNDLE_ENTRY.size:] == python[p.BUNDLE_ENTRY.size:] == p.timed_packet(
            p.ADVANCE, 7_000, b"".join(records))
        assert p.BUNDLE_ENTRY.unpack_from(native) == (1, len(python) - p.BUNDLE_ENTRY.size)
        assert a.pending == [] and a.awaiting and a.woken_at == 7_000 and a.woken_wall == 1.5
        assert conn in kernel.mux.corks
        conn.corked.clear()
        a.pending = [frame(0x12)] * (p.MAX_RECORDS_PER_PACKET + 1)
        kernel.delivery.wake([a], 8_000, 2.0, p.ADVANCE, p.MAX_RECORDS_PER_PACKET)
        assert [packet[p.BUNDLE_ENTRY.size] for packet in conn.corked] == [p.DELIVER, p.ADVANCE]
    finally:
        other_end.close()
        conn.sock.close()
