"""``hil-bench bridge``: a kernel line joined to an external python-can bus, both ways.

The external bus is python-can's ``udp_multicast`` between processes: this machine's kernel has
no SocketCAN, so ``vcan0`` cannot be made; the bridge code is the same for any python-can bus
(``test_the_bridge_over_vcan`` runs it where vcan0 exists). The node outside the kernel is an
emulated board on ``hil-bench emulate --can A=udp_multicast:GROUP``, as a real board on an
adapter would be.
"""

from __future__ import annotations

import csv
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import can
import pytest

from bench.bus.server.launcher import KernelProcess
from hil_tests.conftest import KernelFactory

SAMPLER_ID = 0x181  # the sampler firmware's frame, every 4 ms
LINE_ID = 0x222


def group() -> str:
    return f"239.75.{os.getpid() % 250 + 1}.{random.randint(1, 250)}"


def start_bridge(kernel: KernelProcess, to: str, *extra: str) -> subprocess.Popen[str]:
    bridge = subprocess.Popen(
        [sys.executable, "-m", "bench", "bridge", "--line", "br", "--to", to, "--socket",
         str(kernel.socket_path), *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True)
    assert bridge.stdout is not None
    ready = bridge.stdout.readline()
    if not ready.startswith("hil-bench bridge: "):
        bridge.kill()
        pytest.fail(f"the bridge did not start: {ready}{bridge.communicate()[1]}")
    return bridge


def stop(bridge: subprocess.Popen[str]) -> tuple[int, str, str]:
    bridge.send_signal(signal.SIGTERM)
    out, err = bridge.communicate(timeout=30)
    return bridge.returncode, out, err


def collect(bus: can.BusABC, seconds: float) -> list[can.Message]:
    frames, end = [], time.monotonic() + seconds
    while time.monotonic() < end:
        msg = bus.recv(0.05)
        if msg is not None:
            frames.append(msg)
    return frames


@pytest.mark.realtime
def test_the_bridge_carries_a_node_outside_the_kernel_both_ways(
        start_kernel: KernelFactory, tmp_path: Path) -> None:
    kernel = start_kernel("br:500000", clock="realtime")
    channel = group()
    bridge = start_bridge(kernel, f"udp_multicast:{channel}", "--log", str(tmp_path / "x.csv"))
    try:
        with can.Bus(interface="simcan", channel="br", socket=str(kernel.socket_path)) as line, \
                can.Bus(interface="udp_multicast", channel=channel) as outside:
            board = subprocess.Popen(
                [sys.executable, "-m", "bench", "emulate", "--board", "f28335", "--firmware",
                 "sampler", "--name", "outside", "--can", f"A=udp_multicast:{channel}",
                 "--duration", "2", "--report", str(tmp_path / "outside.json")],
                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for k in range(10):  # from the line to the external bus, between the board's frames
                line.send(can.Message(arbitration_id=LINE_ID, is_extended_id=False, data=[k]))
            _, board_err = board.communicate(timeout=60)
            assert board.returncode == 0, board_err
            on_line = collect(line, 0.5)
            seen_outside = collect(outside, 0.2)
        code, out, err = stop(bridge)
    finally:
        if bridge.poll() is None:
            bridge.kill()
    assert code == 0, err
    sent = json.loads((tmp_path / "outside.json").read_text())["can"]["A"]["transmitted"]
    from_board = [m for m in on_line if m.arbitration_id == SAMPLER_ID]
    # every frame the outside board sent reached the line, once (no echo came back round)
    assert sent > 200 and len(from_board) == sent, (sent, len(from_board), out)
    echoed = [m for m in on_line if m.arbitration_id == LINE_ID]
    assert echoed == []  # the line's own frames never came back onto it
    assert [m.data[0] for m in seen_outside if m.arbitration_id == LINE_ID] == list(range(10))
    assert f"{sent} onto the line" in out and "10 frames to the external bus" in out
    with (tmp_path / "x.csv").open() as f:
        rows = list(csv.DictReader(f))
    onto = [r for r in rows if r["direction"] == "onto-line"]
    assert len(onto) == sent and len([r for r in rows if r["direction"] == "to-external"]) == 10
    # both clocks: host time is Unix time, bus time the kernel's (seconds from its start)
    assert abs(float(onto[0]["host_time_s"]) - time.time()) < 120
    assert 0 < float(onto[0]["bus_time_s"]) < 120


def test_a_filter_keeps_other_frames_on_their_side(start_kernel: KernelFactory) -> None:
    kernel = start_kernel("br:500000", clock="realtime")
    channel = group()
    bridge = start_bridge(kernel, f"udp_multicast:{channel}", "--filter", "0x100:0x700")
    try:
        with can.Bus(interface="simcan", channel="br", socket=str(kernel.socket_path)) as line, \
                can.Bus(interface="udp_multicast", channel=channel) as outside:
            for can_id in (0x101, 0x201, 0x102):
                line.send(can.Message(arbitration_id=can_id, is_extended_id=False, data=[1]))
            seen = [m.arbitration_id for m in collect(outside, 1.0)]
        code, out, _ = stop(bridge)
    finally:
        if bridge.poll() is None:
            bridge.kill()
    assert seen == [0x101, 0x102]
    assert code == 0 and "1 filtered out" in out


@pytest.mark.parametrize("args, message", [
    (["--to", "udp_multicast"], "give INTERFACE:CHANNEL"),
    (["--to", "nosuchinterface:x"], "cannot open python-can bus"),
    (["--to", "udp_multicast:239.75.0.1", "--filter", "0x100"], "write ID:MASK"),
])
def test_bridge_mistakes_are_one_clear_error(start_kernel: KernelFactory, args: list[str],
                                             message: str) -> None:
    kernel = start_kernel("br:500000", clock="realtime")
    done = subprocess.run([sys.executable, "-m", "bench", "bridge", "--line", "br", "--socket",
                           str(kernel.socket_path), *args], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr


def test_a_virtual_kernel_is_refused(start_kernel: KernelFactory) -> None:
    kernel = start_kernel("br:500000")
    done = subprocess.run([sys.executable, "-m", "bench", "bridge", "--line", "br", "--to",
                           "udp_multicast:239.75.0.1", "--socket", str(kernel.socket_path)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "needs a kernel in --clock realtime" in done.stderr


@pytest.mark.vcan
@pytest.mark.skipif(not Path("/sys/class/net/vcan0").exists(),
                    reason="needs a vcan0 interface; this machine's kernel has no SocketCAN "
                           "(CONFIG_CAN is not set); the udp_multicast tests cover the same code")
def test_the_bridge_over_vcan(start_kernel: KernelFactory) -> None:
    kernel = start_kernel("br:500000", clock="realtime")
    bridge = start_bridge(kernel, "socketcan:vcan0")
    try:
        with can.Bus(interface="simcan", channel="br", socket=str(kernel.socket_path)) as line, \
                can.Bus(interface="socketcan", channel="vcan0") as outside:
            outside.send(can.Message(arbitration_id=0x55, is_extended_id=False, data=[5]))
            got = [m for m in collect(line, 0.5) if m.arbitration_id == 0x55]
        code, _, err = stop(bridge)
    finally:
        if bridge.poll() is None:
            bridge.kill()
    assert code == 0, err
    assert len(got) == 1


class _EndedLine:
    """A line whose run is over (``ended``), or not: its send fails as simcan's does then."""

    def __init__(self, ended: str | None) -> None:
        self.ended = ended

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        raise can.CanOperationError("simcan line x: end time reached")


def test_a_frame_from_outside_after_the_lines_run_ended_is_not_the_bridges_failure() -> None:
    """A system's bridge (bench/systems/bridged.py) hears the bus until it stops; a frame
    that comes once the kernel's run is over is dropped and counted, not an error that fails
    the run; the same failure while the line runs is one."""
    from bench.bridge import Bridge

    with can.Bus(interface="virtual", channel="ended-test") as external:
        msg = can.Message(arbitration_id=0x123, data=b"\x01", is_extended_id=False)
        bridge = Bridge(_EndedLine("end time reached"), external)  # type: ignore[arg-type]
        bridge.from_external(msg)
        assert bridge.counts["after_end"] == 1 and bridge.counts["to_line"] == 0
        running = Bridge(_EndedLine(None), external)  # type: ignore[arg-type]
        with pytest.raises(can.CanOperationError):
            running.from_external(msg)
