"""``hil-bench gui`` reads the telemetry with pyserial, unchanged, from the bench's simserial://
link and from the pty of ``hil-bench serial-pty`` while a KNEE run goes on: exactly the frames
the host's own serial log holds."""

from __future__ import annotations

import csv
import itertools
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
from bench.systems.knee.system import KneeRun, KneeSetup, run_knee
from bench.systems.request import RunRequest

pytestmark = pytest.mark.timeout(180)


@contextmanager
def realtime_walk(tmp_path: Path, duration_s: float) -> Iterator[tuple[Path, dict[str, KneeRun]]]:
    """A KNEE walk in real time on a socket others can attach to; its run once it ended."""
    socket = tmp_path / "kernel.sock"
    result: dict[str, KneeRun] = {}

    def run() -> None:
        result["run"] = run_knee(KneeSetup("walk", duration_s=duration_s, clock="realtime"),
                                 RunRequest(tmp_path, socket=socket))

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


def last_seq(out: Path) -> int | None:
    """The sequence number of the CSV's last whole row (None before the first)."""
    rows = list(csv.DictReader(out.open())) if out.exists() else []
    try:
        return int(rows[-1]["seq"]) if rows and rows[-1].get("seq") else None
    except ValueError:  # a row being written
        return None


def assert_same_frames_to_the_end(out: Path, run: KneeRun, at_least: int) -> None:
    samples, _ = run.telemetry()
    host_seqs = [s.seq for _, s in samples]
    seqs = [int(r["seq"]) for r in csv.DictReader(out.open())]
    assert len(seqs) >= at_least  # it joined early in the run
    assert seqs == host_seqs[-len(seqs):]  # the same frames, none lost, to the end


def test_gui_on_simserial_gets_every_frame_of_a_realtime_run(tmp_path):
    out = tmp_path / "gui.csv"
    # 6 s, so that the reader's own start-up (about a second, more on a loaded machine) leaves
    # it well over the 3 s of frames checked
    with realtime_walk(tmp_path, 6.0) as (socket, result):
        done = gui(f"simserial://gui?socket={socket}", out, "--record",
                   str(tmp_path / "gui.rrd"), "--duration", "20")
    assert done.returncode == 0, done.stderr
    assert "CRC errors" in done.stderr and "0 CRC errors" in done.stderr
    assert_same_frames_to_the_end(out, result["run"], at_least=300)
    assert (tmp_path / "gui.rrd").stat().st_size > 1000


def test_gui_on_the_pty_of_serial_pty_gets_every_frame(tmp_path):
    """The path of a real COM port: a tty device, read by pyserial's POSIX backend."""
    out = tmp_path / "gui.csv"
    with realtime_walk(tmp_path, 8.0) as (socket, result):  # two processes start on the way
        bridge = Child.python("serial-pty", ["-m", "bench", "serial-pty", "--link", "gui",
                                             "--socket", str(socket)])
        try:
            pty = bridge.wait_for_line(READY_PREFIX, 30).removeprefix(READY_PREFIX).split()[0]
            # the pty stays open after the run: read until the run has ended (however slowly
            # a loaded machine ran it), then stop the reader as a user would, with SIGTERM
            reader = subprocess.Popen([sys.executable, "-m", "bench", "gui", pty, "-o",
                                       str(out), "--duration", "120"],
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            deadline = time.monotonic() + 90
            while "run" not in result and time.monotonic() < deadline:
                time.sleep(0.1)
            # the last frames through the pty: until the reader's CSV (written row by row)
            # ends with the host's last frame, or 30 s
            last = result["run"].telemetry()[0][-1][1].seq if "run" in result else None
            deadline = time.monotonic() + 30
            while last_seq(out) != last and time.monotonic() < deadline:
                time.sleep(0.05)
            reader.terminate()
            _, stderr = reader.communicate(timeout=30)
        finally:
            bridge.stop()
    assert reader.returncode == 0, stderr
    assert "0 CRC errors" in stderr
    assert_same_frames_to_the_end(out, result["run"], at_least=300)


def test_gui_on_a_port_that_does_not_exist_is_one_error(tmp_path):
    done = subprocess.run([sys.executable, "-m", "bench", "gui", str(tmp_path / "ttyNONE")],
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "error" in done.stderr


def test_pyserial_miniterm_on_the_pty_reads_the_telemetry(tmp_path):
    """A terminal program a user already has, on the pty of ``hil-bench serial-pty``: pyserial's
    miniterm, raw, one byte per character both ways (latin-1), its keyboard a pty of its own
    (it needs a terminal); what it prints is the telemetry, frame for frame with valid CRCs."""
    import os
    import pty

    from firmware_emulators.firmware.knee.telemetry import StreamDecoder

    with realtime_walk(tmp_path, 6.0) as (socket, _):
        bridge = Child.python("serial-pty", ["-m", "bench", "serial-pty", "--link", "gui",
                                             "--socket", str(socket)])
        keyboard, keyboard_tty = pty.openpty()
        try:
            port = bridge.wait_for_line(READY_PREFIX, 30).removeprefix(READY_PREFIX).split()[0]
            term = subprocess.Popen(
                [sys.executable, "-m", "serial.tools.miniterm", "--raw", "--encoding",
                 "latin-1", "--quiet", port, "115200"], stdin=keyboard_tty,
                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
            # decode what miniterm prints as it prints it (in the encoding it was given), and
            # stop it as a user would once 100 frames are in, or after 30 s
            decoder, frames = StreamDecoder(), []
            assert term.stdout is not None
            reader = threading.Thread(target=lambda: [
                frames.extend(decoder.feed(chunk))
                for chunk in iter(lambda: term.stdout.read1(4096), b"")])  # type: ignore[union-attr]
            reader.start()
            deadline = time.monotonic() + 30
            while len(frames) < 100 and time.monotonic() < deadline and term.poll() is None:
                time.sleep(0.05)
            os.write(keyboard, b"\x1d")  # Ctrl-], miniterm's exit key
            term.wait(timeout=30)
            reader.join(30)
            err = term.stderr.read() if term.stderr is not None else b""
        finally:
            os.close(keyboard)
            os.close(keyboard_tty)
            bridge.stop()
    assert term.returncode == 0, err
    counters = decoder.counters()
    assert len(frames) >= 100, counters  # the GUI link's 100 Hz through the pty
    assert counters["crc_errors"] == 0 and counters["gaps"] == 0, counters
    seqs = [f.seq for f in frames]
    assert all((b - a) % 65536 == 1 for a, b in itertools.pairwise(seqs)), seqs[:20]
