"""``hil-bench decode`` on log files and live on simcan: equal to cantools, never crashing."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import can
import cantools

from bench.cli.decode_cmd import LIVE_PREFIX
from bench.demo import run_demo
from bench.procs import Child
from hil_tests.conftest import KernelFactory
from hil_tests.helpers import US, ParticipantThread, periodic_sender

DEMO_DBC = Path(__file__).resolve().parents[2] / "dbc" / "demo.dbc"


def decode(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bench", "decode", "--dbc", str(DEMO_DBC),
                           *args], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "HIL_BENCH_SOCKET": os.environ.get(
                              "HIL_BENCH_SOCKET", "")})


def test_file_decode_equals_cantools_and_reports_bad_frames(tmp_path: Path) -> None:
    log = tmp_path / "demo.log"
    run_demo(4, 0.05, seed=2, log_path=log, workdir=tmp_path)
    frames = list(can.LogReader(log))
    extra = tmp_path / "with-bad.log"
    with can.Logger(str(extra)) as writer:
        for msg in frames:
            writer(msg)
        writer(can.Message(timestamp=1.0, arbitration_id=0x555, is_extended_id=False,
                           data=b"\x01", channel="demo"))
        writer(can.Message(timestamp=1.1, arbitration_id=0x100, is_extended_id=False,
                           data=b"\x01\x02", channel="demo"))
    done = decode(str(extra), "--format", "jsonl")
    assert done.returncode == 0, done.stderr
    rows = [json.loads(line) for line in done.stdout.splitlines()]
    db = cantools.database.load_file(DEMO_DBC, strict=True)
    assert len(rows) == len(frames) + 2
    for row, msg in zip(rows, frames, strict=False):
        assert row["timestamp"] == msg.timestamp and row["id"] == msg.arbitration_id
        assert row["signals"] == db.decode_message(msg.arbitration_id, msg.data)  # exact ints
    assert rows[-2]["undecoded"] == "unknown ID"
    assert rows[-1]["undecoded"].startswith("undecodable Node00_Msg1 (DLC 2")
    only = decode(str(log), "--filter", "Node01_Msg1")
    assert only.returncode == 0 and {line.split()[3] for line in only.stdout.splitlines()} == {
        "Node01_Msg1"}


def test_bad_arguments_give_one_line(tmp_path: Path) -> None:
    for args, needle in [
        ([str(tmp_path / "none.log")], "no log file at"),
        (["--filter", "Nope", str(DEMO_DBC)], "no message Nope"),
        ([], "needs --interface and --channel"),
    ]:
        done = decode(*args)
        assert done.returncode == 2 and needle in done.stderr and "Traceback" not in done.stderr


def test_live_decode_agrees_with_can_logger(start_kernel: KernelFactory, tmp_path: Path) -> None:
    kernel = start_kernel("demo:1000000", participants=1, until_ns=100_000 * US)
    env = {"HIL_BENCH_SOCKET": str(kernel.socket_path)}
    logged = tmp_path / "logger.log"
    logger = Child.python("can.logger", ["-m", "can.logger", "-i", "simcan", "-c", "demo",
                                         "-f", str(logged)], env=env)
    live = Child.python("decode", ["-m", "bench", "decode", "--dbc", str(DEMO_DBC),
                                   "--interface", "simcan", "--channel", "demo",
                                   "--format", "jsonl"], env=env)
    try:
        logger.wait_for_line("Connected to", 30)
        live.wait_for_line(LIVE_PREFIX, 30)  # both attached before bus time starts
        ParticipantThread("node", kernel.socket_path,
                          periodic_sender("demo", 0x101, 1000 * US, bytes(range(8)))).join()
        kernel.wait(30)
    finally:
        for child in (logger, live):
            child.proc.send_signal(2)
            child.wait(30)
    rows = [json.loads(line) for line in live.output.splitlines() if line.startswith("{")]
    reference = list(can.LogReader(logged))
    assert len(rows) == len(reference) == 100
    assert [(r["timestamp"], r["id"]) for r in rows] == [
        (m.timestamp, m.arbitration_id) for m in reference]
