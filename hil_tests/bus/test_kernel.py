"""The kernel process: its socket, its stop, its statistics, and how it holds the clock."""

from __future__ import annotations

import os
import signal
import socket
import stat
from pathlib import Path

import can
import pytest

from bench.bus.client.participant import Participant
from bench.bus.config import KernelConfig, LineSpec
from bench.bus.server.kernel import BACKLOG_HIGH_WATER, Kernel
from bench.bus.server.line import Frame
from bench.bus.server.peer import Connection, Peer, Port
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain, periodic_sender


def test_socket_is_private_and_removed_on_sigint(start_kernel: KernelFactory) -> None:
    kernel = start_kernel()
    path = kernel.socket_path
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert stat.S_IMODE(path.parent.stat().st_mode) == 0o700
    kernel.proc.send_signal(signal.SIGINT)
    assert kernel.wait(30) == 0
    assert not path.exists()
    assert "stopped by SIGINT" in kernel.output
    assert "frames" in kernel.output  # the summary table


def test_one_participants_queue_is_served_in_priority_order(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=5_000 * US)

    def burst(node: Participant) -> None:
        port = node.port("test.line")

        def send_all() -> None:
            for can_id in (0x300, 0x100, 0x7FF, 0x200):
                port.send_frame(can_id, b"\x00")
            port.send_frame(0x100 << 18, b"\x01", extended=True)  # base ID 0x100, 29-bit
        node.call_at(1000 * US, send_all)

    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)) as bus:
        ParticipantThread("burst", kernel.socket_path, burst).join()
        kernel.wait(30)
        order = [(m.arbitration_id, m.is_extended_id) for m in drain(bus)]
    # The 29-bit frame shares base ID 0x100: it loses to the 11-bit 0x100 (SRR/IDE are
    # recessive) and beats 0x200.
    assert order == [(0x100, False), (0x100 << 18, True), (0x200, False), (0x300, False),
                     (0x7FF, False)]
    report = kernel.report()["lines"]["test.line"]
    assert report["frames"] == 5 and report["per_sender"] == {"burst": 5}
    assert report["max_queue_delay_us"]["0x100"] == 0.0


def test_a_receiver_that_falls_behind_holds_virtual_time(tmp_path: Path) -> None:
    kernel = Kernel(KernelConfig([LineSpec("l")], socket_path=tmp_path / "unused.sock"))
    pairs = [socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET) for _ in range(2)]
    try:
        slow, sender = (Peer(Connection(mine, backlog=kernel.mux.backlog), name=name)
                        for (mine, _), name in zip(pairs, ("slow", "sender"), strict=True))
        for peer in (slow, sender):
            peer.greeted = True
            peer.conn.plain = peer
            kernel.attachments.attach(peer, Port(0, False, 64))  # the slow one also ACKs
            kernel.mux.peers[id(peer)] = peer
        frame = Frame(0x10, 0, 1, b"\x00" * 8, False, False, 0, sender, "sender", 1)
        frame.port = sender.ports[0]
        kernel.lines[0].submit(frame)
        slow.conn.outq.extend([b"D"] * (BACKLOG_HIGH_WATER + 1))
        kernel.mux.backlog.add(slow.conn)
        assert kernel.run_instants() is False
        assert kernel.clock.now == 0 and kernel.lines[0].current is None  # nothing moved
        slow.conn.outq.clear()
        kernel.run_instants()
        assert kernel.lines[0].frames == 1 and kernel.clock.now > 0
    finally:
        for pair in pairs:
            for end in pair:
                end.close()
        kernel.mux.selector.close()


def test_an_observer_that_never_reads_is_dropped_and_the_run_goes_on(
        start_kernel: KernelFactory) -> None:
    """Virtual time waits for a receiver that is behind, but one that takes nothing for the
    watchdog's time (a python-can bus opened and never read) no longer holds the run forever:
    it is dropped with a line naming it, and the run reaches its end."""
    kernel = start_kernel(participants=2, until_ns=5_000_000 * US, watchdog_s=1.0)
    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path),
                 quiet_end=True):  # opened, never read
        threads = [ParticipantThread("sender", kernel.socket_path, periodic_sender(
                       "test.line", 0x100, 200 * US, b"\x00" * 8, first_ns=200 * US)),
                   ParticipantThread("acknowledger", kernel.socket_path,
                                     lambda node: node.port("test.line").set_filters([]))]
        for thread in threads:
            thread.join(60)
        assert kernel.wait(60) == 0
    report = kernel.report()
    assert report["ended"] == "end time reached" and report["bus_time_s"] == 5.0
    assert report["lines"]["test.line"]["frames"] == 24_999
    assert "took none of the" in kernel.output and "within 1 s of wall time" in kernel.output


def test_statistics_query_over_the_socket(start_kernel: KernelFactory) -> None:
    kernel = start_kernel("a:500000", "b:125000")
    from bench.bus.client.link import Link

    link = Link("query", False, kernel.socket_path)
    try:
        lines = link.query("lines")["lines"]
        stats = link.query("stats")
    finally:
        link.close()
    assert lines == [{"name": "a", "bitrate": 500000}, {"name": "b", "bitrate": 125000}]
    assert stats["clock"] == "virtual" and set(stats["lines"]) == {"a", "b"}
    assert os.path.exists(kernel.socket_path)


def test_a_kernels_configuration_is_handed_over_whole_and_comes_back_equal(
        tmp_path: Path) -> None:
    """What the runner writes once for the kernel's process is read back as it was (the
    bus time to the nanosecond, the faults in their own language), and a text that is not a
    configuration is one error."""
    from bench.bus.config import KernelConfig, LineSpec, SerialSpec
    from bench.bus.fault_spec import parse_fault
    from bench.errors import ConfigError

    config = KernelConfig([LineSpec("a", 500_000), LineSpec("b")], "realtime",
                          tmp_path / "k.sock", 3, 3_200_000_001, 2.5, tmp_path / "run.blf",
                          tmp_path / "s.json", 8, [SerialSpec("gui", 9600)],
                          [parse_fault("babble:a@1+0.5,id=0x10")])
    assert KernelConfig.from_json(config.to_json()) == config
    with pytest.raises(ConfigError, match="--config: not a kernel configuration"):
        KernelConfig.from_json('{"lines": []}')
