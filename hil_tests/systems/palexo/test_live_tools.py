"""Tools attached to a running scenario (``hil-bench run --socket``): ``hil-bench decode``,
``python -m can.logger -i simcan`` and ``hil-bench record`` on the same line agree frame for
frame, and each stops by itself (or on SIGINT) when the run ends."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import can
import cantools
import pytest

from bench.parent_death import tied_to_parent
from firmware_emulators.firmware.palexo.network import LINES, require_dbc

pytestmark = pytest.mark.slow
LEFT = LINES["L"]


def test_decode_logger_and_record_agree_on_a_running_scenario(tmp_path: Path) -> None:
    private = tmp_path / "bus"
    private.mkdir(mode=0o700)
    sock = private / "kernel.sock"
    env = {**os.environ, "HIL_BENCH_SOCKET": str(sock)}
    bench = [sys.executable, "-m", "bench"]
    scenario = subprocess.Popen([*bench, "run", "palexo-friction", "--duration", "4",
                                 "--socket", str(sock)], env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
    tools: list[subprocess.Popen[str]] = []
    try:
        deadline = time.monotonic() + 60
        while not sock.exists():
            assert scenario.poll() is None and time.monotonic() < deadline, "no kernel"
            time.sleep(0.05)
        decoded = tmp_path / "decoded.jsonl"
        with open(decoded, "w") as out:
            tools.append(subprocess.Popen(
                [*bench, "decode", "--dbc", str(require_dbc(LEFT)), "--interface", "simcan",
                 "--channel", LEFT, "--format", "jsonl"], env=env, stdout=out,
                stderr=subprocess.DEVNULL, text=True))
        logged = tmp_path / "logger.log"
        logger = subprocess.Popen([sys.executable, "-m", "can.logger", "-i", "simcan",
                                   "-c", LEFT, "-f", str(logged)], env=env,
                                  preexec_fn=tied_to_parent(),  # noqa: PLW1509 (SIGINT stops it)
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                  text=True)
        tools.append(logger)
        recorded = tmp_path / "record.blf"
        tools.append(subprocess.Popen([*bench, "record", "--line", LEFT, "--line",
                                       LINES["R"], "-o", str(recorded)], env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      text=True))
        output, _ = scenario.communicate(timeout=300)
        assert scenario.returncode == 0, output
        assert tools[0].wait(timeout=30) == 0  # decode stops when the run ends
        assert tools[2].wait(timeout=30) == 0  # so does record
        logger.send_signal(signal.SIGINT)  # can.logger runs until interrupted
        logger.wait(timeout=30)
    finally:
        for proc in (scenario, *tools):
            if proc.poll() is None:
                proc.kill()
                proc.wait(timeout=30)
    rows = [json.loads(line) for line in decoded.read_text().splitlines()]
    with can.LogReader(str(logged)) as reader:
        frames = [m for m in reader if not m.is_error_frame]
    with can.LogReader(str(recorded)) as reader:
        left = [m for m in reader if m.channel == 0 and not m.is_error_frame]
    agree(rows, frames, left)


def aligned(a: list[can.Message], b: list[can.Message], run: int = 20) -> float:
    """How much later ``a``'s timestamps are than ``b``'s for the same frames: whichever of
    the two started later, its first ``run`` frames are found in the other."""
    keys_a = [(m.arbitration_id, bytes(m.data)) for m in a]
    keys_b = [(m.arbitration_id, bytes(m.data)) for m in b]
    for i in range(len(keys_a)):
        if keys_a[i:i + run] == keys_b[:run]:
            return a[i].timestamp - b[0].timestamp
    for i in range(len(keys_b)):
        if keys_b[i:i + run] == keys_a[:run]:
            return a[0].timestamp - b[i].timestamp
    raise AssertionError("the two tools share no run of frames")


def agree(rows: list[dict], frames: list[can.Message], left: list[can.Message]) -> None:
    """decode's rows, can.logger's frames and record's left-line frames are the same frames."""
    # BLF keeps intervals exactly but its start only to the millisecond (docs/logs.md):
    # record, attached after bus time 0, reads back whole milliseconds early
    offset = round(aligned(frames, left), 3)
    left = [can.Message(timestamp=m.timestamp + offset, arbitration_id=m.arbitration_id,
                        is_extended_id=m.is_extended_id, data=m.data) for m in left]
    # each tool sees the frames that end after it attached (it may attach after bus time
    # started, on a loaded machine), and can.logger may drop what it still had queued when
    # interrupted: compare from 1 ms after the last one joined to 1 ms before the first one
    # stopped (a margin, as candump logs round to the microsecond)
    start = max(rows[0]["timestamp"], frames[0].timestamp, left[0].timestamp) + 0.001
    stop = min(rows[-1]["timestamp"], frames[-1].timestamp, left[-1].timestamp) - 0.001
    rows = [r for r in rows if start <= r["timestamp"] < stop]
    frames = [m for m in frames if start <= m.timestamp < stop]
    left = [m for m in left if start <= m.timestamp < stop]
    assert len(rows) > 5000
    assert [(round(r["timestamp"], 6), r["id"]) for r in rows] == [
        (round(m.timestamp, 6), m.arbitration_id) for m in frames]
    assert [(round(m.timestamp, 6), m.arbitration_id, bytes(m.data)) for m in left] == [
        (round(m.timestamp, 6), m.arbitration_id, bytes(m.data)) for m in frames]
    db = cantools.database.load_file(str(require_dbc(LEFT)))
    for row, msg in list(zip(rows, frames, strict=True))[::97]:
        values = db.decode_message(msg.arbitration_id, msg.data)
        assert row["signals"] == {k: (str(v) if not isinstance(v, int | float)
                                      else pytest.approx(v, abs=1e-9))
                                  for k, v in values.items()}
