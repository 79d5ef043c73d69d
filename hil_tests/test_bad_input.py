"""Bad input gets one clear error, nothing hangs, and the rest of the network lives on."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import can
import pytest

from bench.bus import protocol as p
from bench.errors import FrameFormatError, KernelUnreachableError, UnknownLineError
from bench.procs import Child
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import drain

NODE = "firmware_emulators.periodic_node"


def node(name: str, ids: str, sock: Path, seed: int = 1) -> Child:
    return Child.python(name, ["-m", NODE, "--name", name, "--line", "test.line", "--ids", ids,
                               "--seed", str(seed), "--socket", str(sock)])


def test_unknown_line_lists_the_lines_that_exist(start_kernel: KernelFactory) -> None:
    kernel = start_kernel("palexo.left:1000000", "palexo.right:1000000")
    with pytest.raises(UnknownLineError, match=r"'palexo\.middle'.*palexo\.left, palexo\.right"):
        can.Bus(interface="simcan", channel="palexo.middle", socket=str(kernel.socket_path))


def test_unreachable_kernel_says_where_it_looked_and_how_to_start_one(tmp_path: Path) -> None:
    missing = tmp_path / "nobody.sock"
    with pytest.raises(KernelUnreachableError, match=f"{missing}.*hil-bench bus --line") as err:
        can.Bus(interface="simcan", channel="x", socket=str(missing))
    assert isinstance(err.value, can.CanInitializationError)


@pytest.mark.parametrize(
    ("msg", "needle"),
    [
        (can.Message(arbitration_id=1, is_fd=True, data=bytes(12)), "CAN FD"),
        (can.Message(arbitration_id=1, dlc=9, data=bytes(8), check=False), "DLC 9"),
    ],
)
def test_frames_classic_can_cannot_carry_are_refused(
    start_kernel: KernelFactory, msg: can.Message, needle: str
) -> None:
    kernel = start_kernel()
    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)) as bus:
        with pytest.raises(FrameFormatError, match=needle):
            bus.send(msg)
        bus.send(can.Message(arbitration_id=1, is_extended_id=False, data=b"ok"))  # still fine


def test_a_participant_killed_mid_run_is_reported_and_the_rest_go_on(
    start_kernel: KernelFactory,
) -> None:
    kernel = start_kernel(participants=3, until_ns=1_000_000_000)
    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)) as bus:
        nodes = [node(f"node-{i}", f"0x10{i}", kernel.socket_path, i) for i in range(3)]
        try:
            while (msg := bus.recv(30)) is not None and msg.timestamp < 0.3:
                pass
            os.kill(nodes[1].pid, signal.SIGKILL)
            kernel.wait(60)
            late = {m.arbitration_id for m in drain(bus) if m.timestamp > 0.9}
        finally:
            for child in nodes:
                child.stop()
    assert late == {0x100, 0x102}
    report = kernel.report()
    [gone] = report["departures"]
    assert gone["name"] == "node-1" and 0.3 <= gone["bus_time_s"] < 0.4
    assert report["ended"] == "end time reached"
    assert "'node-1'" in kernel.output and "left at bus time" in kernel.output


def test_a_participant_that_stops_yielding_is_named_by_the_watchdog(
    start_kernel: KernelFactory,
) -> None:
    kernel = start_kernel(participants=2, until_ns=500_000_000, watchdog_s=1.0)
    stuck, healthy = node("stuck", "0x100", kernel.socket_path), node("ok", "0x101",
                                                                       kernel.socket_path)
    try:
        with can.Bus(interface="simcan", channel="test.line",
                     socket=str(kernel.socket_path)) as bus:
            assert bus.recv(30) is not None  # the run has started
            os.kill(stuck.pid, signal.SIGSTOP)
            kernel.wait(60)
    finally:
        os.kill(stuck.pid, signal.SIGKILL)
        stuck.stop()
        healthy.stop()
    [gone] = kernel.report()["departures"]
    assert gone["name"] == "stuck" and "watchdog" in gone["reason"]
    assert kernel.report()["ended"] == "end time reached"


@pytest.mark.parametrize(
    "garbage",
    [
        b"\xff\x00\x01garbage",  # unknown packet type
        bytes((p.HELLO,)) + b"\x01",  # HELLO too short
        bytes((p.HELLO,)) + p.HELLO_BODY.pack(99, 0) + b"x",  # wrong protocol version
        bytes((p.SEND,)) + bytes(24),  # a frame before HELLO
    ],
)
def test_garbage_on_the_socket_drops_only_that_connection(
    start_kernel: KernelFactory, garbage: bytes
) -> None:
    kernel = start_kernel()
    with can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)) as a, \
            can.Bus(interface="simcan", channel="test.line", socket=str(kernel.socket_path)) as b:
        raw = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        raw.connect(str(kernel.socket_path))
        raw.settimeout(10)
        raw.send(garbage)
        reply = raw.recv(4096)  # the kernel hangs up (maybe after an ERROR packet)
        while reply:
            reply = raw.recv(4096)
        raw.close()
        a.send(can.Message(arbitration_id=0x55, is_extended_id=False, data=b"alive"))
        got = b.recv(10)
        assert got is not None and bytes(got.data) == b"alive"
    kernel.stop()
    assert "protocol error" in kernel.output


GOOD = p.pack_record(0, p.NOW, 0x100, 0, 1, bytes(8))


@pytest.mark.parametrize(
    ("records", "needle"),
    [
        (p.pack_record(0, p.NOW, 0x800, 0, 9, bytes(8)), "invalid frame"),  # 12-bit, DLC 9
        (GOOD + p.pack_record(0, p.NOW, 0x7FF, 0, 9, bytes(8)), "invalid frame"),  # DLC 9
        (GOOD + p.pack_record(0, p.NOW, 0x10, 0x40, 1, bytes(8)), "invalid frame"),  # a flag
        (GOOD + p.pack_record(3, p.NOW, 0x10, 0, 1, bytes(8)), "which it has not opened"),
        (GOOD * 65, "more than 64 frames in its transmit queue"),
        (GOOD + bytes(5), "not a multiple of 24"),
        (GOOD + p.pack_record(p.SIGNAL_LINE, p.NOW, 0, 0, 8, bytes(8)),
         "publishes signal index 0, which it has not opened"),
    ],
)
def test_bad_frames_from_a_participant_drop_it(start_kernel: KernelFactory, records: bytes,
                                               needle: str) -> None:
    """Each bad record, alone or after good frames in the same packet (those are taken in C,
    the rest in Python), is one protocol error that drops that participant."""
    kernel = start_kernel(tx_queue=64)
    raw = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    raw.connect(str(kernel.socket_path))
    raw.settimeout(10)
    raw.send(bytes((p.HELLO,)) + p.HELLO_BODY.pack(p.VERSION, 0) + b"raw")
    assert raw.recv(4096)[0] == p.WELCOME
    raw.send(bytes((p.OPEN,)) + p.OPEN_BODY.pack(0) + b"test.line")
    assert raw.recv(4096)[0] == p.OPENED
    raw.send(bytes((p.SEND,)) + records)
    while raw.recv(4096):  # (maybe its own frames' confirmations first)
        pass
    raw.close()
    kernel.stop()
    assert needle in kernel.output


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["bus", "--line", "left:fast"], "bitrate 'fast' is not a whole number"),
        (["bus", "--line", "left:2000000"], "outside classic CAN"),
        (["bus", "--line", "a", "--line", "a"], "given twice: a"),
        (["bus", "--line", "a", "--serial", "a:9600"], "given twice: a"),
        (["bus", "--line", "a", "--serial", "gui:fast"], "baud 'fast'"),
        (["bus", "--line", "bad name!"], "line name 'bad name!'"),
        (["bus", "--line", "a", "--clock", "fast"], "invalid choice: 'fast'"),
        (["bus"], "--line"),
    ],
)
def test_cli_mistakes_give_one_line_and_exit_2(args: list[str], needle: str) -> None:
    done = subprocess.run([sys.executable, "-m", "bench", *args], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 2
    assert needle in done.stderr
    assert "Traceback" not in done.stderr


def test_socket_in_a_shared_directory_is_refused(tmp_path: Path) -> None:
    shared = tmp_path / "shared"
    shared.mkdir(mode=0o777)
    os.chmod(shared, 0o777)
    done = subprocess.run(
        [sys.executable, "-m", "bench", "bus", "--line", "a", "--socket", str(shared / "k.sock")],
        capture_output=True, text=True, timeout=60,
    )
    assert done.returncode == 2 and "only you can open" in done.stderr


def test_a_second_kernel_on_the_same_socket_is_refused(start_kernel: KernelFactory) -> None:
    kernel = start_kernel()
    done = subprocess.run(
        [sys.executable, "-m", "bench", "bus", "--line", "a", "--socket", str(kernel.socket_path)],
        capture_output=True, text=True, timeout=60,
    )
    assert done.returncode == 2 and "already listening" in done.stderr


def test_a_node_started_without_a_kernel_says_so_in_one_line(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", NODE, "--name", "n", "--line", "x", "--ids", "0x1",
         "--socket", str(tmp_path / "none.sock")], capture_output=True, text=True, timeout=60,
    )
    assert done.returncode == 2
    assert "no hil-bench kernel at" in done.stderr and "Traceback" not in done.stderr
