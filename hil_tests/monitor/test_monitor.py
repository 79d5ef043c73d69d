"""``hil-bench monitor``: its numbers against the timing report of the same PALExo run, and
the command in snapshot mode on a live kernel."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import can
import pytest

from bench.monitor.stats import BusMonitor
from bench.monitor.table import render
from bench.systems.palexo.system import Setup, run_network
from bench.systems.palexo.timing import SETTLE_S, read_log, timing_report
from firmware_emulators.firmware.palexo.network import LINES, database, require_dbc
from firmware_emulators.periodic_node import __file__ as periodic_node_file
from hil_tests.conftest import KernelFactory
from hil_tests.reference_wire import reference_frame_bits

INTERMISSION_BITS = 3  # ISO 11898-1: the recessive bits between EOF and the next SOF


@pytest.mark.slow
def test_monitor_agrees_with_the_timing_report(tmp_path: Path) -> None:
    monitor = BusMonitor({line: database(line) for line in LINES.values()}, since_s=SETTLE_S)
    run = run_network(Setup("friction", "friction_test", "pid", duration_s=2.0), tmp_path,
                      observers=[monitor])
    frames = read_log(run.log_path)
    report = timing_report(frames, run.boards, run.kernel, 2.0)
    snapshot = monitor.snapshot()
    for line in LINES.values():
        seen, expected = snapshot[line], report["lines"][line]
        assert seen["frames"] == expected["frames"]
        assert seen["error_frames"] == expected["error_frames"] == 0
        # the monitor spans its first frame's end to its last one's (the bits of the frames
        # after the first), the report its whole window (every frame ending in it)
        span = 2.0 - SETTLE_S
        settled = frames[line].within(SETTLE_S)
        first = can.Message(arbitration_id=int(settled.can_ids[0]), is_extended_id=False,
                            data=settled.data(0))
        first_percent = 100 * (reference_frame_bits(first) + INTERMISSION_BITS) / 1e6 / span
        assert seen["load_percent"] * seen["span_s"] / span + first_percent == pytest.approx(
            expected["load_percent"], abs=1e-3)
        for name, row in seen["messages"].items():
            want = expected["messages"][name]
            assert row["count"] == want["count"], name
            if "period_mean_ms" in want:
                assert row["period_mean_ms"] == pytest.approx(want["period_mean_ms"], abs=1e-6)
                assert row["jitter_p99_us"] == pytest.approx(want["jitter_p99_us"], abs=0.01)
            assert not row["violations"], (name, row["violations"])
        info = seen["messages"]["Info_InfoL" if line == LINES["L"] else "Info_InfoR"]
        assert info["rate_hz"] == pytest.approx(1000 / info["period_mean_ms"], rel=1e-9)
        assert info["rate_hz"] == pytest.approx(250.0, rel=1e-3)  # arrival jitter only
    text = render(snapshot)
    assert text.renderables  # one table per line


def test_monitor_command_snapshot_on_a_live_kernel(start_kernel: KernelFactory,
                                                   tmp_path: Path) -> None:
    kernel = start_kernel("palexo.left:1000000", clock="realtime")
    env = {**os.environ, "HIL_BENCH_SOCKET": str(kernel.socket_path)}
    # a second node from the start, so the sender's frames are acknowledged before the
    # monitor has attached (a lone node gets no ACK, fills its queue and gives up)
    listener = can.Bus(interface="simcan", channel="palexo.left",
                       socket=str(kernel.socket_path), quiet_end=True)
    drain = can.Notifier(listener, [], timeout=0.1)  # read what it receives, keep nothing
    sender = subprocess.Popen(
        [sys.executable, periodic_node_file, "--name", "n1", "--line", "palexo.left",
         "--ids", "0x120,0x7AB", "--seed", "1"], env=env, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL)
    try:
        out = subprocess.run(
            [sys.executable, "-m", "bench", "monitor", "--dbc", str(require_dbc(LINES["L"])),
             "--channel", "palexo.left", "--snapshot", "3", "--format", "json"],
            env=env, capture_output=True, text=True, timeout=60)
        table = subprocess.run(  # the table, piped: as wide as its columns (it was 10,000)
            [sys.executable, "-m", "bench", "monitor", "--dbc", str(require_dbc(LINES["L"])),
             "--channel", "palexo.left", "--snapshot", "1"],
            env={k: v for k, v in env.items() if k != "COLUMNS"}, capture_output=True,
            text=True, timeout=60)
    finally:
        sender.terminate()
        sender.wait(timeout=10)
        drain.stop(timeout=5)
        listener.shutdown()
    assert out.returncode == 0, out.stderr
    assert table.returncode == 0 and "Angle_AngleL1" in table.stdout, table.stderr
    assert max(map(len, table.stdout.splitlines())) < 300
    line = json.loads(out.stdout)["palexo.left"]
    # 2 frames per 4 ms while both run: how many depends on how fast both start (wall time)
    assert line["frames"] > 100
    angle = line["messages"]["Angle_AngleL1"]
    assert angle["rate_hz"] == pytest.approx(250, rel=0.1)  # real time: a loose bound
    assert "0x7AB" in line["unknown"]  # an ID the DBC does not know is shown as such
    assert angle["violations"]  # random payloads: the checker says so (checksum, counter)


def test_monitor_command_errors(tmp_path: Path) -> None:
    dbc = Path(__file__).resolve().parents[2] / "dbc" / "palexo_left.dbc"
    out = subprocess.run([sys.executable, "-m", "bench", "monitor", "--dbc", f"a={dbc}",
                          "--channel", "palexo.left", "--snapshot", "1"],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "no --channel names" in out.stderr
    out = subprocess.run([sys.executable, "-m", "bench", "monitor", "--dbc", "a=x.dbc",
                          "--channel", "a", "--snapshot", "1"],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and out.stderr == (
        "hil-bench monitor: error: no DBC file at x.dbc (the bench's own go by name alone: "
        "demo.dbc, knee_exo.dbc, palexo_left.dbc, palexo_right.dbc, transparent_exo.dbc)\n")


def test_back_to_back_frames_read_as_a_full_line_not_more() -> None:
    """The span runs from the first frame's end to the last one's: the first frame's bits lie
    before it (counted, they made 20 back-to-back frames read 105.26 %)."""
    from firmware_emulators.firmware.palexo.network import LINES, database

    db = database(LINES["L"])
    spec = db.get_message_by_name("Angle_AngleL1")
    frame = can.Message(arbitration_id=spec.frame_id, is_extended_id=False,
                        data=bytes(spec.length))
    slot = (reference_frame_bits(frame) + INTERMISSION_BITS) / 1e6  # s at 1 Mbit/s
    monitor = BusMonitor({"palexo.left": db})
    for k in range(20):
        monitor.on_message_received(can.Message(
            timestamp=k * slot, arbitration_id=frame.arbitration_id, is_extended_id=False,
            data=frame.data, channel="palexo.left"))
    assert monitor.snapshot()["palexo.left"]["load_percent"] == pytest.approx(100.0)


class Slow(can.Listener):
    """A listener slower than the run: 0.5 ms a frame, so the Notifier is still seconds behind
    when the kernel ends (it waits for no observer)."""

    def __init__(self) -> None:
        self.count = 0

    def on_message_received(self, msg: can.Message) -> None:
        import time

        time.sleep(0.0005)
        self.count += 1


@pytest.mark.slow
def test_a_listener_slower_than_the_run_is_still_handed_every_frame(tmp_path: Path) -> None:
    slow = Slow()
    run = run_network(Setup("friction", "friction_test", "pid", duration_s=2.0), tmp_path,
                      observers=[slow])
    frames = read_log(run.log_path)
    assert slow.count == sum(len(frames[line]) for line in LINES.values())
