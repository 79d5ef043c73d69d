"""The ``simcan`` python-can interface, and python-can's own tools against a running kernel."""

from __future__ import annotations

import contextlib
import os
import pty
import select
import signal
import sys
import time
from pathlib import Path

import can
import pytest

from bench.errors import TxQueueFullError
from bench.procs import Child
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, drain, periodic_sender
from hil_tests.reference_wire import INTERMISSION as INTERMISSION_BITS
from hil_tests.reference_wire import reference_frame_bits as frame_bits


def bus(kernel_socket: Path, **kwargs: object) -> can.BusABC:
    return can.Bus(interface="simcan", channel="test.line", socket=str(kernel_socket), **kwargs)


def test_untimed_frames_go_back_to_back_without_waiting_for_the_wall_clock(
    start_kernel: KernelFactory,
) -> None:
    kernel = start_kernel()
    with bus(kernel.socket_path) as sender, bus(kernel.socket_path) as receiver:
        sent = [can.Message(arbitration_id=0x123, is_extended_id=False, data=bytes([i] * 8))
                for i in range(200)]
        for msg in sent:
            sender.send(msg, timeout=5)
        got = drain(receiver)
    assert [bytes(m.data) for m in got] == [bytes(m.data) for m in sent]
    ends = [round(m.timestamp * 1e6) for m in got]
    for previous, msg, end in zip(ends, got[1:], ends[1:], strict=False):
        assert end - previous >= INTERMISSION_BITS + frame_bits(msg)  # never overlapping


def test_filters_are_applied_in_the_kernel(start_kernel: KernelFactory) -> None:
    kernel = start_kernel()
    only = [{"can_id": 0x100, "can_mask": 0x7F0, "extended": False}]
    with bus(kernel.socket_path) as sender, bus(kernel.socket_path, can_filters=only) as rx:
        for can_id in (0x100, 0x10F, 0x200, 0x110):
            sender.send(can.Message(arbitration_id=can_id, is_extended_id=False, data=b"\x01"))
        sender.send(can.Message(arbitration_id=0x100, is_extended_id=True, data=b"\x02"))
        assert [m.arbitration_id for m in drain(rx)] == [0x100, 0x10F]


def test_own_messages_come_back_as_transmit_confirmations(start_kernel: KernelFactory) -> None:
    kernel = start_kernel()
    with bus(kernel.socket_path, receive_own_messages=True) as a, bus(kernel.socket_path) as b:
        a.send(can.Message(arbitration_id=0x42, is_extended_id=False, data=b"hi"))
        own, other = a.recv(5), b.recv(5)
        assert own is not None and other is not None
        assert (own.is_rx, other.is_rx) == (False, True)
        assert own.timestamp == other.timestamp > 0


def test_full_transmit_queue_blocks_then_raises(start_kernel: KernelFactory) -> None:
    # A timed participant is expected but never joins: bus time holds, nothing is sent.
    kernel = start_kernel(participants=1, tx_queue=4)
    with bus(kernel.socket_path) as sender:
        for i in range(4):
            sender.send(can.Message(arbitration_id=0x10, data=bytes([i])), timeout=0)
        with pytest.raises(TxQueueFullError, match="4 transmit slots") as caught:
            sender.send(can.Message(arbitration_id=0x10, data=b"\x04"), timeout=0.2)
        assert isinstance(caught.value, can.CanOperationError)


def test_notifier_and_detect_available_configs(
    start_kernel: KernelFactory, monkeypatch: pytest.MonkeyPatch
) -> None:
    kernel = start_kernel("left:1000000", "right:500000")
    monkeypatch.setenv("HIL_BENCH_SOCKET", str(kernel.socket_path))
    found = can.detect_available_configs("simcan")
    assert {c["channel"] for c in found} == {"left", "right"}
    with can.Bus(interface="simcan", channel="right") as rx, can.Bus(
        interface="simcan", channel="right"
    ) as tx:
        reader = can.BufferedReader()
        notifier = can.Notifier(rx, [reader])
        try:
            tx.send(can.Message(arbitration_id=0x7, is_extended_id=False, data=b"\x07"))
            msg = reader.get_message(5)
        finally:
            notifier.stop()
        assert msg is not None and msg.channel == "right"
        # 500 kbit/s, sent at bus time 0 on an idle line: its EOF ends 2 us per bit later.
        assert not msg.is_extended_id
        assert round(msg.timestamp * 1e6) == frame_bits(msg) * 2


def test_can_logger_captures_exactly_what_the_kernel_logged(
    start_kernel: KernelFactory, socket_dir: Path
) -> None:
    kernel_log, client_log = socket_dir / "kernel.log", socket_dir / "client.log"
    kernel = start_kernel(participants=2, until_ns=200_000 * US, log_path=kernel_log)
    logger = Child.python(
        "can.logger", ["-m", "can.logger", "-i", "simcan", "-c", "test.line", "-f",
                       str(client_log)],
        env={"HIL_BENCH_SOCKET": str(kernel.socket_path)},
    )
    try:
        logger.wait_for_line("Connected to", 30)
        senders = [
            ParticipantThread("a", kernel.socket_path,
                              periodic_sender("test.line", 0x101, 1000 * US, b"\x01\x02")),
            ParticipantThread("b", kernel.socket_path,
                              periodic_sender("test.line", 0x0FF, 3000 * US, bytes(8), 500)),
        ]
        for sender in senders:
            sender.join()
        kernel.wait(30)
    finally:
        logger.proc.send_signal(signal.SIGINT)
        logger.wait(30)

    def frames(path: Path) -> list[tuple[float, int, bytes, str]]:
        return [(m.timestamp, m.arbitration_id, bytes(m.data), m.channel)
                for m in can.LogReader(path)]

    expected = frames(kernel_log)
    assert len(expected) == 200 + 67  # 1 ms from 0, 3 ms from 0.5 ms, until 200 ms
    assert frames(client_log) == expected


SENDER = """
import sys, can
with can.Bus(interface="simcan", channel="test.line", socket=sys.argv[1]) as bus:
    for seq in range(int(sys.argv[2])):
        bus.send(can.Message(arbitration_id=0x100, is_extended_id=False,
                             data=seq.to_bytes(4, "big")))
"""


def test_a_sender_that_exits_at_once_loses_nothing(start_kernel: KernelFactory) -> None:
    # It exits with its transmit confirmations unread, so Linux resets the connection and
    # reports that before the frames it had sent: those must still be transmitted.
    kernel = start_kernel()
    count = 3000
    with bus(kernel.socket_path) as receiver:
        sender = Child.python("sender", ["-c", SENDER, str(kernel.socket_path), str(count)])
        assert sender.wait(60) == 0
        seqs = [int.from_bytes(m.data, "big") for m in drain(receiver, quiet_s=2.0)]
    assert seqs == list(range(count))


def test_can_viewer_shows_live_frames_in_a_terminal(start_kernel: KernelFactory) -> None:
    """python-can's curses viewer, run in a pseudo-terminal against a running kernel."""
    kernel = start_kernel()
    pid, fd = pty.fork()
    if pid == 0:  # the child: the viewer, in a terminal of its own
        os.environ.update(TERM="xterm", HIL_BENCH_SOCKET=str(kernel.socket_path))
        os.execv(sys.executable, [sys.executable, "-m", "can.viewer", "-i", "simcan",
                                  "-c", "test.line"])
    screen = b""
    try:
        with bus(kernel.socket_path) as sender:
            deadline = time.monotonic() + 20
            while b"DE AD BE EF" not in screen and time.monotonic() < deadline:
                sender.send(can.Message(arbitration_id=0x123, is_extended_id=False,
                                        data=b"\xde\xad\xbe\xef"))
                ready, _, _ = select.select([fd], [], [], 0.1)
                if ready:
                    screen += os.read(fd, 65536)
        os.write(fd, b"q")  # the viewer's own quit key
        _, status = os.waitpid(pid, 0)
    finally:
        with contextlib.suppress(ProcessLookupError, ChildProcessError):
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        os.close(fd)
    assert b"DE AD BE EF" in screen and b"123" in screen
    assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0
