"""Serial links: byte timing at the baud rate, pyserial on simserial:// and on a pty, and the
SCI's 16-level FIFOs with overrun and framing errors."""

from __future__ import annotations

import itertools

import pytest
import serial

import bench  # noqa: F401 - registers simserial://
from bench.bus.client.participant import Participant, SerialEndpoint, TxQueueFullError
from bench.cli.serial_pty_cmd import READY_PREFIX
from bench.procs import Child
from firmware_emulators.boards import F28335, Board
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread

BYTE_NS = 86_806  # 10 bits at 115200 baud, rounded to the nanosecond
BURST = bytes(range(0x20, 0x60))  # 64 bytes


@pytest.mark.parametrize("clock", ["virtual", "realtime"])
def test_a_burst_takes_its_bytes_time_and_reaches_pyserial_and_a_pty(
    start_kernel: KernelFactory, clock: str
) -> None:
    kernel = start_kernel(participants=2, until_ns=20_000 * US, serial=["gui:115200"],
                          clock=clock)
    sock = str(kernel.socket_path)
    bridge = Child.python("serial-pty", ["-m", "bench", "serial-pty", "--link", "gui",
                                         "--socket", sock])
    try:
        pty_path = bridge.wait_for_line(READY_PREFIX, 30)[len(READY_PREFIX):].split()[0]
        with serial.serial_for_url(f"simserial://gui?socket={sock}", timeout=10) as url_port, \
                serial.Serial(pty_path, timeout=10) as pty_port:
            got: list[tuple[int, int]] = []

            def board(node: Participant) -> None:
                uart = node.serial("gui")
                node.call_at(1000 * US, lambda: uart.write(BURST))

            def listener(node: Participant) -> None:
                node.serial("gui").on_byte = lambda t, b: got.append((t, b))

            threads = [ParticipantThread("board", kernel.socket_path, board),
                       ParticipantThread("listener", kernel.socket_path, listener)]
            for thread in threads:
                thread.join()
            assert url_port.read(64) == BURST
            assert pty_port.read(64) == BURST
    finally:
        bridge.stop()
    assert bytes(b for _, b in got) == BURST
    ends = [t for t, _ in got]
    # back to back at the baud rate, each byte 86.8 us after the one before
    assert [b - a for a, b in itertools.pairwise(ends)] == [BYTE_NS] * 63
    if clock == "virtual":
        assert ends[0] == 1000 * US + BYTE_NS  # written at 1 ms, exactly
    else:  # at 1 ms if the board's step yielded before the first stop bit, else when it did
        assert 1000 * US + BYTE_NS <= ends[0] < 10_000 * US
    assert kernel.report()["serial"] == {"gui": {"baud": 115200, "bytes": 64}}


def test_host_writes_reach_the_board_through_pyserial(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=1, until_ns=50_000 * US, serial=["gui:115200"])
    sock = str(kernel.socket_path)
    received: list[tuple[int, int]] = []
    with serial.serial_for_url(f"simserial://gui?socket={sock}", timeout=10) as host:
        host.write(b"start\n")  # before bus time starts: leaves at t = 0

        def board(node: Participant) -> None:
            node.serial("gui").on_byte = lambda t, b: received.append((t, b))

        ParticipantThread("board", kernel.socket_path, board).join()
    assert bytes(b for _, b in received) == b"start\n"
    assert [t for t, _ in received] == [(k + 1) * BYTE_NS for k in range(6)]


def test_sci_fifos_overrun_and_framing_errors(start_kernel: KernelFactory) -> None:
    kernel = start_kernel(participants=2, until_ns=10_000 * US, serial=["gui:115200"])
    boards: list[Board] = []
    host_side: list[SerialEndpoint] = []

    def board(node: Participant) -> None:
        hardware = Board(F28335, node, {}, sci_links={"A": "gui"})
        sci = hardware.sci("A")
        # A 64-byte message: only 16 fit the transmit FIFO at once.
        node.call_at(0, lambda: accepted.append(sci.write(BURST)))
        boards.append(hardware)

    def host(node: Participant) -> None:
        uart = node.serial("gui")
        host_side.append(uart)
        node.call_at(0, lambda: uart.write(bytes(40)))  # the board never reads: overrun

    accepted: list[int] = []
    threads = [ParticipantThread("board", kernel.socket_path, board),
               ParticipantThread("host", kernel.socket_path, host)]
    for thread in threads:
        thread.join()
    sci = boards[0].sci("A")
    assert accepted == [16]
    report = sci.report()
    assert (sci.rx_level, report["overruns"], report["framing_errors"]) == (16, 24, 0)
    assert [b for _, b in host_side[0].received] == list(BURST[:16])

    sci.configure(9600)  # a wrong baud rate garbles every byte
    assert sci.endpoint.on_byte is not None
    sci.endpoint.on_byte(0, 0x55)
    assert sci.report()["framing_errors"] == 1 and sci.rx_level == 16
    assert sci.read() == bytes(16)  # what the host sent first, whole


def test_a_pty_nobody_reads_drops_and_counts_instead_of_blocking(
        start_kernel: KernelFactory) -> None:
    """40 kB into a pty whose reader comes late: what its buffer holds arrives in order, the
    rest is dropped and counted, and the bridge never stops serving the link."""
    payload = bytes(range(256)) * 160
    kernel = start_kernel(participants=1, until_ns=4_000_000 * US, serial=["gui:115200"])
    sock = str(kernel.socket_path)
    bridge = Child.python("serial-pty", ["-m", "bench", "serial-pty", "--link", "gui",
                                         "--socket", sock])
    try:
        pty_path = bridge.wait_for_line(READY_PREFIX, 30)[len(READY_PREFIX):].split()[0]
        with serial.Serial(pty_path, timeout=1) as late_reader:

            def board(node: Participant) -> None:  # 64 bytes every 64 byte times
                uart = node.serial("gui")
                for k in range(0, len(payload), 64):
                    node.call_at(1000 * US + k * BYTE_NS,
                                 lambda k=k: uart.write(payload[k:k + 64]))

            ParticipantThread("board", kernel.socket_path, board).join()
            bridge.wait_for_line("serial link gui: ", 30)  # the run ended, the bridge saw it
            held = late_reader.read(len(payload))
    finally:
        code = bridge.stop()
    assert code == 0, bridge.output
    assert " bytes dropped" in bridge.output, (len(held), bridge.output)
    dropped = int(bridge.output.split(" bytes dropped")[0].rsplit(" ", 1)[-1])
    assert 0 < len(held) < len(payload) and len(held) + dropped == len(payload)
    assert held == payload[:len(held)]


def test_more_bytes_than_the_transmit_queue_is_refused_at_the_writer(
        start_kernel: KernelFactory) -> None:
    """As for a CAN port: the writer learns it at once, the kernel never sees the excess."""
    kernel = start_kernel(participants=1, until_ns=10_000 * US, serial=["gui:115200"])
    node = Participant("writer", kernel.socket_path)
    try:
        uart = node.serial("gui")
        uart.write(bytes(60))
        with pytest.raises(TxQueueFullError, match="4 of its 64 transmit slots free"):
            uart.write(bytes(5))
        uart.write(bytes(4))
        assert uart.free == 0
        assert node.run() == "end time reached"
    finally:
        node.close()
    kernel.wait(10)
    assert kernel.report()["serial"]["gui"]["bytes"] == 64
