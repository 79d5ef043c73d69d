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


WIDE_DBC = """VERSION ""

NS_ :

BS_:

BU_: A

BO_ 256 Big: 8 A
 SG_ U64 : 0|64@1+ (1,5) [0|0] "" A

BO_ 257 Huge: 8 A
 SG_ S : 0|16@1+ (1e308,0) [0|0] "" A

BO_ 258 Neg: 8 A
 SG_ U : 0|64@1+ (2,-7) [0|0] "" A
"""


def test_integers_beyond_64_bits_decode_exactly_in_every_format(tmp_path: Path) -> None:
    """A 64-bit counter with an offset wrapped (4 where cantools gives 2**64 + 4), and a scale
    of 1e308 was a traceback; now every format carries cantools' exact integers."""
    dbc, log = tmp_path / "wide.dbc", tmp_path / "wide.blf"
    dbc.write_text(WIDE_DBC)
    payloads = [(256, b"\xff" * 8), (257, b"\xff\xff" + b"\x00" * 6), (258, b"\xff" * 8),
                (256, b"\x01" + b"\x00" * 7)]
    with can.Logger(str(log)) as writer:
        for i, (frame_id, data) in enumerate(payloads):
            writer(can.Message(timestamp=i / 10, arbitration_id=frame_id,
                               is_extended_id=False, data=data, channel=0))
    db = cantools.database.load_file(dbc)
    expected = [db.decode_message(frame_id, data) for frame_id, data in payloads]
    run = [sys.executable, "-m", "bench", "decode", "--dbc", str(dbc), str(log)]
    lines = subprocess.run([*run, "--format", "jsonl"], capture_output=True, text=True,
                           timeout=60, check=True).stdout.splitlines()
    assert [json.loads(line)["signals"] for line in lines] == expected
    assert expected[0] == {"U64": 2**64 + 4}
    out = tmp_path / "tables"
    done = subprocess.run([*run, "--format", "parquet", "--output", str(out)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    import pyarrow.parquet as pq

    big = pq.read_table(out / "0" / "Big.parquet").to_pylist()
    assert [row["U64"] for row in big] == [2**64 + 4, 6]  # decimals of scale 0
    huge = pq.read_table(out / "0" / "Huge.parquet").to_pylist()
    assert [int(row["S"]) for row in huge] == [expected[1]["S"]]  # its decimal text


def test_two_messages_with_one_id_are_one_error_naming_both(tmp_path: Path) -> None:
    """cantools kept the second for decoding and warned; decode and busload went on."""
    dbc = tmp_path / "dup.dbc"
    dbc.write_text(WIDE_DBC.replace("BO_ 258 Neg", "BO_ 256 Neg"))
    for command in (["decode", "--dbc", str(dbc), str(DEMO_DBC)], ["busload", str(dbc)]):
        done = subprocess.run([sys.executable, "-m", "bench", *command], capture_output=True,
                              text=True, timeout=60)
        assert done.returncode == 2 and done.stdout == "", done.stdout
        assert done.stderr.splitlines() == [
            f"hil-bench {command[0]}: error: {dbc}: messages 'Big' and 'Neg' both have ID "
            "0x100: give each message its own ID"]
