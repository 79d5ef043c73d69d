"""``hil-bench gui`` reads the telemetry with pyserial from the bench's simserial:// link while
a KNEE run goes on, exactly the frames the host's own serial log holds."""

from __future__ import annotations

import csv
import subprocess
import sys
import threading

import pytest

from bench.scenarios.knee_system import KneeSetup, run_knee

pytestmark = pytest.mark.timeout(180)


def test_gui_on_simserial_gets_every_frame_of_a_realtime_run(tmp_path):
    socket = tmp_path / "kernel.sock"
    result = {}

    def run() -> None:
        result["run"] = run_knee(KneeSetup("walk", duration_s=4.0, clock="realtime"), tmp_path,
                                 socket=socket)

    runner = threading.Thread(target=run)
    runner.start()
    try:
        import time

        deadline = time.monotonic() + 30
        while not socket.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        out = tmp_path / "gui.csv"
        gui = subprocess.run(
            [sys.executable, "-m", "bench", "gui", f"simserial://gui?socket={socket}", "-o",
             str(out), "--record", str(tmp_path / "gui.rrd"), "--duration", "20"],
            capture_output=True, text=True, timeout=60)
    finally:
        runner.join(timeout=60)
    assert gui.returncode == 0, gui.stderr
    assert "CRC errors" in gui.stderr and "0 CRC errors" in gui.stderr
    rows = list(csv.DictReader(out.open()))
    samples, _ = result["run"].telemetry()
    host_seqs = [s.seq for _, s in samples]
    seqs = [int(r["seq"]) for r in rows]
    assert len(seqs) >= 300  # it joined within the first second of a 4 s run
    assert seqs == host_seqs[-len(seqs):]  # the same frames, none lost, to the end
    assert (tmp_path / "gui.rrd").stat().st_size > 1000


def test_gui_on_a_port_that_does_not_exist_is_one_error(tmp_path):
    done = subprocess.run([sys.executable, "-m", "bench", "gui", str(tmp_path / "ttyNONE")],
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "error" in done.stderr
