"""``hil-bench gui`` reads the telemetry with pyserial, unchanged, from the bench's simserial://
link and from the pty of ``hil-bench serial-pty`` while a KNEE run goes on: exactly the frames
the host's own serial log holds."""

from __future__ import annotations

import csv
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from bench.cli.serial_pty_cmd import READY_PREFIX
from bench.procs import Child
from bench.scenarios.knee_system import KneeRun, KneeSetup, run_knee

pytestmark = pytest.mark.timeout(180)


@contextmanager
def realtime_walk(tmp_path: Path, duration_s: float) -> Iterator[tuple[Path, dict[str, KneeRun]]]:
    """A KNEE walk in real time on a socket others can attach to; its run once it ended."""
    socket = tmp_path / "kernel.sock"
    result: dict[str, KneeRun] = {}

    def run() -> None:
        result["run"] = run_knee(KneeSetup("walk", duration_s=duration_s, clock="realtime"),
                                 tmp_path, socket=socket)

    runner = threading.Thread(target=run)
    runner.start()
    try:
        deadline = time.monotonic() + 30
        while not socket.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        yield socket, result
    finally:
        runner.join(timeout=60)


def gui(port: str, out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bench", "gui", port, "-o", str(out), *extra],
                          capture_output=True, text=True, timeout=60)


def assert_same_frames_to_the_end(out: Path, run: KneeRun, at_least: int) -> None:
    samples, _ = run.telemetry()
    host_seqs = [s.seq for _, s in samples]
    seqs = [int(r["seq"]) for r in csv.DictReader(out.open())]
    assert len(seqs) >= at_least  # it joined early in the run
    assert seqs == host_seqs[-len(seqs):]  # the same frames, none lost, to the end


def test_gui_on_simserial_gets_every_frame_of_a_realtime_run(tmp_path):
    out = tmp_path / "gui.csv"
    with realtime_walk(tmp_path, 4.0) as (socket, result):
        done = gui(f"simserial://gui?socket={socket}", out, "--record",
                   str(tmp_path / "gui.rrd"), "--duration", "20")
    assert done.returncode == 0, done.stderr
    assert "CRC errors" in done.stderr and "0 CRC errors" in done.stderr
    assert_same_frames_to_the_end(out, result["run"], at_least=300)
    assert (tmp_path / "gui.rrd").stat().st_size > 1000


def test_gui_on_the_pty_of_serial_pty_gets_every_frame(tmp_path):
    """The path of a real COM port: a tty device, read by pyserial's POSIX backend."""
    out = tmp_path / "gui.csv"
    with realtime_walk(tmp_path, 6.0) as (socket, result):  # two processes start on the way
        bridge = Child.python("serial-pty", ["-m", "bench", "serial-pty", "--link", "gui",
                                             "--socket", str(socket)])
        try:
            pty = bridge.wait_for_line(READY_PREFIX, 30).removeprefix(READY_PREFIX).split()[0]
            done = gui(pty, out, "--duration", "10")
        finally:
            bridge.stop()
    assert done.returncode == 0, done.stderr
    assert "0 CRC errors" in done.stderr
    assert_same_frames_to_the_end(out, result["run"], at_least=300)


def test_gui_on_a_port_that_does_not_exist_is_one_error(tmp_path):
    done = subprocess.run([sys.executable, "-m", "bench", "gui", str(tmp_path / "ttyNONE")],
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "error" in done.stderr
